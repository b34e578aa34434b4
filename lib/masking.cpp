#include "ban/masking.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "ban/cmu_skeleton.hpp"
#include "ban/error.hpp"

namespace ban {

namespace {

// Uniform draws from mt19937_64 with a fixed mapping (the standard distributions are not
// specified bit for bit across library implementations).
class Random {
 public:
  explicit Random(uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  int64_t below(int64_t n) {                                                     // [0, n)
    const auto v = static_cast<int64_t>(uniform() * static_cast<double>(n));
    return std::min(v, n - 1);
  }
  // Triangular distribution on [lo, hi] with mode `mode`, by inverting its CDF.
  double triangular(double lo, double mode, double hi) {
    if (!(hi > lo)) return lo;
    const double u = uniform();
    const double split = (mode - lo) / (hi - lo);
    return u < split ? lo + std::sqrt(u * (hi - lo) * (mode - lo))
                     : hi - std::sqrt((1.0 - u) * (hi - lo) * (hi - mode));
  }

 private:
  std::mt19937_64 engine_;
};

void check_size(int64_t frames, int64_t joints) {
  if (frames <= 0 || joints <= 0) {
    throw ArgumentError("mask needs at least one frame and one joint, got " + std::to_string(frames) + " x " +
                        std::to_string(joints));
  }
}

int64_t frames_for(double seconds, double fps, const char* what) {
  if (!(seconds > 0.0) || !std::isfinite(seconds)) throw ArgumentError(std::string(what) + " must be positive");
  if (!(fps > 0.0) || !std::isfinite(fps)) throw ArgumentError("mask fps must be positive");
  return std::max<int64_t>(1, static_cast<int64_t>(std::llround(seconds * fps)));
}

double parse_number(const std::string& text, const std::string& whole) {
  if (text.empty()) throw ArgumentError("mask protocol '" + whole + "': missing number");
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) {
    throw ArgumentError("mask protocol '" + whole + "': '" + text + "' is not a number");
  }
  return v;
}

// An all-kept [frames, joints] mask.
Mask full_mask(int64_t frames, int64_t joints) {
  Mask m;
  m.frames = static_cast<std::size_t>(frames);
  m.joints = static_cast<std::size_t>(joints);
  m.keep.assign(m.frames * m.joints, 1);
  return m;
}

// a AND b, same shape.
Mask both(Mask a, const Mask& b) {
  for (std::size_t i = 0; i < a.keep.size(); ++i) a.keep[i] = (a.keep[i] && b.keep[i]) ? 1 : 0;
  return a;
}

}  // namespace

std::size_t Mask::removed() const {
  std::size_t n = 0;
  for (std::uint8_t k : keep) n += k ? 0 : 1;
  return n;
}

Mask random_joint_mask(int64_t frames, int64_t joints, const RandomJointMaskOptions& options, uint64_t seed) {
  check_size(frames, joints);
  if (!(options.ratio() >= 0.0 && options.ratio() <= 1.0)) throw ArgumentError("random mask ratio must be in [0, 1]");
  if (!(options.max_fraction() > 0.0 && options.max_fraction() <= 1.0)) {
    throw ArgumentError("random mask max_fraction must be in (0, 1]");
  }
  if (!(options.mode_fraction() >= 0.0 && options.mode_fraction() <= 1.0)) {
    throw ArgumentError("random mask mode_fraction must be in [0, 1]");
  }
  const int64_t gap = frames_for(options.gap_seconds(), options.fps(), "gap length");

  Mask mask = full_mask(frames, joints);
  std::uint8_t* m = mask.keep.data();
  Random rng(seed);

  int64_t chosen = static_cast<int64_t>(std::llround(options.ratio() * static_cast<double>(joints)));
  if (options.ratio() > 0.0) chosen = std::max<int64_t>(chosen, 1);
  chosen = std::min(chosen, joints);
  std::vector<int64_t> order(static_cast<std::size_t>(joints));
  std::iota(order.begin(), order.end(), 0);
  for (int64_t i = 0; i < chosen; ++i) {  // partial Fisher–Yates
    std::swap(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(i + rng.below(joints - i))]);
  }

  const auto max_total = static_cast<int64_t>(std::floor(options.max_fraction() * static_cast<double>(frames)));
  for (int64_t i = 0; i < chosen; ++i) {
    const int64_t joint = order[static_cast<std::size_t>(i)];
    auto clear = [&](int64_t start, int64_t length) {
      for (int64_t t = start; t < start + length; ++t) m[t * joints + joint] = 0;
    };
    if (max_total < gap) {  // clip too short for a full gap
      const int64_t length = std::max<int64_t>(1, max_total);
      clear(rng.below(frames - length + 1), length);
      continue;
    }
    const double lo = static_cast<double>(gap), hi = static_cast<double>(max_total);
    const double mode = std::clamp(options.mode_fraction() * static_cast<double>(frames), lo, hi);
    const double total = rng.triangular(lo, mode, hi);
    const int64_t gaps = std::clamp<int64_t>(std::llround(total / lo), 1, max_total / gap);
    // Non-overlapping placement: pick `gaps` sorted distinct slots out of free + gaps
    // (selection sampling), slot c_k → start c_k + k (gap − 1).
    const int64_t slots = frames - gaps * gap + gaps;
    int64_t picked = 0;
    for (int64_t s = 0; s < slots && picked < gaps; ++s) {
      if (rng.uniform() * static_cast<double>(slots - s) < static_cast<double>(gaps - picked)) {
        clear(s + picked * (gap - 1), gap);
        ++picked;
      }
    }
  }
  return mask;
}

Mask long_gap_mask(int64_t frames, int64_t joints, const LongGapMaskOptions& options, uint64_t seed) {
  check_size(frames, joints);
  const int64_t length = frames_for(options.seconds(), options.fps(), "long gap length");
  if (options.joint() >= joints) {
    throw ArgumentError("long gap joint " + std::to_string(options.joint()) + " is out of range (" +
                        std::to_string(joints) + " joints)");
  }
  if (length >= frames) {
    throw DataError(
        fmt::format("a {:g} s gap ({} frames) does not fit in a clip of {} frames", options.seconds(), length, frames));
  }
  Random rng(seed);
  const int64_t joint = options.joint() >= 0 ? options.joint() : rng.below(joints);
  const int64_t start = rng.below(frames - length + 1);
  Mask mask = full_mask(frames, joints);
  for (int64_t t = start; t < start + length; ++t) mask.keep[static_cast<std::size_t>(t * joints + joint)] = 0;
  return mask;
}

Mask mask_from_motion(const Motion& motion) {
  Mask m;
  m.frames = motion.frames();
  m.joints = motion.joints();
  m.keep.resize(motion.observed.size());
  for (std::size_t i = 0; i < m.keep.size(); ++i) m.keep[i] = motion.observed[i] ? 1 : 0;
  return m;
}

MaskProtocol parse_mask_protocol(std::string_view text) {
  const std::string whole(text);
  std::vector<std::string> parts;
  std::size_t from = 0;
  while (true) {
    const std::size_t colon = whole.find(':', from);
    parts.push_back(whole.substr(from, colon == std::string::npos ? std::string::npos : colon - from));
    if (colon == std::string::npos) break;
    from = colon + 1;
  }
  MaskProtocol p;
  const std::string& kind = parts[0];
  if (kind == "random") {
    p.kind = MaskProtocol::Kind::RandomJoints;
    if (parts.size() > 2) throw ArgumentError("mask protocol '" + whole + "': use random[:RATIO]");
    if (parts.size() == 2) p.ratio = parse_number(parts[1], whole);
    if (!(p.ratio > 0.0 && p.ratio <= 1.0))
      throw ArgumentError("mask protocol '" + whole + "': ratio must be in (0, 1]");
  } else if (kind == "long-gap") {
    p.kind = MaskProtocol::Kind::LongGap;
    if (parts.size() > 3) throw ArgumentError("mask protocol '" + whole + "': use long-gap[:SECONDS[:JOINT]]");
    if (parts.size() >= 2) p.seconds = parse_number(parts[1], whole);
    if (!(p.seconds > 0.0)) throw ArgumentError("mask protocol '" + whole + "': seconds must be positive");
    if (parts.size() == 3) {
      if (parts[2].empty()) throw ArgumentError("mask protocol '" + whole + "': empty joint name");
      p.joint = parts[2];
    }
  } else if (kind == "extremity") {
    p.kind = MaskProtocol::Kind::Extremity;
    if (parts.size() > 2) throw ArgumentError("mask protocol '" + whole + "': use extremity[:SECONDS]");
    if (parts.size() == 2) p.seconds = parse_number(parts[1], whole);
    if (!(p.seconds > 0.0)) throw ArgumentError("mask protocol '" + whole + "': seconds must be positive");
  } else if (kind == "long-random") {
    p.kind = MaskProtocol::Kind::LongRandom;
    if (parts.size() > 2) throw ArgumentError("mask protocol '" + whole + "': use long-random[:RATIO]");
    if (parts.size() == 2) p.ratio = parse_number(parts[1], whole);
    if (!(p.ratio > 0.0 && p.ratio <= 1.0))
      throw ArgumentError("mask protocol '" + whole + "': ratio must be in (0, 1]");
  } else if (kind == "limb") {
    p.kind = MaskProtocol::Kind::Limb;
    if (parts.size() > 2) throw ArgumentError("mask protocol '" + whole + "': use limb[:SECONDS]");
    if (parts.size() == 2) p.seconds = parse_number(parts[1], whole);
    if (!(p.seconds > 0.0)) throw ArgumentError("mask protocol '" + whole + "': seconds must be positive");
  } else if (kind == "observed") {
    p.kind = MaskProtocol::Kind::Observed;
    if (parts.size() > 1) throw ArgumentError("mask protocol '" + whole + "': 'observed' takes no parameters");
  } else {
    throw ArgumentError("unknown mask protocol '" + whole +
                        "' (use random[:RATIO], long-gap[:SECONDS[:JOINT]], extremity[:SECONDS], long-random[:RATIO], "
                        "limb[:SECONDS] or observed)");
  }
  return p;
}

std::string to_string(const MaskProtocol& protocol) {
  switch (protocol.kind) {
    case MaskProtocol::Kind::RandomJoints:
      return fmt::format("random:{}", protocol.ratio);
    case MaskProtocol::Kind::LongGap:
      return protocol.joint.empty() ? fmt::format("long-gap:{}", protocol.seconds)
                                    : fmt::format("long-gap:{}:{}", protocol.seconds, protocol.joint);
    case MaskProtocol::Kind::Observed:
      return "observed";
    case MaskProtocol::Kind::Extremity:
      return fmt::format("extremity:{}", protocol.seconds);
    case MaskProtocol::Kind::LongRandom:
      return fmt::format("long-random:{}", protocol.ratio);
    case MaskProtocol::Kind::Limb:
      return fmt::format("limb:{}", protocol.seconds);
  }
  return "observed";
}

namespace {

// The clip's limbs: from its hierarchy, or for a clip without one (CSV) under the CMU joint names,
// from the CMU hierarchy.
std::vector<std::vector<std::size_t>> limbs_of(const Motion& motion) {
  if (!motion.skeleton.bones().empty()) return limb_chains(motion.skeleton);
  try {
    return limb_chains(cmu_skeleton_for(motion.skeleton.names()));
  } catch (const SkeletonError&) {
    return {};
  }
}

}  // namespace

Mask make_mask(const MaskProtocol& protocol, const Motion& motion, uint64_t seed) {
  const auto frames = static_cast<int64_t>(motion.frames());
  const auto joints = static_cast<int64_t>(motion.joints());
  Mask own = mask_from_motion(motion);
  switch (protocol.kind) {
    case MaskProtocol::Kind::RandomJoints:
      return both(
          std::move(own),
          random_joint_mask(frames, joints, RandomJointMaskOptions().ratio(protocol.ratio).fps(motion.fps), seed));
    case MaskProtocol::Kind::LongGap: {
      LongGapMaskOptions options = LongGapMaskOptions().seconds(protocol.seconds).fps(motion.fps);
      if (!protocol.joint.empty()) options.joint(static_cast<int64_t>(motion.skeleton.index(protocol.joint)));
      return both(std::move(own), long_gap_mask(frames, joints, options, seed));
    }
    case MaskProtocol::Kind::Extremity: {
      const std::vector<std::size_t> ends = extremity_joints(motion.skeleton);
      if (ends.empty())
        throw SkeletonError("the skeleton has no knee, ankle, elbow or wrist joint that libban knows by name",
                            motion.source);
      const std::size_t pick = std::mt19937_64(seed ^ 0xE5E5E5E5ULL)() % ends.size();
      LongGapMaskOptions options = LongGapMaskOptions().seconds(protocol.seconds).fps(motion.fps);
      options.joint(static_cast<int64_t>(ends[pick]));
      return both(std::move(own), long_gap_mask(frames, joints, options, seed));
    }
    case MaskProtocol::Kind::LongRandom:
      return both(std::move(own), random_joint_mask(frames, joints,
                                                    RandomJointMaskOptions()
                                                        .ratio(protocol.ratio)
                                                        .fps(motion.fps)
                                                        .gap_seconds(1.0)
                                                        .mode_fraction(0.7)
                                                        .max_fraction(0.95),
                                                    seed));
    case MaskProtocol::Kind::Limb: {
      const auto chains = limbs_of(motion);
      if (chains.empty())
        throw SkeletonError(
            "the limb protocol needs a skeleton with limbs (joints with children; a file without a "
            "hierarchy, such as CSV, gets one only under the CMU joint names)",
            motion.source);
      const std::size_t pick = std::mt19937_64(seed ^ 0x11AB11ABULL)() % chains.size();
      return both(std::move(own), limb_gap_mask(frames, joints, chains[pick], protocol.seconds, motion.fps, seed));
    }
    case MaskProtocol::Kind::Observed:
      return own;
  }
  return own;
}

std::vector<std::vector<std::size_t>> limb_chains(const Skeleton& skeleton, std::size_t max_joints) {
  const std::size_t J = skeleton.size();
  // Topological order: a joint's descendants come after it, so one backward pass counts them.
  std::vector<std::size_t> below(J, 1);
  for (std::size_t j = J; j-- > 0;)
    if (skeleton.parent(j) >= 0) below[static_cast<std::size_t>(skeleton.parent(j))] += below[j];
  std::vector<std::vector<std::size_t>> chains;
  for (std::size_t j = 0; j < J; ++j) {
    if (skeleton.parent(j) < 0 || below[j] < 2 || below[j] > max_joints) continue;
    std::vector<std::size_t> chain{j};
    std::vector<bool> in(J, false);
    in[j] = true;
    for (std::size_t k = j + 1; k < J; ++k)
      if (skeleton.parent(k) >= 0 && in[static_cast<std::size_t>(skeleton.parent(k))]) in[k] = true, chain.push_back(k);
    chains.push_back(std::move(chain));
  }
  return chains;
}

Mask limb_gap_mask(int64_t frames, int64_t joints, const std::vector<std::size_t>& chain, double seconds, double fps,
                   uint64_t seed) {
  if (chain.empty()) throw ArgumentError("limb gap: empty chain");
  for (std::size_t j : chain)
    if (static_cast<int64_t>(j) >= joints)
      throw ArgumentError("limb gap: joint " + std::to_string(j) + " outside [0, " + std::to_string(joints) + ")");
  Mask m = long_gap_mask(frames, joints,
                         LongGapMaskOptions().seconds(seconds).fps(fps).joint(static_cast<int64_t>(chain[0])), seed);
  for (std::size_t f = 0; f < m.frames; ++f)
    for (std::size_t j : chain) m.keep[f * m.joints + j] = m.keep[f * m.joints + chain[0]];
  return m;
}

std::vector<std::size_t> extremity_joints(const Skeleton& skeleton) {
  static const char* const names[] = {
      "lfemur", "rfemur", "ltibia", "rtibia", "lhumerus", "rhumerus", "lradius", "rradius", "LeftLeg", "RightLeg",
      "LeftFoot", "RightFoot", "LeftForeArm", "RightForeArm", "LeftHand", "RightHand",
      // Bandai Namco (joint = start of its bone: the knee is LowerLeg)
      "LowerLeg_L", "LowerLeg_R", "Foot_L", "Foot_R", "LowerArm_L", "LowerArm_R", "Hand_L", "Hand_R",
      // SMPL
      "left_knee", "right_knee", "left_ankle", "right_ankle", "left_elbow", "right_elbow", "left_wrist", "right_wrist"};
  std::vector<std::size_t> out;
  for (std::size_t j = 0; j < skeleton.size(); ++j) {
    std::string n = skeleton.name(j);
    if (const auto colon = n.rfind(':'); colon != std::string::npos) n = n.substr(colon + 1);
    for (const char* want : names) {
      if (n == want) out.push_back(j);
    }
  }
  return out;
}

Motion apply_mask(const Motion& motion, const Mask& mask) {
  const std::size_t frames = motion.frames(), joints = motion.joints();
  if (mask.frames != frames || mask.joints != joints || mask.keep.size() != frames * joints) {
    throw ArgumentError("mask must be [" + std::to_string(frames) + ", " + std::to_string(joints) + "], got [" +
                            std::to_string(mask.frames) + ", " + std::to_string(mask.joints) + "]",
                        motion.source);
  }
  const std::uint8_t* k = mask.keep.data();
  Motion out = motion;
  for (std::size_t i = 0; i < out.observed.size(); ++i) {
    if (k[i]) continue;
    out.observed[i] = 0;
    for (std::size_t a = 0; a < 3; ++a) out.positions[i * 3 + a] = std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

}  // namespace ban
