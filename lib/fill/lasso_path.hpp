// The lasso solved exactly by its regularisation path: LARS with the lasso modification
// (Efron, Hastie, Johnstone & Tibshirani 2004, "Least angle regression", Annals of Statistics
// 32(2), section 3.1; Osborne, Presnell & Turlach 2000's homotopy). The codes minimise
// 1/2 ||D a - y||^2 + lambda_b ||a||_1 for each column y of Y, with lambda_b = lambda *
// ||D^T y||_inf (lasso.hpp's scaling): the path starts at a = 0, where lambda_b / lambda is the
// largest correlation, and follows the piecewise-linear solution down to lambda_b, one atom
// joining or leaving at each breakpoint. Double precision, in covariance form over D^T D.
// Private to lib/ (not installed); BAN_API so that tests/test_fill_lasso_path.cpp can call it.
#pragma once

#include <Eigen/Dense>

#include "ban/export.hpp"

namespace ban::fill_detail {

// N x B codes for dictionary D (n x N) and observations Y (n x B), both already centred.
// lambda > 0 (1 or more gives all-zero codes). An atom that is (to 1e-9 of its squared norm) a
// combination of the active ones is not added (the path stays on the atoms that span the
// observations); zero atoms never join. ArgumentError when the row counts differ or lambda is
// not positive.
BAN_API Eigen::MatrixXd lasso_path_codes(const Eigen::MatrixXd& D, const Eigen::MatrixXd& Y, double lambda);

}  // namespace ban::fill_detail
