#include "ban/fill/sr_l1.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "ban/error.hpp"
#include "ban/util/atomic_file.hpp"
#include "../util/parallel.hpp"
#include "baseline_support.hpp"
#include "lasso.hpp"
#include "lasso_path.hpp"
#include "../util/check.hpp"

#include <nlohmann/json.hpp>

namespace ban {

namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

void check_options(const SrL1Options& o) {
  BAN_CHECK(o.lambda > 0.0 && o.tolerance > 0.0 && o.max_iterations > 0 && o.max_atoms > 0, ArgumentError,
            "SR-L1 lambda, tolerance, max_iterations and max_atoms must be positive");
}

// Removes each axis' mean over the joints of the rows (3 per joint): the free translation.
void centre_axes(MatrixXd& A) {
  const Index joints = A.rows() / 3;
  for (int a = 0; a < 3; ++a) {
    Eigen::RowVectorXd mean = Eigen::RowVectorXd::Zero(A.cols());
    for (Index q = 0; q < joints; ++q) mean += A.row(3 * q + a);
    mean /= static_cast<double>(joints);
    for (Index q = 0; q < joints; ++q) A.row(3 * q + a) -= mean;
  }
}

// Lasso codes for the columns of Y over dictionary D (both already centred), in single precision
// (twice the SIMD width of double; the codes are refitted or used as they are, and the fill error
// is centimetres against float rounding of 1e-7 relative): lasso.hpp.
MatrixXd lasso(const MatrixXd& D_in, const MatrixXd& Y_in, const SrL1Options& o) {
  const Index N = D_in.cols(), B = Y_in.cols();
  MatrixXd codes = o.solver == SrL1Solver::path ? fill_detail::lasso_path_codes(D_in, Y_in, o.lambda)
                                                : fill_detail::lasso_codes(D_in.cast<float>(), Y_in.cast<float>(),
                                                                           {o.lambda, o.tolerance, o.max_iterations})
                                                      .cast<double>();
  if (o.debias) {
    for (Index b = 0; b < B; ++b) {
      std::vector<Index> support;
      const double top = codes.col(b).cwiseAbs().maxCoeff();
      for (Index i = 0; i < N; ++i)
        if (std::abs(codes(i, b)) > 1e-6 * top) support.push_back(i);
      if (support.empty() || static_cast<Index>(support.size()) > D_in.rows()) continue;
      MatrixXd Ds(D_in.rows(), static_cast<Index>(support.size()));
      for (std::size_t s = 0; s < support.size(); ++s) Ds.col(static_cast<Index>(s)) = D_in.col(support[s]);
      const VectorXd coef = Ds.colPivHouseholderQr().solve(Y_in.col(b));
      codes.col(b).setZero();
      for (std::size_t s = 0; s < support.size(); ++s) codes(support[s], b) = coef(static_cast<Index>(s));
    }
  }
  return codes;
}

}  // namespace

SrL1Filler::SrL1Filler(SrL1Options options) : options_(options) { check_options(options_); }

SrL1Filler::SrL1Filler(const std::vector<Motion>& training, SrL1Options options) : options_(options) {
  check_options(options_);
  if (training.empty()) throw ArgumentError("SR-L1 needs at least one training clip");
  const Skeleton& skeleton = training.front().skeleton;
  std::vector<double> poses;
  for (const Motion& m : training) {
    if (m.skeleton.names() != skeleton.names())
      throw SkeletonError("SR-L1 training clips must share one skeleton", m.source);
    m.validate();
    const std::size_t J = m.joints();
    for (std::size_t f = 0; f < m.frames(); ++f) {
      bool all = true;
      for (std::size_t j = 0; j < J && all; ++j) all = m.is_observed(f, j);
      if (all) poses.insert(poses.end(), m.pose(f), m.pose(f) + 3 * J);
    }
  }
  if (poses.empty()) throw DataError("SR-L1 training clips have no fully observed frame");
  set_dictionary(std::move(poses), skeleton.size());
  joint_names_ = skeleton.names();
  turn_dictionary();
}

SrL1Filler::SrL1Filler(const std::vector<double>& poses, std::size_t joints, SrL1Options options) : options_(options) {
  check_options(options_);
  if (joints == 0 || poses.empty() || poses.size() % (3 * joints) != 0)
    throw ArgumentError("SR-L1 dictionary must be a non-empty (poses x 3 * joints) matrix");
  for (double v : poses)
    if (!std::isfinite(v)) throw ArgumentError("SR-L1 dictionary values must be finite");
  set_dictionary(poses, joints);
}

void SrL1Filler::set_dictionary(std::vector<double> poses, std::size_t joints) {
  const std::size_t D = 3 * joints, N = poses.size() / D;
  const std::size_t keep = std::min(N, options_.max_atoms);
  dictionary_.clear();
  dictionary_.reserve(keep * D);
  for (std::size_t k = 0; k < keep; ++k) {
    const std::size_t i = k * N / keep;  // evenly spaced poses
    const double* p = poses.data() + i * D;
    for (std::size_t c = 0; c < D; ++c) dictionary_.push_back(p[c] - p[c % 3]);  // root-relative
  }
  joints_ = joints;
}

// Mean length of the skeleton's bones over the frames where both ends are observed (0 if none).
static double mean_bone_length(const Motion& m) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t f = 0; f < m.frames(); ++f) {
    for (const auto& [p, c] : m.skeleton.bones()) {
      if (!m.is_observed(f, static_cast<std::size_t>(p)) || !m.is_observed(f, static_cast<std::size_t>(c))) continue;
      double d2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double d = m.at(f, static_cast<std::size_t>(c), a) - m.at(f, static_cast<std::size_t>(p), a);
        d2 += d * d;
      }
      sum += std::sqrt(d2);
      ++n;
    }
  }
  return n ? sum / static_cast<double>(n) : 0.0;
}

// Per frame, the angle that turns the first observed (left, right) pair's horizontal right - left
// vector onto +x (rotation about y); frames without one take the nearest frame's; 0 if none has.
static std::vector<double> frame_headings(const Motion& m,
                                          const std::vector<std::pair<std::string, std::string>>& pairs) {
  std::vector<std::pair<std::size_t, std::size_t>> idx;
  for (const auto& [l, r] : pairs) {
    const auto a = m.skeleton.find(l), b = m.skeleton.find(r);
    if (a && b) idx.emplace_back(*a, *b);
  }
  const std::size_t F = m.frames();
  std::vector<double> h(F, std::nan(""));
  for (std::size_t f = 0; f < F; ++f) {
    for (const auto& [a, b] : idx) {
      if (!m.is_observed(f, a) || !m.is_observed(f, b)) continue;
      const double vx = m.at(f, b, 0) - m.at(f, a, 0), vz = m.at(f, b, 2) - m.at(f, a, 2);
      if (std::hypot(vx, vz) < 1e-9) continue;
      h[f] = std::atan2(vz, vx);
      break;
    }
  }
  // Nearest known heading (forward, then backward pass by distance).
  std::vector<std::size_t> dist(F, F + 1);
  std::vector<double> out(F, 0.0);
  for (std::size_t pass = 0; pass < 2; ++pass) {
    std::size_t d = F + 1;
    double last = 0.0;
    for (std::size_t k = 0; k < F; ++k) {
      const std::size_t f = pass == 0 ? k : F - 1 - k;
      if (!std::isnan(h[f]))
        d = 0, last = h[f];
      else if (d <= F)
        ++d;
      if (d < dist[f]) dist[f] = d, out[f] = last;
    }
  }
  return out;
}

// Turns frame f of `m` by angle[f] about y (sign +1) or back (sign -1); NaN stays NaN.
static void turn_frames(Motion& m, const std::vector<double>& angle, double sign) {
  for (std::size_t f = 0; f < m.frames(); ++f) {
    const double c = std::cos(angle[f]), s = sign * std::sin(angle[f]);
    for (std::size_t j = 0; j < m.joints(); ++j) {
      const double x = m.at(f, j, 0), z = m.at(f, j, 2);
      m.at(f, j, 0) = c * x + s * z;
      m.at(f, j, 2) = -s * x + c * z;
    }
  }
}

void SrL1Filler::turn_dictionary() {
  if (!options_.heading || joints_ == 0 || joint_names_.empty()) return;
  std::vector<int> parents(joints_, -1);
  Motion atoms_motion = Motion::make(Skeleton(joint_names_, parents), atoms(), 1.0);
  atoms_motion.positions = dictionary_;
  turn_frames(atoms_motion, frame_headings(atoms_motion, options_.heading_pairs), 1.0);
  dictionary_ = atoms_motion.positions;
}

Motion SrL1Filler::fill_turned(const Motion& damaged) const {
  if (!options_.heading || joints_ == 0 || joint_names_.empty()) return fill_as_is(damaged);
  const std::vector<double> angle = frame_headings(damaged, options_.heading_pairs);
  Motion turned = damaged;
  turn_frames(turned, angle, 1.0);
  Motion out = fill_as_is(turned);
  turn_frames(out, angle, -1.0);
  for (std::size_t i = 0; i < out.observed.size(); ++i) {
    if (!damaged.observed[i]) continue;
    for (std::size_t a = 0; a < 3; ++a) out.positions[3 * i + a] = damaged.positions[3 * i + a];
  }
  return out;
}

double SrL1Filler::dictionary_bone_length(const Skeleton& skeleton) const {
  const std::size_t D = 3 * joints_;
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < atoms(); ++k) {
    const double* pose = dictionary_.data() + k * D;
    for (const auto& [p, c] : skeleton.bones()) {
      double d2 = 0.0;
      for (std::size_t a = 0; a < 3; ++a) {
        const double d = pose[3 * static_cast<std::size_t>(c) + a] - pose[3 * static_cast<std::size_t>(p) + a];
        d2 += d * d;
      }
      sum += std::sqrt(d2);
      ++n;
    }
  }
  return n ? sum / static_cast<double>(n) : 0.0;
}

Motion SrL1Filler::fill(const Motion& damaged) const {
  if (!options_.match_scale || joints_ == 0) return fill_turned(damaged);
  fill_detail::require_fillable(damaged);
  if (damaged.joints() != joints_) return fill_as_is(damaged);  // fill_as_is names the mismatch
  const double clip = mean_bone_length(damaged), dict = dictionary_bone_length(damaged.skeleton);
  if (!(clip > 0.0) || !(dict > 0.0)) return fill_turned(damaged);
  const double k = dict / clip;
  Motion scaled = damaged;
  for (double& v : scaled.positions) v *= k;
  Motion out = fill_turned(scaled);
  for (std::size_t i = 0; i < out.observed.size(); ++i) {
    for (std::size_t a = 0; a < 3; ++a) {
      const std::size_t c = 3 * i + a;
      out.positions[c] = damaged.observed[i] ? damaged.positions[c] : out.positions[c] / k;
    }
  }
  out.source = damaged.source;
  return out;
}

Motion SrL1Filler::fill_as_is(const Motion& damaged) const {
  fill_detail::require_fillable(damaged);
  const std::size_t F = damaged.frames(), J = damaged.joints(), D = 3 * J;
  if (joints_ != 0) {
    if (J != joints_ || (!joint_names_.empty() && damaged.skeleton.names() != joint_names_))
      throw SkeletonError("clip skeleton does not match the SR-L1 dictionary", damaged.source);
  }
  const MatrixXd X = fill_detail::pose_matrix(damaged);
  std::vector<bool> determined(F * J, false);
  MatrixXd estimate = MatrixXd::Constant(static_cast<Index>(F), static_cast<Index>(D), std::nan(""));

  // The dictionary, atoms as columns (D x N).
  MatrixXd dict;
  if (joints_ != 0) {
    const Index N = static_cast<Index>(atoms());
    dict = Eigen::Map<const MatrixXd>(dictionary_.data(), static_cast<Index>(D), N);
  } else {
    const std::vector<bool> has = fill_detail::observed_joints(damaged);
    std::vector<double> poses;
    for (std::size_t f = 0; f < F; ++f) {
      bool all = true;
      for (std::size_t j = 0; j < J && all; ++j) all = !has[j] || damaged.is_observed(f, j);
      if (!all) continue;
      for (std::size_t c = 0; c < D; ++c)
        poses.push_back(has[c / 3] ? X(static_cast<Index>(f), static_cast<Index>(c)) : 0.0);
    }
    if (poses.empty()) return fill_detail::assemble(damaged, estimate, determined);
    SrL1Filler self(poses, J, options_);
    dict = Eigen::Map<const MatrixXd>(self.dictionary_.data(), static_cast<Index>(D), static_cast<Index>(self.atoms()));
    // A joint the clip never observes has no values in its own dictionary: not determined.
    for (std::size_t f = 0; f < F; ++f)
      for (std::size_t j = 0; j < J; ++j) determined[f * J + j] = has[j];
  }
  if (joints_ != 0) std::fill(determined.begin(), determined.end(), true);

  // Frames that need filling, grouped by their observed pattern (one restricted dictionary each).
  std::map<std::vector<std::uint8_t>, std::vector<std::size_t>> groups;
  for (std::size_t f = 0; f < F; ++f) {
    std::vector<std::uint8_t> pattern(damaged.observed.begin() + static_cast<std::ptrdiff_t>(f * J),
                                      damaged.observed.begin() + static_cast<std::ptrdiff_t>((f + 1) * J));
    const auto seen = std::count(pattern.begin(), pattern.end(), 1);
    if (seen == static_cast<std::ptrdiff_t>(J)) continue;
    if (seen == 0) {  // nothing to fit the frame to
      for (std::size_t j = 0; j < J; ++j) determined[f * J + j] = false;
      continue;
    }
    groups[pattern].push_back(f);
  }
  // Each group writes only its own frames' rows of `estimate`, so groups run in parallel.
  std::vector<const std::pair<const std::vector<std::uint8_t>, std::vector<std::size_t>>*> work;
  for (const auto& g : groups) work.push_back(&g);
  detail::parallel_for(work.size(), options_.threads, [&](std::size_t w) {
    const std::vector<std::uint8_t>& pattern = work[w]->first;
    const std::vector<std::size_t>& frames = work[w]->second;
    std::vector<Index> rows;
    for (std::size_t j = 0; j < J; ++j)
      if (pattern[j])
        for (Index a = 0; a < 3; ++a) rows.push_back(static_cast<Index>(3 * j) + a);
    const Index n_obs = static_cast<Index>(rows.size()), B = static_cast<Index>(frames.size());
    MatrixXd Do(n_obs, dict.cols()), Y(n_obs, B);
    for (Index r = 0; r < n_obs; ++r) {
      Do.row(r) = dict.row(rows[static_cast<std::size_t>(r)]);
      for (Index b = 0; b < B; ++b)
        Y(r, b) = X(static_cast<Index>(frames[static_cast<std::size_t>(b)]), rows[static_cast<std::size_t>(r)]);
    }
    // The translation is free: fit on axis-centred coordinates, then put the offset back.
    MatrixXd Dc = Do, Yc = Y;
    centre_axes(Dc);
    centre_axes(Yc);
    const MatrixXd A = lasso(Dc, Yc, options_);
    const MatrixXd fitted = dict * A;        // D x B, every coordinate
    const MatrixXd offset_src = Y - Do * A;  // observed residual: its per-axis mean is the translation
    for (Index b = 0; b < B; ++b) {
      double t[3] = {0, 0, 0};
      for (Index r = 0; r < n_obs; ++r) t[rows[static_cast<std::size_t>(r)] % 3] += offset_src(r, b);
      for (double& v : t) v /= static_cast<double>(n_obs / 3);
      const Index f = static_cast<Index>(frames[static_cast<std::size_t>(b)]);
      for (Index c = 0; c < static_cast<Index>(D); ++c) estimate(f, c) = fitted(c, b) + t[c % 3];
    }
  });
  return fill_detail::assemble(damaged, estimate, determined);
}

void SrL1Filler::save_dictionary(const std::string& path, const std::string& unit) const {
  if (joints_ == 0) throw ArgumentError("SR-L1: no training dictionary to save", path);
  nlohmann::json poses = nlohmann::json::array();
  const std::size_t D = 3 * joints_;
  for (std::size_t k = 0; k < atoms(); ++k) {
    poses.push_back(std::vector<double>(dictionary_.begin() + static_cast<std::ptrdiff_t>(k * D),
                                        dictionary_.begin() + static_cast<std::ptrdiff_t>((k + 1) * D)));
  }
  const nlohmann::json doc{
      {"format", "ban-pose-dictionary"}, {"version", 1}, {"unit", unit}, {"joints", joint_names_}, {"poses", poses}};
  write_file_atomic(path, doc.dump() + "\n");
}

SrL1Filler SrL1Filler::load_dictionary(const std::string& path, SrL1Options options, std::string* unit) {
  const std::string text = read_file(path);
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParseError(std::string("pose dictionary: ") + e.what() + " (byte " + std::to_string(e.byte) + ")", path);
  }
  try {
    if (doc.at("format") != "ban-pose-dictionary" || doc.at("version") != 1) {
      throw ParseError("not a ban-pose-dictionary version 1 file", path);
    }
    const auto names = doc.at("joints").get<std::vector<std::string>>();
    std::vector<double> poses;
    for (const auto& row : doc.at("poses")) {
      const auto v = row.get<std::vector<double>>();
      if (v.size() != 3 * names.size())
        throw ParseError("pose dictionary: a pose does not have 3 values per joint", path);
      poses.insert(poses.end(), v.begin(), v.end());
    }
    SrL1Filler filler(poses, names.size(), options);
    filler.joint_names_ = names;
    filler.turn_dictionary();
    if (unit) *unit = doc.at("unit").get<std::string>();
    return filler;
  } catch (const nlohmann::json::exception& e) {
    throw ParseError(std::string("pose dictionary: ") + e.what(), path);
  }
}

}  // namespace ban
