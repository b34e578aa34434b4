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

// The clip in the model's terms: the coordinates of the modelled joints (F x D, D = 3 Jm; in
// positions until normalised), which of them are observed, and the frames where all are.
struct Coordinates {
  std::size_t F = 0;
  Index Jm = 0;
  MatrixXd Z;
  std::vector<std::uint8_t> obs;  // F x Jm
  std::vector<std::size_t> complete;

  const std::uint8_t* frame_obs(std::size_t f) const { return &obs[f * static_cast<std::size_t>(Jm)]; }
  bool observed(std::size_t f, Index q) const { return frame_obs(f)[q] != 0; }
  // Some modelled joint is observed in frame f (the frame can be fitted).
  bool any_observed(std::size_t f) const { return std::count(frame_obs(f), frame_obs(f) + Jm, 1) != 0; }
};

// The model covers the joints observed somewhere.
std::vector<std::size_t> modelled_joints(const Motion& damaged) {
  const std::vector<bool> has = fill_detail::observed_joints(damaged);
  std::vector<std::size_t> cols;
  for (std::size_t j = 0; j < damaged.joints(); ++j)
    if (has[j]) cols.push_back(j);
  return cols;
}

// Starts from linear interpolation (the iterative branch needs a complete matrix; distances
// between joints are measured on it).
Coordinates start_coordinates(const Motion& damaged, const std::vector<std::size_t>& cols) {
  Coordinates c;
  c.F = damaged.frames();
  c.Jm = static_cast<Index>(cols.size());
  const Motion linear = LinearFiller().fill(damaged);
  c.Z.resize(static_cast<Index>(c.F), 3 * c.Jm);
  c.obs.resize(c.F * static_cast<std::size_t>(c.Jm));
  for (std::size_t f = 0; f < c.F; ++f) {
    bool all = true;
    for (Index q = 0; q < c.Jm; ++q) {
      const std::size_t j = cols[static_cast<std::size_t>(q)];
      for (int a = 0; a < 3; ++a) c.Z(static_cast<Index>(f), 3 * q + a) = linear.at(f, j, a);
      c.obs[f * static_cast<std::size_t>(c.Jm) + static_cast<std::size_t>(q)] = damaged.is_observed(f, j) ? 1 : 0;
      all = all && damaged.is_observed(f, j);
    }
    if (all) c.complete.push_back(f);
  }
  return c;
}

// Each coordinate's mean and standard deviation over the frames where its joint is observed
// (sd 1 for a constant coordinate).
void observed_mean_sd(const Coordinates& c, VectorXd& mu, VectorXd& sd) {
  const Index D = 3 * c.Jm;
  mu = VectorXd::Zero(D);
  sd = VectorXd::Zero(D);
  std::vector<double> count(static_cast<std::size_t>(c.Jm), 0.0);
  for (std::size_t f = 0; f < c.F; ++f)
    for (Index q = 0; q < c.Jm; ++q)
      if (c.observed(f, q)) {
        count[static_cast<std::size_t>(q)] += 1.0;
        for (int a = 0; a < 3; ++a) mu(3 * q + a) += c.Z(static_cast<Index>(f), 3 * q + a);
      }
  for (Index i = 0; i < D; ++i) mu(i) /= count[static_cast<std::size_t>(i / 3)];
  for (std::size_t f = 0; f < c.F; ++f)
    for (Index q = 0; q < c.Jm; ++q)
      if (c.observed(f, q))
        for (int a = 0; a < 3; ++a) sd(3 * q + a) += std::pow(c.Z(static_cast<Index>(f), 3 * q + a) - mu(3 * q + a), 2);
  for (Index i = 0; i < D; ++i) {
    sd(i) = std::sqrt(sd(i) / count[static_cast<std::size_t>(i / 3)]);
    if (!(sd(i) > 1e-12 * (1.0 + std::abs(mu(i))))) sd(i) = 1.0;  // a constant coordinate
  }
}

// Mean distance between every pair of modelled joints (on the linear fill), for the weights.
MatrixXd mean_distances(const Coordinates& c) {
  MatrixXd dist = MatrixXd::Zero(c.Jm, c.Jm);
  for (std::size_t f = 0; f < c.F; ++f)
    for (Index p = 0; p < c.Jm; ++p)
      for (Index q = p + 1; q < c.Jm; ++q) {
        const double d =
            (c.Z.row(static_cast<Index>(f)).segment(3 * p, 3) - c.Z.row(static_cast<Index>(f)).segment(3 * q, 3))
                .norm();
        dist(p, q) += d;
        dist(q, p) += d;
      }
  dist /= static_cast<double>(c.F);
  return dist;
}

// The modelled joints missing in some frame.
std::vector<Index> gap_joints(const Coordinates& c) {
  std::vector<Index> targets;
  for (Index q = 0; q < c.Jm; ++q)
    for (std::size_t f = 0; f < c.F; ++f)
      if (!c.observed(f, q)) {
        targets.push_back(q);
        break;
      }
  return targets;
}

// The models' coordinate weights: one per target, falling off with the distance to it (weighted),
// or one model of weight 1 for all.
std::vector<VectorXd> model_weights(const MatrixXd& dist, const std::vector<Index>& targets, Index Jm,
                                    const PcaFillerOptions& o) {
  const Index D = 3 * Jm;
  std::vector<VectorXd> weights;
  if (!o.distance_weighting) {
    weights.push_back(VectorXd::Ones(D));
    return weights;
  }
  for (Index q : targets) {
    const double mean_d = dist.row(q).sum() / std::max<double>(1.0, static_cast<double>(Jm - 1));
    const double s = o.weight_scale * (mean_d > 0.0 ? mean_d : 1.0);
    VectorXd w(D);
    for (Index p = 0; p < Jm; ++p) w.segment(3 * p, 3).setConstant(std::exp(-dist(q, p) * dist(q, p) / (2.0 * s * s)));
    weights.push_back(w);
  }
  return weights;
}

// Mean and covariance of the model's frames (normalised coordinates): the complete frames, or all.
struct FrameStatistics {
  VectorXd mean;
  MatrixXd C;
};

FrameStatistics frame_statistics(const Coordinates& c, bool from_complete) {
  MatrixXd rows;
  if (from_complete) {
    rows.resize(static_cast<Index>(c.complete.size()), 3 * c.Jm);
    for (std::size_t i = 0; i < c.complete.size(); ++i)
      rows.row(static_cast<Index>(i)) = c.Z.row(static_cast<Index>(c.complete[i]));
  } else {
    rows = c.Z;
  }
  VectorXd mean = rows.colwise().mean().transpose();
  const MatrixXd centred = rows.rowwise() - mean.transpose();
  MatrixXd C = (centred.transpose() * centred) / static_cast<double>(rows.rows());
  return {std::move(mean), std::move(C)};
}

// Frame f of `next` from the model (weights w): its target joint (target >= 0) or every missing
// joint (target < 0), least-squares fitted to the frame's observed coordinates.
void fill_frame(const Coordinates& c, const Model& model, const VectorXd& w, Index target, std::size_t f,
                MatrixXd& next) {
  const MatrixXd& V = model.basis;
  const Index k = V.cols();
  const std::uint8_t* o = c.frame_obs(f);
  const bool any_target = target >= 0 ? !o[static_cast<std::size_t>(target)] : std::count(o, o + c.Jm, 0) > 0;
  if (!any_target) return;
  if (std::count(o, o + c.Jm, 1) == 0) return;  // nothing to fit the frame to
  // Least-squares coefficients on the observed coordinates: (V_o^T V_o) c = V_o^T y_o,
  // with V_o^T V_o = I - V_m^T V_m (V is orthonormal).
  MatrixXd A = MatrixXd::Identity(k, k);
  VectorXd y = VectorXd::Zero(3 * c.Jm);
  for (Index q = 0; q < c.Jm; ++q) {
    if (o[q]) {
      for (int a = 0; a < 3; ++a)
        y(3 * q + a) = w(3 * q + a) * c.Z(static_cast<Index>(f), 3 * q + a) - model.mean(3 * q + a);
    } else {
      A.noalias() -= V.middleRows(3 * q, 3).transpose() * V.middleRows(3 * q, 3);
    }
  }
  A.diagonal().array() += 1e-10;
  const VectorXd coef = A.ldlt().solve(V.transpose() * y);
  for (Index q = 0; q < c.Jm; ++q) {
    if (o[q] || (target >= 0 && q != target)) continue;
    for (int a = 0; a < 3; ++a) {
      const Index r = 3 * q + a;
      next(static_cast<Index>(f), r) = (model.mean(r) + V.row(r).dot(coef)) / w(r);
    }
  }
}

// One pass of every model over the clip: c.Z takes the new estimate; returns the largest change.
double refit(Coordinates& c, const std::vector<VectorXd>& weights, const std::vector<Index>& targets,
             bool from_complete, const PcaFillerOptions& o) {
  const FrameStatistics stats = frame_statistics(c, from_complete);
  MatrixXd next = c.Z;
  for (std::size_t m = 0; m < weights.size(); ++m) {
    const Model model = fit(stats.C, stats.mean, weights[m], o);
    const Index target = o.distance_weighting ? targets[m] : -1;
    for (std::size_t f = 0; f < c.F; ++f) fill_frame(c, model, weights[m], target, f, next);
  }
  const double change = (next - c.Z).cwiseAbs().maxCoeff();
  c.Z = std::move(next);
  return change;
}

// Back to positions (F x 3J): every modelled joint in frames where some modelled joint is observed.
Motion back_to_positions(const Motion& damaged, const Coordinates& c, const std::vector<std::size_t>& cols,
                         const VectorXd& mu, const VectorXd& sd) {
  const std::size_t F = c.F, J = damaged.joints();
  const MatrixXd P = (c.Z.array().rowwise() * sd.transpose().array()).rowwise() + mu.transpose().array();
  MatrixXd estimate = MatrixXd::Constant(static_cast<Index>(F), static_cast<Index>(3 * J), std::nan(""));
  std::vector<bool> determined(F * J, false);
  for (std::size_t f = 0; f < F; ++f)
    for (Index q = 0; q < c.Jm; ++q) {
      const std::size_t j = cols[static_cast<std::size_t>(q)];
      if (!c.any_observed(f)) continue;
      determined[f * J + j] = true;
      for (int a = 0; a < 3; ++a)
        estimate(static_cast<Index>(f), static_cast<Index>(3 * j + a)) = P(static_cast<Index>(f), 3 * q + a);
    }
  return fill_detail::assemble(damaged, estimate, determined);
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
  const std::vector<std::size_t> cols = modelled_joints(damaged);
  Coordinates c = start_coordinates(damaged, cols);
  // Normalise each coordinate by its observed mean and standard deviation.
  VectorXd mu, sd;
  observed_mean_sd(c, mu, sd);
  const MatrixXd dist = mean_distances(c);
  c.Z = (c.Z.rowwise() - mu.transpose()).array().rowwise() / sd.transpose().array();

  // The models: one per joint with gaps (weighted), or one for all (unweighted).
  const std::vector<Index> targets = gap_joints(c);
  const std::vector<VectorXd> weights = model_weights(dist, targets, c.Jm, options_);
  const std::size_t min_complete =
      options_.min_complete_frames > 0 ? options_.min_complete_frames : std::max<std::size_t>(10, cols.size());
  const bool from_complete = c.complete.size() >= min_complete;
  const std::size_t iterations = from_complete ? 1 : options_.max_iterations;
  for (std::size_t it = 0; it < iterations; ++it) {
    if (refit(c, weights, targets, from_complete, options_) < options_.tolerance) break;
  }
  return back_to_positions(damaged, c, cols, mu, sd);
}

}  // namespace ban
