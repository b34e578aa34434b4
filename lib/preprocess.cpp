#include "ban/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "ban/convention.hpp"
#include "ban/error.hpp"
#include "util/donor_rank.hpp"
#include "util/kabsch.hpp"

namespace ban {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string shape_of(const at::Tensor& t) {
  std::string s = "[";
  for (int64_t d = 0; d < t.dim(); ++d) s += (d ? ", " : "") + std::to_string(t.size(d));
  return s + "]";
}

// Checks positions [..., F, J, 3] / observed [..., F, J] and returns them as CPU contiguous
// kFloat64 / kBool tensors.
std::pair<at::Tensor, at::Tensor> checked(const at::Tensor& positions, const at::Tensor& observed, int64_t joints) {
  if (!positions.defined() || positions.dim() < 3 || positions.size(-1) != 3) {
    throw ArgumentError("positions must be [..., frames, joints, 3], got " +
                        (positions.defined() ? shape_of(positions) : std::string("an undefined tensor")));
  }
  if (!at::isFloatingType(positions.scalar_type())) throw ArgumentError("positions must be floating point");
  if (joints >= 0 && positions.size(-2) != joints) {
    throw ArgumentError("positions have " + std::to_string(positions.size(-2)) + " joints, the skeleton has " +
                        std::to_string(joints));
  }
  if (!observed.defined() || observed.dim() != positions.dim() - 1 ||
      observed.sizes() != positions.sizes().slice(0, positions.dim() - 1)) {
    throw ArgumentError("observed mask must be " + shape_of(positions.select(-1, 0)) + ", got " +
                        (observed.defined() ? shape_of(observed) : std::string("an undefined tensor")));
  }
  return {positions.to(at::kCPU, at::kDouble).contiguous(), observed.to(at::kCPU).ne(0).contiguous()};
}

void check_frame(const at::Tensor& positions, const LocalFrame& frame) {
  if (!frame.origin.defined() || !frame.heading.defined()) throw ArgumentError("local frame is not set");
  const auto lead = positions.sizes().slice(0, positions.dim() - 2);  // [..., F]
  if (frame.heading.sizes() != lead || frame.origin.dim() != positions.dim() - 1 ||
      frame.origin.sizes().slice(0, frame.origin.dim() - 1) != lead || frame.origin.size(-1) != 3) {
    throw ArgumentError("local frame " + shape_of(frame.origin) + "/" + shape_of(frame.heading) +
                        " does not match positions " + shape_of(positions));
  }
}

// Linear interpolation in time of the rows of `track` ([F][k], row-major) from the frames where
// `valid` is set; rows before the first / after the last valid frame take that frame's value.
// Returns false (track untouched) when no frame is valid.
bool fill_track(std::vector<double>& track, const std::vector<char>& valid, std::size_t k) {
  const std::size_t f = valid.size();
  std::optional<std::size_t> prev;
  for (std::size_t t = 0; t < f; ++t) {
    if (!valid[t]) continue;
    if (!prev) {
      for (std::size_t u = 0; u < t; ++u)
        for (std::size_t c = 0; c < k; ++c) track[u * k + c] = track[t * k + c];
    } else {
      const std::size_t a = *prev;
      for (std::size_t u = a + 1; u < t; ++u) {
        const double w = static_cast<double>(u - a) / static_cast<double>(t - a);
        for (std::size_t c = 0; c < k; ++c)
          track[u * k + c] = track[a * k + c] + w * (track[t * k + c] - track[a * k + c]);
      }
    }
    prev = t;
  }
  if (!prev) return false;
  for (std::size_t u = *prev + 1; u < f; ++u)
    for (std::size_t c = 0; c < k; ++c) track[u * k + c] = track[*prev * k + c];
  return true;
}

struct ClipView {
  const double* p;  // [F][J][3]
  const bool* o;    // [F][J]
  std::size_t frames, joints;
  const double* at(std::size_t t, std::size_t j) const { return p + (t * joints + j) * 3; }
  bool seen(std::size_t t, std::size_t j) const { return o[t * joints + j]; }
};

// A frame-defining joint in every frame: where observed, and where not, carried rigidly from the
// nearest frames where it is (carried_track).
struct JointTrack {
  std::vector<double> p;    // [F][3]
  std::vector<char> valid;  // [F]
  const double* at(std::size_t t) const { return &p[t * 3]; }
};

// Partners a missing frame-defining joint is carried by.
constexpr std::size_t kCarryPartners = 4;

Eigen::Vector3d point_at(const ClipView& clip, std::size_t t, std::size_t j) {
  const double* q = clip.at(t, j);
  return {q[0], q[1], q[2]};
}

// Up to `count` joints whose distance to j varies least (standard deviation over the frames where
// both are observed, at least two): on a body, the joints of j's own rigid segment first.
std::vector<std::size_t> steady_partners(const ClipView& clip, std::size_t j, std::size_t count) {
  std::vector<std::size_t> ranked = detail::rank_by_distance_spread(
      clip.frames, clip.joints, j, [&](std::size_t t, std::size_t k) { return point_at(clip, t, k); },
      [&](std::size_t t, std::size_t k) { return clip.seen(t, k); }, 2, std::numeric_limits<double>::infinity());
  if (ranked.size() > count) ranked.resize(count);
  return ranked;
}

// j at frame t, moved from reference frame s (j observed there) with the partners observed in
// both: their least-squares rigid motion (three or more, not collinear), else their mean shift;
// none when no partner is observed in both frames.
std::optional<Eigen::Vector3d> carried_from(const ClipView& clip, std::size_t j,
                                            const std::vector<std::size_t>& partners, std::size_t s, std::size_t t) {
  std::vector<Eigen::Vector3d> from, to;
  for (std::size_t k : partners) {
    if (!clip.seen(s, k) || !clip.seen(t, k)) continue;
    from.push_back(point_at(clip, s, k));
    to.push_back(point_at(clip, t, k));
  }
  if (from.empty()) return std::nullopt;
  const Eigen::Vector3d at_s = point_at(clip, s, j);
  if (from.size() >= 3)
    if (const auto T = detail::kabsch(from, to)) return T->R * at_s + T->t;
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) shift += to[i] - from[i];
  return at_s + shift / static_cast<double>(from.size());
}

// j's track: observed frames as they are; each other frame carried from the nearest observed
// frame before it and the nearest after (blended linearly in time where both carry, one side at
// the clip's ends); frames neither side carries stay invalid (the caller interpolates in time).
JointTrack carried_track(const ClipView& clip, std::size_t j) {
  JointTrack track{std::vector<double>(clip.frames * 3, 0.0), std::vector<char>(clip.frames, 0)};
  std::vector<std::size_t> seen_frames;
  for (std::size_t t = 0; t < clip.frames; ++t) {
    if (!clip.seen(t, j)) continue;
    std::copy(clip.at(t, j), clip.at(t, j) + 3, &track.p[t * 3]);
    track.valid[t] = 1;
    seen_frames.push_back(t);
  }
  if (seen_frames.empty() || seen_frames.size() == clip.frames) return track;
  const std::vector<std::size_t> partners = steady_partners(clip, j, kCarryPartners);
  std::size_t next = 0;  // index in seen_frames of the first observed frame after t
  for (std::size_t t = 0; t < clip.frames; ++t) {
    if (next < seen_frames.size() && seen_frames[next] <= t) ++next;
    if (track.valid[t]) continue;
    std::optional<Eigen::Vector3d> before, after;
    if (next > 0) before = carried_from(clip, j, partners, seen_frames[next - 1], t);
    if (next < seen_frames.size()) after = carried_from(clip, j, partners, seen_frames[next], t);
    if (!before && !after) continue;
    Eigen::Vector3d q;
    if (before && after) {
      const double a = static_cast<double>(seen_frames[next - 1]), b = static_cast<double>(seen_frames[next]);
      const double w = (static_cast<double>(t) - a) / (b - a);
      q = (1.0 - w) * *before + w * *after;
    } else {
      q = before ? *before : *after;
    }
    for (int c = 0; c < 3; ++c) track.p[t * 3 + c] = q[c];
    track.valid[t] = 1;
  }
  return track;
}

// The midpoint of two tracks, valid where both are.
JointTrack midpoint(const JointTrack& a, const JointTrack& b) {
  JointTrack m{std::vector<double>(a.p.size(), 0.0), std::vector<char>(a.valid.size(), 0)};
  for (std::size_t t = 0; t < m.valid.size(); ++t) {
    if (!a.valid[t] || !b.valid[t]) continue;
    for (std::size_t c = 0; c < 3; ++c) m.p[t * 3 + c] = 0.5 * (a.p[t * 3 + c] + b.p[t * 3 + c]);
    m.valid[t] = 1;
  }
  return m;
}

// The centroid of each frame's observed joints, valid where any is.
JointTrack centroid(const ClipView& clip) {
  JointTrack m{std::vector<double>(clip.frames * 3, 0.0), std::vector<char>(clip.frames, 0)};
  for (std::size_t t = 0; t < clip.frames; ++t) {
    std::size_t n = 0;
    for (std::size_t j = 0; j < clip.joints; ++j) {
      if (!clip.seen(t, j)) continue;
      for (std::size_t c = 0; c < 3; ++c) m.p[t * 3 + c] += clip.at(t, j)[c];
      ++n;
    }
    if (n == 0) continue;
    for (std::size_t c = 0; c < 3; ++c) m.p[t * 3 + c] /= static_cast<double>(n);
    m.valid[t] = 1;
  }
  return m;
}

// The origin track from `source`, interpolated in time where it is not valid; false (out
// untouched) when it is valid nowhere.
bool origin_from(JointTrack source, double* out) {
  if (!fill_track(source.p, source.valid, 3)) return false;
  std::copy(source.p.begin(), source.p.end(), out);
  return true;
}

// Heading track from the horizontal direction left → right of a joint pair.
bool heading_from(const ClipView& clip, const JointTrack& left, const JointTrack& right, double* out) {
  std::vector<double> track(clip.frames, 0.0);
  std::vector<char> valid(clip.frames, 0);
  std::optional<double> last;
  for (std::size_t t = 0; t < clip.frames; ++t) {
    if (!left.valid[t] || !right.valid[t]) continue;
    const double* l = left.at(t);
    const double* r = right.at(t);
    const double dx = r[0] - l[0], dy = r[1] - l[1], dz = r[2] - l[2];
    const double horizontal = std::hypot(dx, dz);
    // A (near) vertical shoulder line has no usable heading.
    if (!(horizontal > 1e-6 * std::sqrt(dx * dx + dy * dy + dz * dz))) continue;
    double angle = std::atan2(dz, dx);
    if (last) angle += 2.0 * kPi * std::round((*last - angle) / (2.0 * kPi));  // unwrap
    track[t] = angle;
    valid[t] = 1;
    last = angle;
  }
  if (!fill_track(track, valid, 1)) return false;
  std::copy(track.begin(), track.end(), out);
  return true;
}

std::optional<std::size_t> joint_or_none(const Skeleton& skeleton, const std::string& name) {
  if (name.empty()) return std::nullopt;
  return skeleton.index(name);  // throws SkeletonError naming the joint
}

}  // namespace

// ---- (a) -----------------------------------------------------------------------------------

at::Tensor average_bone_length(const at::Tensor& positions, const at::Tensor& observed, const Skeleton& skeleton) {
  auto [p, o] = checked(positions, observed, static_cast<int64_t>(skeleton.size()));
  const auto& bones = skeleton.bones();
  if (bones.empty()) throw DataError("the skeleton has no bones to measure");
  std::vector<int64_t> parents, children;
  for (const auto& [a, b] : bones) {
    parents.push_back(a);
    children.push_back(b);
  }
  const at::Tensor pi = at::tensor(parents, at::kLong), ci = at::tensor(children, at::kLong);
  const at::Tensor length = (p.index_select(-2, ci) - p.index_select(-2, pi)).norm(2, -1);  // [..., F, B]
  const at::Tensor valid = o.index_select(-1, ci).logical_and(o.index_select(-1, pi));
  const at::Tensor sum = length.masked_fill(valid.logical_not(), 0.0).sum({-2, -1});
  const at::Tensor count = valid.sum({-2, -1}).to(at::kDouble);
  if (count.numel() > 0 && count.min().item<double>() == 0.0) {
    throw DataError("a clip has no frame in which both joints of any bone are observed");
  }
  return sum / count;
}

// ---- (b) -----------------------------------------------------------------------------------

LocalFrame estimate_local_frame(const at::Tensor& positions, const at::Tensor& observed, const Skeleton& skeleton,
                                const LocalFrameOptions& options) {
  auto [p, o] = checked(positions, observed, static_cast<int64_t>(skeleton.size()));
  const auto root = joint_or_none(skeleton, options.root());
  const std::size_t lsh = skeleton.index(options.left_shoulder());
  const std::size_t rsh = skeleton.index(options.right_shoulder());
  const auto lhip = joint_or_none(skeleton, options.left_hip());
  const auto rhip = joint_or_none(skeleton, options.right_hip());
  const bool hips = lhip && rhip;

  const int64_t frames = p.size(-3);
  const int64_t joints = p.size(-2);
  const auto lead = p.sizes().slice(0, p.dim() - 2).vec();  // [..., F]
  const int64_t clips = frames == 0 ? 0 : p.numel() / (frames * joints * 3);
  std::vector<int64_t> origin_shape = lead;
  origin_shape.push_back(3);
  at::Tensor origin = at::zeros(origin_shape, at::kDouble);
  at::Tensor heading = at::zeros(lead, at::kDouble);
  double* origin_data = origin.data_ptr<double>();
  double* heading_data = heading.data_ptr<double>();

  for (int64_t c = 0; c < clips; ++c) {
    const ClipView clip{p.data_ptr<double>() + c * frames * joints * 3, o.data_ptr<bool>() + c * frames * joints,
                        static_cast<std::size_t>(frames), static_cast<std::size_t>(joints)};
    double* org = origin_data + c * frames * 3;
    double* head = heading_data + c * frames;

    // The frame-defining joints, carried where missing (a root or hip missing for a second of a
    // drop jump, interpolated in time, put the origin 20 cm off: docs/model.md, session 20).
    // Each source is built only when the one before it is observed nowhere.
    const bool got_origin =
        (root && origin_from(carried_track(clip, *root), org)) ||
        (hips && origin_from(midpoint(carried_track(clip, *lhip), carried_track(clip, *rhip)), org)) ||
        origin_from(centroid(clip), org);
    (void)got_origin;  // nothing observed at all: origin stays 0

    const bool got_heading = heading_from(clip, carried_track(clip, lsh), carried_track(clip, rsh), head) ||
                             (hips && heading_from(clip, carried_track(clip, *lhip), carried_track(clip, *rhip), head));
    (void)got_heading;  // no usable pair: heading stays 0
  }
  return {origin, heading};
}

at::Tensor to_local(const at::Tensor& positions, const LocalFrame& frame) {
  check_frame(positions, frame);
  const at::Tensor d = positions.to(at::kDouble) - frame.origin.to(positions.device(), at::kDouble).unsqueeze(-2);
  const at::Tensor h = frame.heading.to(positions.device(), at::kDouble).unsqueeze(-1);  // [..., F, 1]
  const at::Tensor c = h.cos(), s = h.sin();
  const at::Tensor dx = d.select(-1, 0), dy = d.select(-1, 1), dz = d.select(-1, 2);
  return at::stack({dx * c + dz * s, dy, dz * c - dx * s}, -1);
}

at::Tensor from_local(const at::Tensor& local, const LocalFrame& frame) {
  check_frame(local, frame);
  const at::Tensor h = frame.heading.to(local.device(), at::kDouble).unsqueeze(-1);
  const at::Tensor c = h.cos(), s = h.sin();
  const at::Tensor l = local.to(at::kDouble);
  const at::Tensor lx = l.select(-1, 0), ly = l.select(-1, 1), lz = l.select(-1, 2);
  return at::stack({lx * c - lz * s, ly, lx * s + lz * c}, -1) +
         frame.origin.to(local.device(), at::kDouble).unsqueeze(-2);
}

// ---- (c) -----------------------------------------------------------------------------------

Normaliser::Normaliser(at::Tensor mean, double scale) : scale_(scale) {
  if (!mean.defined() || mean.dim() != 2 || mean.size(1) != 3 || mean.size(0) == 0) {
    throw ArgumentError("normaliser mean must be [joints, 3]");
  }
  mean_ = mean.to(at::kCPU, at::kDouble).contiguous().clone();
  if (!mean_.isfinite().all().item<bool>()) throw ArgumentError("normaliser mean is not finite");
  if (!(scale > 0.0) || !std::isfinite(scale)) throw ArgumentError("normaliser scale must be finite and positive");
}

Normaliser Normaliser::fit(const std::vector<at::Tensor>& positions, const std::vector<at::Tensor>& observed) {
  if (positions.size() != observed.size()) throw ArgumentError("normaliser fit: positions and masks differ in number");
  if (positions.empty()) throw DataError("normaliser fit: no training clips");
  const int64_t joints = positions.front().defined() && positions.front().dim() >= 2 ? positions.front().size(-2) : 0;
  std::vector<std::pair<at::Tensor, at::Tensor>> clips;
  at::Tensor sum = at::zeros({joints, 3}, at::kDouble);
  at::Tensor count = at::zeros({joints}, at::kDouble);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    auto [p, o] = checked(positions[i], observed[i], joints);
    p = p.reshape({-1, joints, 3});
    o = o.reshape({-1, joints});
    sum += p.masked_fill(o.logical_not().unsqueeze(-1), 0.0).sum(0);
    count += o.sum(0).to(at::kDouble);
    clips.emplace_back(p, o);
  }
  if (count.sum().item<double>() == 0.0) throw DataError("normaliser fit: no observed entries");
  const at::Tensor mean =
      at::where(count.gt(0).unsqueeze(-1), sum / count.clamp_min(1.0).unsqueeze(-1), at::zeros_like(sum));
  double peak = 0.0;
  for (const auto& [p, o] : clips) {
    const at::Tensor dev = (p - mean).abs().masked_fill(o.logical_not().unsqueeze(-1), 0.0);
    if (dev.numel() > 0) peak = std::max(peak, dev.max().item<double>());
  }
  if (!std::isfinite(peak)) throw DataError("normaliser fit: an observed value is not finite");
  if (!(peak > 0.0)) throw DataError("normaliser fit: every observed value equals the mean pose");
  return Normaliser(mean, peak);
}

at::Tensor Normaliser::forward(const at::Tensor& local) const {
  if (!defined()) throw ArgumentError("the normaliser is not fitted");
  if (local.dim() < 2 || local.size(-1) != 3 || local.size(-2) != joints()) {
    throw ArgumentError("normaliser expects [..., " + std::to_string(joints()) + ", 3], got " + shape_of(local));
  }
  return (local.to(at::kDouble) - mean_.to(local.device())) / scale_;
}

at::Tensor Normaliser::inverse(const at::Tensor& normalised) const {
  if (!defined()) throw ArgumentError("the normaliser is not fitted");
  if (normalised.dim() < 2 || normalised.size(-1) != 3 || normalised.size(-2) != joints()) {
    throw ArgumentError("normaliser expects [..., " + std::to_string(joints()) + ", 3], got " + shape_of(normalised));
  }
  return normalised.to(at::kDouble) * scale_ + mean_.to(normalised.device());
}

std::string Normaliser::to_json() const {
  if (!defined()) throw ArgumentError("the normaliser is not fitted");
  nlohmann::json j;
  j["format"] = "ban-normaliser";
  j["version"] = 1;
  j["joints"] = joints();
  nlohmann::json rows = nlohmann::json::array();
  const double* m = mean_.data_ptr<double>();
  for (int64_t i = 0; i < joints(); ++i) rows.push_back({m[i * 3], m[i * 3 + 1], m[i * 3 + 2]});
  j["mean"] = rows;
  j["scale"] = scale_;
  return j.dump();
}

Normaliser Normaliser::from_json(const std::string& text) {
  const std::string where = "normaliser JSON";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw ParseError(std::string("normaliser JSON: ") + e.what());
  }
  try {
    if (!j.is_object() || j.value("format", std::string()) != "ban-normaliser") {
      throw ParseError("not a ban normaliser (format must be \"ban-normaliser\")");
    }
    // get<int>() on a float (1e100, 1.5) or an out-of-range integer is an undefined cast:
    // integers are checked for type and range before they are read.
    const auto positive_integer = [&](const char* key) -> std::optional<std::uint64_t> {
      const nlohmann::json& v = j.at(key);
      if (v.is_number_unsigned()) return v.get<std::uint64_t>();
      if (v.is_number_integer() && v.get<std::int64_t>() > 0) return static_cast<std::uint64_t>(v.get<std::int64_t>());
      return std::nullopt;
    };
    if (positive_integer("version") != std::uint64_t{1}) throw ParseError("unsupported normaliser version");
    const std::optional<std::uint64_t> joints = positive_integer("joints");
    if (!joints) throw ParseError("normaliser 'joints' must be a positive integer");
    const auto& rows = j.at("mean");
    if (!rows.is_array() || rows.size() != *joints) throw ParseError("normaliser mean must have 'joints' rows");
    const auto J = static_cast<int64_t>(rows.size());
    at::Tensor mean = at::empty({J, 3}, at::kDouble);
    double* m = mean.data_ptr<double>();
    for (int64_t i = 0; i < J; ++i) {
      const auto& row = rows[static_cast<std::size_t>(i)];
      if (!row.is_array() || row.size() != 3) throw ParseError("normaliser mean rows must have 3 numbers");
      for (std::size_t a = 0; a < 3; ++a) {
        if (!row[a].is_number()) throw ParseError("normaliser mean rows must have 3 numbers");
        m[i * 3 + static_cast<int64_t>(a)] = row[a].get<double>();
      }
    }
    if (!j.at("scale").is_number()) throw ParseError("normaliser scale must be a number");
    try {
      return Normaliser(mean, j.at("scale").get<double>());
    } catch (const ArgumentError& e) {
      throw ParseError(e.message());
    }
  } catch (const nlohmann::json::exception& e) {
    throw ParseError(std::string("normaliser JSON: ") + e.what());
  }
}

std::map<std::string, at::Tensor> Normaliser::named_tensors() const {
  if (!defined()) throw ArgumentError("the normaliser is not fitted");
  return {{"mean", mean_.clone()}, {"scale", at::scalar_tensor(scale_, at::kDouble)}};
}

Normaliser Normaliser::from_named_tensors(const std::map<std::string, at::Tensor>& tensors) {
  const auto mean = tensors.find("mean");
  const auto scale = tensors.find("scale");
  if (mean == tensors.end() || scale == tensors.end())
    throw ArgumentError("normaliser tensors need 'mean' and 'scale'");
  if (!scale->second.defined() || scale->second.numel() != 1)
    throw ArgumentError("normaliser 'scale' must be one number");
  return Normaliser(mean->second, scale->second.to(at::kCPU, at::kDouble).item<double>());
}

ClipTransform slice_frames(const ClipTransform& transform, int64_t start, int64_t length) {
  if (!transform.frame.heading.defined() || transform.frame.heading.dim() != 1) {
    throw ArgumentError("slice_frames needs the transform of a single clip");
  }
  const int64_t frames = transform.frame.heading.size(0);
  if (start < 0 || length < 0 || start + length > frames) {
    throw ArgumentError("frames " + std::to_string(start) + ".." + std::to_string(start + length) +
                        " are outside the clip's " + std::to_string(frames));
  }
  return {transform.scale,
          {transform.frame.origin.narrow(0, start, length), transform.frame.heading.narrow(0, start, length)}};
}

// ---- frame joints from the naming convention -------------------------------------------

namespace {

// The skeleton joint at the point of CMU-31 joint `cmu` under `match` ("" when it has none).
std::string joint_at(const Skeleton& skeleton, const ConventionMatch& match, const std::string& cmu) {
  for (const ConventionJoint& cj : match.convention->to_cmu31) {
    if (cj.cmu31 != cmu || !cj.same) continue;
    for (const std::string& name : skeleton.names()) {
      if (base_name(name) == cj.joint) return name;
    }
  }
  return {};
}

}  // namespace

std::optional<LocalFrameOptions> marker_frame_joints(const Skeleton& skeleton) {
  const std::vector<std::size_t> mirror = mirror_joints(skeleton);
  const auto shoulders = mirrored_pair_named(skeleton, mirror, {"shoulder", "sho", "acrom"});
  const auto hips = mirrored_pair_named(skeleton, mirror, {"asi", "hjc", "fwt", "hip", "psi", "bwt", "troch"});
  if (!shoulders && !hips) return std::nullopt;
  const auto& heading = shoulders ? *shoulders : *hips;
  LocalFrameOptions out;
  out.root("").left_shoulder(heading.first).right_shoulder(heading.second);
  out.left_hip(hips ? hips->first : std::string()).right_hip(hips ? hips->second : std::string());
  return out;
}

LocalFrameOptions frame_joints_for(const Skeleton& skeleton, const LocalFrameOptions& wanted) {
  if ((wanted.root().empty() || skeleton.find(wanted.root())) && skeleton.find(wanted.left_shoulder()) &&
      skeleton.find(wanted.right_shoulder())) {
    return wanted;
  }
  const std::vector<ConventionMatch> ranked = rank_conventions(skeleton.names());
  if (ranked.empty() || !ranked.front().recognised()) {
    if (auto markers = marker_frame_joints(skeleton)) return *markers;
    throw SkeletonError("no joint '" + wanted.root() + "' for the local frame, no left/right shoulder or hip " +
                        "markers, and the joint names follow " +
                        (ranked.empty() ? std::string("no shipped convention") : describe(ranked.front())));
  }
  const ConventionMatch& m = ranked.front();
  LocalFrameOptions out;
  out.root(joint_at(skeleton, m, "root"))
      .left_shoulder(joint_at(skeleton, m, "lclavicle"))
      .right_shoulder(joint_at(skeleton, m, "rclavicle"))
      .left_hip(joint_at(skeleton, m, "lhipjoint"))
      .right_hip(joint_at(skeleton, m, "rhipjoint"));
  if (out.root().empty() || out.left_shoulder().empty() || out.right_shoulder().empty()) {
    throw SkeletonError("the " + m.convention->name +
                        " joints of this skeleton have no root or shoulder for the local frame");
  }
  return out;
}

// ---- Preprocessor --------------------------------------------------------------------------

Preprocessor::Preprocessor(Skeleton skeleton, PreprocessOptions options, Normaliser normaliser)
    : skeleton_(std::move(skeleton)), options_(std::move(options)) {
  const auto& f = options_.frame();
  for (const std::string* name : {&f.left_shoulder(), &f.right_shoulder()}) skeleton_.index(*name);
  joint_or_none(skeleton_, f.root());
  joint_or_none(skeleton_, f.left_hip());
  joint_or_none(skeleton_, f.right_hip());
  if (!(options_.reference_bone_length() > 0.0) || !std::isfinite(options_.reference_bone_length())) {
    throw ArgumentError("reference bone length must be finite and positive");
  }
  set_normaliser(std::move(normaliser));
}

void Preprocessor::set_normaliser(Normaliser normaliser) {
  if (normaliser.defined() && normaliser.joints() != static_cast<int64_t>(skeleton_.size())) {
    throw ArgumentError("normaliser has " + std::to_string(normaliser.joints()) + " joints, the skeleton " +
                        std::to_string(skeleton_.size()));
  }
  normaliser_ = std::move(normaliser);
}

Preprocessed Preprocessor::to_local(const at::Tensor& positions, const at::Tensor& observed) const {
  auto [p, o] = checked(positions, observed, static_cast<int64_t>(skeleton_.size()));
  ClipTransform transform;
  transform.scale = options_.reference_bone_length() / average_bone_length(p, o, skeleton_);
  const at::Tensor scaled = p * transform.scale.unsqueeze(-1).unsqueeze(-1).unsqueeze(-1);
  transform.frame = estimate_local_frame(scaled, o, skeleton_, options_.frame());
  return {ban::to_local(scaled, transform.frame), transform};
}

at::Tensor Preprocessor::from_local(const at::Tensor& local, const ClipTransform& transform) const {
  if (!transform.scale.defined() ||
      transform.scale.sizes() != local.sizes().slice(0, std::max<int64_t>(local.dim() - 3, 0))) {
    throw ArgumentError("clip transform does not match the data " + shape_of(local));
  }
  const at::Tensor scaled = ban::from_local(local, transform.frame);
  return scaled / transform.scale.to(scaled.device()).unsqueeze(-1).unsqueeze(-1).unsqueeze(-1);
}

Preprocessed Preprocessor::forward(const at::Tensor& positions, const at::Tensor& observed) const {
  if (!normaliser_.defined()) throw ArgumentError("preprocessor: the normaliser is not fitted");
  Preprocessed out = to_local(positions, observed);
  out.data = normaliser_.forward(out.data);
  if (options_.zero_missing()) {
    out.data = out.data.masked_fill(observed.to(out.data.device()).ne(0).logical_not().unsqueeze(-1), 0.0);
  }
  return out;
}

at::Tensor Preprocessor::inverse(const at::Tensor& data, const ClipTransform& transform) const {
  if (!normaliser_.defined()) throw ArgumentError("preprocessor: the normaliser is not fitted");
  return from_local(normaliser_.inverse(data), transform);
}

}  // namespace ban
