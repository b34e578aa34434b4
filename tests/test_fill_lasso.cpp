#include <catch2/catch.hpp>
#include <array>
#include <cmath>
#include <random>

#include "../lib/fill/lasso.hpp"
#include "ban/error.hpp"

namespace {

using ban::fill_detail::lasso_avx2_available;
using ban::fill_detail::lasso_codes;
using ban::fill_detail::LassoKernel;
using ban::fill_detail::LassoSettings;
using Eigen::MatrixXf;

MatrixXf gaussian(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n01(0.0f, 1.0f);
  MatrixXf m(rows, cols);
  for (Eigen::Index c = 0; c < cols; ++c)
    for (Eigen::Index r = 0; r < rows; ++r) m(r, c) = n01(rng);
  return m;
}

// 1/2 ||D a - y||^2 + lambda_b ||a||_1 summed over the columns.
double objective(const MatrixXf& D, const MatrixXf& Y, const MatrixXf& A, const LassoSettings& s) {
  double total = 0.0;
  for (Eigen::Index b = 0; b < Y.cols(); ++b) {
    const double l = s.lambda * (D.transpose() * Y.col(b)).cwiseAbs().maxCoeff();
    total += 0.5 * (D * A.col(b) - Y.col(b)).squaredNorm() + l * A.col(b).cwiseAbs().sum();
  }
  return total;
}

std::vector<LassoKernel> kernels() {
  std::vector<LassoKernel> k{LassoKernel::Portable};
  if (lasso_avx2_available()) k.push_back(LassoKernel::Avx2);
  return k;
}

}  // namespace

TEST_CASE("lasso: with an orthonormal dictionary every kernel finds the soft-thresholded projection") {
  // For orthonormal D the minimiser of 1/2 ||D a - y||^2 + l ||a||_1 is soft(D^T y, l).
  const Eigen::Index n = 20;
  const MatrixXf Q = Eigen::HouseholderQR<MatrixXf>(gaussian(n, n, 3)).householderQ();
  MatrixXf Y = gaussian(n, 4, 4);
  Y.col(3).setZero();  // nothing observed to fit: the zero code
  LassoSettings s;
  s.lambda = 0.3;
  s.tolerance = 1e-7;
  s.max_iterations = 5000;
  const MatrixXf P = Q.transpose() * Y;
  for (LassoKernel kernel : kernels()) {
    const MatrixXf A = lasso_codes(Q, Y, s, kernel);
    for (Eigen::Index b = 0; b < Y.cols(); ++b) {
      const float l = 0.3f * P.col(b).cwiseAbs().maxCoeff();
      for (Eigen::Index i = 0; i < n; ++i) {
        const float x = P(i, b), expect = x > l ? x - l : (x < -l ? x + l : 0.0f);
        CHECK(A(i, b) == Approx(expect).margin(1e-4));
      }
    }
  }
}

TEST_CASE("lasso: the AVX2 kernel runs the portable kernel's iterations, to float rounding") {
  if (!lasso_avx2_available()) {
    WARN("no AVX2 and FMA on this CPU: only the portable kernel runs");
    CHECK_THROWS_AS(lasso_codes(gaussian(4, 4, 1), gaussian(4, 1, 2), {}, LassoKernel::Avx2), ban::ArgumentError);
    return;
  }
  // Underdetermined, as in SR-L1 (rows 3 x observed joints, 256 atoms); row and atom counts off
  // the 8-float vectors, and more than 96 rows (the product's register block) in one case.
  const std::vector<std::array<Eigen::Index, 3>> shapes{{45, 60, 5}, {93, 256, 17}, {150, 61, 3}, {7, 9, 1}};
  for (const auto& [n, N, B] : shapes) {
    const MatrixXf D = gaussian(n, N, 10 + n), Y = D * gaussian(N, B, 20 + n) * 0.1f;
    for (std::size_t iterations : {1, 3, 200}) {
      LassoSettings s;
      s.max_iterations = iterations;
      const MatrixXf ref = lasso_codes(D, Y, s, LassoKernel::Portable);
      const MatrixXf avx = lasso_codes(D, Y, s, LassoKernel::Avx2);
      CAPTURE(n, N, B, iterations);
      REQUIRE(ref.rows() == N);
      REQUIRE(avx.rows() == N);
      const float code = (ref - avx).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
      const float fit = (D * (ref - avx)).cwiseAbs().maxCoeff() / (D * ref).cwiseAbs().maxCoeff();
      const double objective_ref = objective(D, Y, ref, s), objective_avx = objective(D, Y, avx, s);
      CHECK(ref.cwiseAbs().maxCoeff() > 0.0f);
      // The first steps agree to rounding; over 200 steps of a problem with many near-equal
      // solutions the rounding moves the codes by up to 0.3 % of the largest, the fit D a by
      // 0.02 % and the objective by 1e-5 of itself.
      if (iterations <= 3) CHECK(code <= 1e-5f);
      CHECK(fit <= 2e-3f);
      CHECK(std::abs(objective_ref - objective_avx) <= 1e-4 * objective_ref);
    }
  }
}

TEST_CASE("lasso: a dictionary and observations of different heights are an ArgumentError") {
  CHECK_THROWS_AS(lasso_codes(gaussian(5, 8, 1), gaussian(6, 1, 2), {}), ban::ArgumentError);
  CHECK(lasso_codes(MatrixXf::Zero(5, 8), gaussian(5, 2, 2), {}).isZero());
}
