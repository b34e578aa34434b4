#include "ban/fill/pca.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ban/error.hpp"
#include "ban/fill/interpolate.hpp"
#include "baseline_support.hpp"
#include "../util/check.hpp"

namespace ban {

namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Model {
  VectorXd mean;   // in weighted, normalised coordinates
  MatrixXd basis;  // D x k, orthonormal columns
};

// PCA of the covariance C (of normalised coordinates) after scaling coordinates by w.
Model fit(const MatrixXd& C, const VectorXd& mean, const VectorXd& w, const PcaFillerOptions& o) {
  const MatrixXd Cw = w.asDiagonal() * C * w.asDiagonal();
  Eigen::SelfAdjointEigenSolver<MatrixXd> eig(Cw);
  const VectorXd& lambda = eig.eigenvalues();  // ascending
  const Index D = lambda.size();
  const double total = std::max(lambda.sum(), 0.0);
  Index k = 0;
  if (o.components > 0) {
    k = std::min<Index>(static_cast<Index>(o.components), D);
  } else {
    double kept = 0.0;
    while (k < D && (total <= 0.0 || kept < o.variance_kept * total)) kept += std::max(lambda(D - 1 - k++), 0.0);
  }
  return {w.cwiseProduct(mean), eig.eigenvectors().rightCols(k)};
}

}  // namespace

PcaFiller::PcaFiller(PcaFillerOptions options) : options_(options) {
  const PcaFillerOptions& o = options_;
  BAN_CHECK(o.variance_kept > 0.0 && o.variance_kept <= 1.0, ArgumentError,
            "PCA variance_kept must be in (0, 1], got {}", o.variance_kept);
  BAN_CHECK(o.weight_scale > 0.0 && o.tolerance > 0.0 && o.max_iterations > 0, ArgumentError,
            "PCA weight_scale, tolerance and max_iterations must be positive");
}

Motion PcaFiller::fill(const Motion& damaged) const {
  fill_detail::require_fillable(damaged);
  const std::size_t F = damaged.frames(), J = damaged.joints();
  const std::vector<bool> has = fill_detail::observed_joints(damaged);
  // The model covers the joints observed somewhere; `cols` lists them.
  std::vector<std::size_t> cols;
  for (std::size_t j = 0; j < J; ++j)
    if (has[j]) cols.push_back(j);
  const Index Jm = static_cast<Index>(cols.size()), D = 3 * Jm;

  // Start from linear interpolation (the iterative branch needs a complete matrix; distances
  // between joints are measured on it).
  const Motion linear = LinearFiller().fill(damaged);
  MatrixXd Z(static_cast<Index>(F), D);
  std::vector<std::uint8_t> obs(F * static_cast<std::size_t>(Jm));
  std::vector<std::size_t> complete;
  for (std::size_t f = 0; f < F; ++f) {
    bool all = true;
    for (Index q = 0; q < Jm; ++q) {
      const std::size_t j = cols[static_cast<std::size_t>(q)];
      for (int a = 0; a < 3; ++a) Z(static_cast<Index>(f), 3 * q + a) = linear.at(f, j, a);
      obs[f * static_cast<std::size_t>(Jm) + static_cast<std::size_t>(q)] = damaged.is_observed(f, j) ? 1 : 0;
      all = all && damaged.is_observed(f, j);
    }
    if (all) complete.push_back(f);
  }

  // Normalise each coordinate by its observed mean and standard deviation.
  VectorXd mu = VectorXd::Zero(D), sd = VectorXd::Zero(D);
  std::vector<double> count(static_cast<std::size_t>(Jm), 0.0);
  for (std::size_t f = 0; f < F; ++f)
    for (Index q = 0; q < Jm; ++q)
      if (obs[f * static_cast<std::size_t>(Jm) + static_cast<std::size_t>(q)]) {
        count[static_cast<std::size_t>(q)] += 1.0;
        for (int a = 0; a < 3; ++a) mu(3 * q + a) += Z(static_cast<Index>(f), 3 * q + a);
      }
  for (Index c = 0; c < D; ++c) mu(c) /= count[static_cast<std::size_t>(c / 3)];
  for (std::size_t f = 0; f < F; ++f)
    for (Index q = 0; q < Jm; ++q)
      if (obs[f * static_cast<std::size_t>(Jm) + static_cast<std::size_t>(q)])
        for (int a = 0; a < 3; ++a) sd(3 * q + a) += std::pow(Z(static_cast<Index>(f), 3 * q + a) - mu(3 * q + a), 2);
  for (Index c = 0; c < D; ++c) {
    sd(c) = std::sqrt(sd(c) / count[static_cast<std::size_t>(c / 3)]);
    if (!(sd(c) > 1e-12 * (1.0 + std::abs(mu(c))))) sd(c) = 1.0;  // a constant coordinate
  }

  // Mean distance between every pair of modelled joints (on the linear fill), for the weights.
  MatrixXd dist = MatrixXd::Zero(Jm, Jm);
  for (std::size_t f = 0; f < F; ++f)
    for (Index p = 0; p < Jm; ++p)
      for (Index q = p + 1; q < Jm; ++q) {
        const double d =
            (Z.row(static_cast<Index>(f)).segment(3 * p, 3) - Z.row(static_cast<Index>(f)).segment(3 * q, 3)).norm();
        dist(p, q) += d;
        dist(q, p) += d;
      }
  dist /= static_cast<double>(F);

  Z = (Z.rowwise() - mu.transpose()).array().rowwise() / sd.transpose().array();

  // The models: one per joint with gaps (weighted), or one for all (unweighted).
  std::vector<Index> targets;
  for (Index q = 0; q < Jm; ++q)
    for (std::size_t f = 0; f < F; ++f)
      if (!obs[f * static_cast<std::size_t>(Jm) + static_cast<std::size_t>(q)]) {
        targets.push_back(q);
        break;
      }
  std::vector<VectorXd> weights;
  if (options_.distance_weighting) {
    for (Index q : targets) {
      const double mean_d = dist.row(q).sum() / std::max<double>(1.0, static_cast<double>(Jm - 1));
      const double s = options_.weight_scale * (mean_d > 0.0 ? mean_d : 1.0);
      VectorXd w(D);
      for (Index p = 0; p < Jm; ++p)
        w.segment(3 * p, 3).setConstant(std::exp(-dist(q, p) * dist(q, p) / (2.0 * s * s)));
      weights.push_back(w);
    }
  } else {
    weights.push_back(VectorXd::Ones(D));
  }

  const std::size_t min_complete =
      options_.min_complete_frames > 0 ? options_.min_complete_frames : std::max<std::size_t>(10, cols.size());
  const bool from_complete = complete.size() >= min_complete;
  const std::size_t iterations = from_complete ? 1 : options_.max_iterations;
  for (std::size_t it = 0; it < iterations; ++it) {
    // Mean and covariance of the model's frames (normalised coordinates).
    MatrixXd rows;
    if (from_complete) {
      rows.resize(static_cast<Index>(complete.size()), D);
      for (std::size_t i = 0; i < complete.size(); ++i)
        rows.row(static_cast<Index>(i)) = Z.row(static_cast<Index>(complete[i]));
    } else {
      rows = Z;
    }
    const VectorXd mean = rows.colwise().mean().transpose();
    const MatrixXd centred = rows.rowwise() - mean.transpose();
    const MatrixXd C = (centred.transpose() * centred) / static_cast<double>(rows.rows());

    MatrixXd next = Z;
    for (std::size_t m = 0; m < weights.size(); ++m) {
      const Model model = fit(C, mean, weights[m], options_);
      const MatrixXd& V = model.basis;
      const Index k = V.cols();
      const VectorXd& w = weights[m];
      for (std::size_t f = 0; f < F; ++f) {
        const std::uint8_t* o = &obs[f * static_cast<std::size_t>(Jm)];
        // Joints this model fills in frame f: its target (weighted) or every missing one.
        const bool any_target =
            options_.distance_weighting ? !o[static_cast<std::size_t>(targets[m])] : std::count(o, o + Jm, 0) > 0;
        if (!any_target) continue;
        if (std::count(o, o + Jm, 1) == 0) continue;  // nothing to fit the frame to
        // Least-squares coefficients on the observed coordinates: (V_o^T V_o) c = V_o^T y_o,
        // with V_o^T V_o = I - V_m^T V_m (V is orthonormal).
        MatrixXd A = MatrixXd::Identity(k, k);
        VectorXd y = VectorXd::Zero(D);
        for (Index q = 0; q < Jm; ++q) {
          if (o[q]) {
            for (int a = 0; a < 3; ++a)
              y(3 * q + a) = w(3 * q + a) * Z(static_cast<Index>(f), 3 * q + a) - model.mean(3 * q + a);
          } else {
            A.noalias() -= V.middleRows(3 * q, 3).transpose() * V.middleRows(3 * q, 3);
          }
        }
        A.diagonal().array() += 1e-10;
        const VectorXd c = A.ldlt().solve(V.transpose() * y);
        for (Index q = 0; q < Jm; ++q) {
          if (o[q] || (options_.distance_weighting && q != targets[m])) continue;
          for (int a = 0; a < 3; ++a) {
            const Index r = 3 * q + a;
            next(static_cast<Index>(f), r) = (model.mean(r) + V.row(r).dot(c)) / w(r);
          }
        }
      }
    }
    const double change = (next - Z).cwiseAbs().maxCoeff();
    Z = std::move(next);
    if (change < options_.tolerance) break;
  }

  // Back to positions.
  const MatrixXd P = (Z.array().rowwise() * sd.transpose().array()).rowwise() + mu.transpose().array();
  MatrixXd estimate = MatrixXd::Constant(static_cast<Index>(F), static_cast<Index>(3 * J), std::nan(""));
  std::vector<bool> determined(F * J, false);
  for (std::size_t f = 0; f < F; ++f)
    for (Index q = 0; q < Jm; ++q) {
      const std::size_t j = cols[static_cast<std::size_t>(q)];
      if (std::count(&obs[f * static_cast<std::size_t>(Jm)], &obs[f * static_cast<std::size_t>(Jm)] + Jm, 1) == 0)
        continue;
      determined[f * J + j] = true;
      for (int a = 0; a < 3; ++a)
        estimate(static_cast<Index>(f), static_cast<Index>(3 * j + a)) = P(static_cast<Index>(f), 3 * q + a);
    }
  return fill_detail::assemble(damaged, estimate, determined);
}

}  // namespace ban
