#include <catch2/catch.hpp>
#include <array>
#include <cmath>
#include <random>

#include "../lib/fill/lasso.hpp"
#include "../lib/fill/lasso_path.hpp"
#include "ban/error.hpp"

namespace {

using ban::fill_detail::lasso_codes;
using ban::fill_detail::lasso_path_codes;
using ban::fill_detail::LassoSettings;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd gaussian(Index rows, Index cols, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  MatrixXd m(rows, cols);
  for (Index c = 0; c < cols; ++c)
    for (Index r = 0; r < rows; ++r) m(r, c) = n01(rng);
  return m;
}

double lambda_of(const MatrixXd& D, const VectorXd& y, double lambda) {
  return lambda * (D.transpose() * y).cwiseAbs().maxCoeff();
}

double objective(const MatrixXd& D, const VectorXd& y, const VectorXd& a, double lambda) {
  return 0.5 * (D * a - y).squaredNorm() + lambda_of(D, y, lambda) * a.cwiseAbs().sum();
}

// The lasso's optimality (KKT) conditions, relative to lambda_b: D_j^T r = lambda_b sign(a_j) where
// a_j != 0, |D_j^T r| <= lambda_b elsewhere (r = y - D a). Returns the largest violation.
double kkt_violation(const MatrixXd& D, const VectorXd& y, const VectorXd& a, double lambda) {
  const double l = lambda_of(D, y, lambda);
  const VectorXd c = D.transpose() * (y - D * a);
  double worst = 0.0;
  for (Index j = 0; j < a.size(); ++j) {
    const double v = a(j) != 0.0 ? std::abs(c(j) - l * (a(j) > 0 ? 1.0 : -1.0)) : std::max(0.0, std::abs(c(j)) - l);
    worst = std::max(worst, v / l);
  }
  return worst;
}

}  // namespace

TEST_CASE("lasso path: with an orthonormal dictionary the codes are the soft-thresholded projection") {
  const Eigen::HouseholderQR<MatrixXd> qr(gaussian(12, 12, 3));
  const MatrixXd Q = qr.householderQ();
  const MatrixXd Y = gaussian(12, 4, 4);
  for (double lambda : {0.001, 0.3, 0.9, 1.0, 2.0}) {
    const MatrixXd A = lasso_path_codes(Q, Y, lambda);
    for (Index b = 0; b < Y.cols(); ++b) {
      const VectorXd p = Q.transpose() * Y.col(b);
      const double t = lambda * p.cwiseAbs().maxCoeff();
      for (Index i = 0; i < p.size(); ++i) {
        const double want = p(i) > t ? p(i) - t : (p(i) < -t ? p(i) + t : 0.0);
        CAPTURE(lambda, b, i);
        CHECK(A(i, b) == Approx(want).margin(1e-12));
      }
    }
  }
}

TEST_CASE("lasso path: the codes meet the optimality conditions, where FISTA only approaches them") {
  // Underdetermined as in SR-L1 (a few dozen observed coordinates, 256 atoms), square, and tall.
  const std::vector<std::array<Index, 3>> shapes{{30, 256, 6}, {93, 256, 4}, {20, 20, 3}, {60, 15, 3}, {5, 40, 8}};
  for (const auto& [n, N, B] : shapes) {
    const MatrixXd D = gaussian(n, N, 10 + n), Y = D * gaussian(N, B, 20 + n) * 0.1 + 0.01 * gaussian(n, B, 30);
    for (double lambda : {0.001, 0.05, 0.5}) {
      const MatrixXd A = lasso_path_codes(D, Y, lambda);
      REQUIRE(A.rows() == N);
      REQUIRE(A.cols() == B);
      LassoSettings s;
      s.lambda = lambda;
      s.max_iterations = 200;
      const MatrixXd fista = lasso_codes(D.cast<float>(), Y.cast<float>(), s).cast<double>();
      for (Index b = 0; b < B; ++b) {
        CAPTURE(n, N, B, lambda, b);
        CHECK(kkt_violation(D, Y.col(b), A.col(b), lambda) < 1e-6);
        // At most as many atoms as observed coordinates (the path never needs more).
        CHECK((A.col(b).array() != 0.0).count() <= std::min(n, N));
        // No lower objective exists: 200 FISTA steps are never below it.
        CHECK(objective(D, Y.col(b), A.col(b), lambda) <= objective(D, Y.col(b), fista.col(b), lambda) * (1 + 1e-9));
      }
    }
  }
}

TEST_CASE("lasso path: repeated, dependent and zero atoms, and degenerate observations") {
  MatrixXd D = gaussian(6, 10, 5);
  D.col(3) = D.col(1);                   // a repeat
  D.col(7) = 0.5 * D.col(0) - D.col(2);  // a combination
  D.col(9).setZero();                    // nothing
  const MatrixXd Y = gaussian(6, 3, 6);
  const MatrixXd A = lasso_path_codes(D, Y, 0.001);
  for (Index b = 0; b < Y.cols(); ++b) {
    CAPTURE(b);
    CHECK(A.allFinite());
    CHECK(A(9, b) == 0.0);
    CHECK(kkt_violation(D, Y.col(b), A.col(b), 0.001) < 1e-6);
  }
  // Observations the dictionary cannot correlate with, and a zero dictionary: zero codes.
  CHECK(lasso_path_codes(D, MatrixXd::Zero(6, 2), 0.001).isZero());
  CHECK(lasso_path_codes(MatrixXd::Zero(6, 4), Y, 0.001).isZero());
  CHECK_THROWS_AS(lasso_path_codes(D, gaussian(5, 1, 7), 0.001), ban::ArgumentError);
  CHECK_THROWS_AS(lasso_path_codes(D, Y, 0.0), ban::ArgumentError);
}
