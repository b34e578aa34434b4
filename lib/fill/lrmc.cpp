#include "ban/fill/lrmc.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ban/error.hpp"
#include "baseline_support.hpp"
#include "../util/check.hpp"

namespace ban {

namespace {

using Eigen::Index;
using Eigen::MatrixXd;

// Singular value shrinkage D_tau(Y) = U diag(max(s - tau, 0)) V^T, via the eigendecomposition of
// the Gram matrix of Y's shorter side (exact up to rounding for the singular values above tau,
// which are the only ones kept, and far cheaper than a full SVD of a tall matrix).
MatrixXd shrink(const MatrixXd& Y, double tau) {
  const bool tall = Y.rows() >= Y.cols();
  const Index n = tall ? Y.cols() : Y.rows();
  MatrixXd G = MatrixXd::Zero(n, n);
  if (tall)
    G.selfadjointView<Eigen::Lower>().rankUpdate(Y.transpose());
  else
    G.selfadjointView<Eigen::Lower>().rankUpdate(Y);
  Eigen::SelfAdjointEigenSolver<MatrixXd> eig(G.selfadjointView<Eigen::Lower>());
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  Index keep = 0;
  while (keep < n && lambda(n - 1 - keep) > tau * tau) ++keep;
  if (keep == 0) return MatrixXd::Zero(Y.rows(), Y.cols());
  const MatrixXd V = eig.eigenvectors().rightCols(keep);  // singular vectors of the short side
  Eigen::VectorXd scale(keep);
  for (Index k = 0; k < keep; ++k) scale(k) = 1.0 - tau / std::sqrt(lambda(n - keep + k));
  if (tall) return (Y * V) * scale.asDiagonal() * V.transpose();
  return V * scale.asDiagonal() * (V.transpose() * Y);
}

// Largest singular value, for Cai et al.'s initial step count k0.
double spectral_norm(const MatrixXd& Y) {
  const bool tall = Y.rows() >= Y.cols();
  const MatrixXd G = tall ? MatrixXd(Y.transpose() * Y) : MatrixXd(Y * Y.transpose());
  Eigen::SelfAdjointEigenSolver<MatrixXd> eig(G, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, eig.eigenvalues()(G.rows() - 1)));
}

// SVT (Cai, Candes & Shen 2010, Algorithm 1) on M with observed entries W (1/0).
MatrixXd svt_complete(const MatrixXd& M, const MatrixXd& W, const LrmcOptions& o) {
  const double m = W.sum();
  const double n1n2 = static_cast<double>(M.rows()) * static_cast<double>(M.cols());
  const MatrixXd PM = M.cwiseProduct(W);
  const double norm_pm = PM.norm();
  if (norm_pm == 0.0) return MatrixXd::Zero(M.rows(), M.cols());
  const double tau = o.tau_factor * std::sqrt(n1n2) * norm_pm / std::sqrt(m);
  // Cai et al.'s step 1.2 / p, kept below 2 (their convergence bound) when much is observed.
  const double delta = std::min(o.step_factor * n1n2 / m, 1.9);
  // Skip the first iterations, in which the shrinkage would still return zero.
  const double k0 = std::ceil(tau / (delta * spectral_norm(PM)));
  MatrixXd Y = std::max(1.0, k0) * delta * PM;
  MatrixXd X = MatrixXd::Zero(M.rows(), M.cols());
  for (std::size_t it = 0; it < o.max_iterations; ++it) {
    X = shrink(Y, tau);
    const MatrixXd R = (PM - X).cwiseProduct(W);
    if (R.norm() / norm_pm < o.tolerance) break;
    Y += delta * R;
  }
  return X;
}

// Accelerated proximal gradient with continuation (Toh & Yun 2010) on
// mu ||X||_* + 1/2 ||P_obs(X - M)||_F^2, mu decreasing geometrically to mu_min: every step is one
// singular value thresholding of a gradient step, with Nesterov momentum.
MatrixXd apg_complete(const MatrixXd& M, const MatrixXd& W, const LrmcOptions& o) {
  const MatrixXd PM = M.cwiseProduct(W);
  if (PM.norm() == 0.0) return MatrixXd::Zero(M.rows(), M.cols());
  const double mu0 = spectral_norm(PM);
  const double mu_min = o.mu_min_ratio * mu0;
  double mu = mu0, t = 1.0, t_prev = 1.0;
  MatrixXd X = MatrixXd::Zero(M.rows(), M.cols()), X_prev = X;
  for (std::size_t it = 0; it < o.max_iterations; ++it) {
    const MatrixXd Y = X + ((t_prev - 1.0) / t) * (X - X_prev);
    const MatrixXd G = Y - (Y.cwiseProduct(W) - PM);
    X_prev = X;
    X = shrink(G, mu);
    t_prev = t;
    t = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
    const double change = (X - X_prev).norm() / std::max(1.0, X_prev.norm());
    if (mu == mu_min && change < o.tolerance) break;
    mu = std::max(o.mu_decay * mu, mu_min);
  }
  return X;
}

}  // namespace

LrmcFiller::LrmcFiller(LrmcOptions options) : options_(options) {
  const LrmcOptions& o = options_;
  BAN_CHECK(o.segment_frames > 0, ArgumentError, "LRMC segment_frames must be at least 1");
  BAN_CHECK(o.tau_factor > 0.0 && o.step_factor > 0.0 && o.tolerance > 0.0 && o.max_iterations > 0, ArgumentError,
            "LRMC tau_factor, step_factor, tolerance and max_iterations must be positive");
  BAN_CHECK(o.mu_min_ratio > 0.0 && o.mu_min_ratio <= 1.0 && o.mu_decay > 0.0 && o.mu_decay < 1.0, ArgumentError,
            "LRMC mu_min_ratio must be in (0, 1] and mu_decay in (0, 1), got {} and {}", o.mu_min_ratio, o.mu_decay);
}

Motion LrmcFiller::fill(const Motion& damaged) const {
  fill_detail::require_fillable(damaged);
  const std::size_t F = damaged.frames(), J = damaged.joints(), D = 3 * J;
  const MatrixXd X = fill_detail::pose_matrix(damaged);

  // Centre every coordinate on its observed mean (the completion then works on the motion, not
  // on where the capture volume's origin happens to be).
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(static_cast<Index>(D));
  for (std::size_t j = 0; j < J; ++j) {
    std::size_t count = 0;
    for (std::size_t f = 0; f < F; ++f)
      if (damaged.is_observed(f, j)) {
        ++count;
        for (int a = 0; a < 3; ++a)
          mean(static_cast<Index>(3 * j + a)) += X(static_cast<Index>(f), static_cast<Index>(3 * j + a));
      }
    if (count && options_.centre) mean.segment(static_cast<Index>(3 * j), 3) /= static_cast<double>(count);
  }

  // Layout: entry (f, c) of the F x D pose matrix sits at (row(f, c), col(f)) of the completed
  // matrix.
  const bool frame_rep = options_.representation == LrmcOptions::Representation::Frame;
  const std::size_t W = frame_rep ? 1 : options_.segment_frames;
  const std::size_t segments = (F + W - 1) / W;
  const Index rows = frame_rep ? static_cast<Index>(F) : static_cast<Index>(D * W);
  const Index cols = frame_rep ? static_cast<Index>(D) : static_cast<Index>(segments);
  auto place = [&](std::size_t f, std::size_t c) -> std::pair<Index, Index> {
    if (frame_rep) return {static_cast<Index>(f), static_cast<Index>(c)};
    return {static_cast<Index>((f % W) * D + c), static_cast<Index>(f / W)};
  };
  MatrixXd M = MatrixXd::Zero(rows, cols), Wt = MatrixXd::Zero(rows, cols);
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t j = 0; j < J; ++j) {
      if (!damaged.is_observed(f, j)) continue;
      for (std::size_t a = 0; a < 3; ++a) {
        const std::size_t c = 3 * j + a;
        const auto [r, k] = place(f, c);
        M(r, k) = X(static_cast<Index>(f), static_cast<Index>(c)) - mean(static_cast<Index>(c));
        Wt(r, k) = 1.0;
      }
    }

  MatrixXd C =
      options_.solver == LrmcOptions::Solver::Svt ? svt_complete(M, Wt, options_) : apg_complete(M, Wt, options_);

  // An entry is determined when its row and its column both hold observed values.
  const Eigen::VectorXd row_obs = Wt.rowwise().sum(), col_obs = Wt.colwise().sum().transpose();
  MatrixXd estimate(static_cast<Index>(F), static_cast<Index>(D));
  std::vector<bool> determined(F * J, true);
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t c = 0; c < D; ++c) {
      const auto [r, k] = place(f, c);
      estimate(static_cast<Index>(f), static_cast<Index>(c)) = C(r, k) + mean(static_cast<Index>(c));
      if (row_obs(r) == 0.0 || col_obs(k) == 0.0) determined[f * J + c / 3] = false;
    }
  return fill_detail::assemble(damaged, estimate, determined);
}

}  // namespace ban
