// The lasso solver behind SR-L1: codes A minimising 1/2 ||D a - y||^2 + lambda_b ||a||_1 for each
// column y of Y, by FISTA (Beck & Teboulle 2009) in single precision. Private to lib/ (not
// installed); BAN_API only so that tests/test_fill_lasso.cpp can call it and compare the kernels.
#pragma once

#include <Eigen/Dense>
#include <cstddef>

#include "ban/export.hpp"

namespace ban::fill_detail {

struct LassoSettings {
  // lambda_b = lambda * ||D^T y_b||_inf (relative to the smallest weight giving the zero code).
  double lambda = 0.001;
  // Stop when no code changes by more than tolerance times the largest code, or after this many
  // iterations (every column of Y iterates together: one stop for all).
  double tolerance = 1e-4;
  std::size_t max_iterations = 200;
};

// Which code runs the iterations. Both run the same FISTA steps in the same order of iterations;
// they differ in float rounding only (summation order, fused multiply-add).
enum class LassoKernel {
  Auto,      // Avx2 where the CPU has AVX2 and FMA, else Portable
  Portable,  // Eigen products, whatever SIMD the build targets
  Avx2,      // hand-written AVX2/FMA loops (docs/baselines.md, "SR-L1 speed"); ArgumentError without AVX2
};

// True when this CPU (and build) can run LassoKernel::Avx2.
BAN_API bool lasso_avx2_available();

// N x B codes for dictionary D (n x N) and observations Y (n x B), both already centred.
BAN_API Eigen::MatrixXf lasso_codes(const Eigen::MatrixXf& D, const Eigen::MatrixXf& Y, const LassoSettings& settings,
                                    LassoKernel kernel = LassoKernel::Auto);

}  // namespace ban::fill_detail
