// The paper's preprocessing (section 4.1), each step with an exact inverse:
//   (a) uniform height: scale each clip so its average bone length is a fixed reference;
//   (b) local reference frame per frame: root at the origin, world y up, x from the left to the
//       right shoulder projected onto the horizontal plane, z = x × y;
//   (c) normalisation to about [-1, 1]: subtract the dataset's mean pose, divide by the dataset's
//       absolute maximum (a Normaliser fitted on training data).
// Everything works on batched kFloat64 tensors: positions [..., F, J, 3] with an observed mask
// [..., F, J] (true = observed); each leading index is one clip of F frames. Only observed
// entries are used to estimate anything; every entry (observed or not) is transformed, so
// recovered values at missing entries map back too. See docs/preprocessing.md.
#pragma once

#include "ban/export.hpp"

#include <ATen/ATen.h>
#include <torch/arg.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ban/skeleton.hpp"

namespace ban {

// ---- (a) uniform height ------------------------------------------------------------------

// Mean bone length per clip over the (frame, bone) pairs whose two joints are both observed;
// bones are skeleton.bones(). Returns [...] kFloat64. Throws DataError when a clip has no such
// pair (or the skeleton has no bones).
BAN_API at::Tensor average_bone_length(const at::Tensor& positions, const at::Tensor& observed,
                                       const Skeleton& skeleton);

// ---- (b) local reference frame -----------------------------------------------------------

// Which joints define the frame. CMU defaults: the ASF joint set has one joint per bone at the
// bone's END, so the shoulders are the ends of the clavicles ("lclavicle"/"rclavicle"; the
// "lhumerus" joint is the elbow) and the hip joints are the ends of "lhipjoint"/"rhipjoint".
// The hips are the fallback when the shoulders are never observed in a clip; an empty name
// disables that fallback. An empty root puts the origin at the hip midpoint (else the centroid of
// the observed joints), as in frames where the root is missing.
struct BAN_API LocalFrameOptions {
  TORCH_ARG(std::string, root) = "root";
  TORCH_ARG(std::string, left_shoulder) = "lclavicle";
  TORCH_ARG(std::string, right_shoulder) = "rclavicle";
  TORCH_ARG(std::string, left_hip) = "lhipjoint";
  TORCH_ARG(std::string, right_hip) = "rhipjoint";
};

// Per-frame rigid transform (world → local): local = R(heading)ᵀ (p − origin), where the local
// axes in world coordinates are x = (cos h, 0, sin h), y = (0, 1, 0), z = x × y = (−sin h, 0, cos h).
struct BAN_API LocalFrame {
  at::Tensor origin;   // [..., F, 3] kFloat64
  at::Tensor heading;  // [..., F] kFloat64, radians (unwrapped over time, not limited to ±π)
};

// Estimates the frame of every frame from observed joints only (never from missing values):
//   carried joints: a frame-defining joint (root, shoulders, hips) missing in a frame is carried
//     there from the nearest frame before and the nearest after where it is observed, by the
//     least-squares rigid motion (Kabsch) of its 4 steadiest partners (the joints whose distance
//     to it varies least over the clip) observed in both frames, or their mean shift when fewer
//     than three (or collinear) are; the two carries are blended linearly in time (one side at
//     the clip's ends). Frames neither side carries (no partner observed in both) are left to:
//   origin: the root (observed or carried); other frames get it linearly interpolated in time
//     between the nearest such frames (held constant before the first and after the last). If
//     the root is never observed in a clip, the same is done with the hip midpoint (frames with
//     both hips observed or carried), then with the centroid of each frame's observed joints; a
//     clip with nothing observed gets origin 0.
//   heading: the angle of the horizontal right − left shoulder vector where both shoulders are
//     observed or carried and that vector is not (near) vertical; other frames interpolate the
//     unwrapped angle linearly in time (held at the ends). If no frame of a clip has a usable
//     shoulder pair, the hips (right − left hip) are used the same way; failing those, heading 0.
//   (Before session 20 missing frame joints were interpolated in time only: a marker set's hip
//   marker missing for 1 s of a drop jump put the origin ~20 cm off and the filled marker 21 cm.)
// Throws SkeletonError when a configured joint name is not in the skeleton.
BAN_API LocalFrame estimate_local_frame(const at::Tensor& positions, const at::Tensor& observed,
                                        const Skeleton& skeleton, const LocalFrameOptions& options = {});

// `wanted` when the skeleton has its root and shoulders; otherwise the joints of the skeleton's
// recognised naming convention (ban/convention.hpp) at the same points of the body as the CMU
// defaults (e.g. Bandai Namco: Hips, UpperArm_L/R, UpperLeg_L/R). Throws SkeletonError naming the
// closest convention when none is recognised or it lacks the root or a shoulder. A skeleton of no
// convention (a marker set) gets marker_frame_joints when it has them.
BAN_API LocalFrameOptions frame_joints_for(const Skeleton& skeleton, const LocalFrameOptions& wanted = {});

// The local frame of a marker set, from its mirrored left/right marker names (ban::mirror_joints):
// no root (the origin is the hip midpoint), the heading from the first pair whose name has
// "shoulder", "sho" or "acrom" (OpenCap R_Shoulder/L_Shoulder, Plug-in Gait and CMU LSHO/RSHO),
// the hips (and the heading when no shoulder pair exists) from the first pair with "asi", "hjc",
// "fwt", "hip", "psi", "bwt" or "troch" (ASIS, hip joint centres, CMU LFWT/RFWT). nullopt when
// neither exists.
BAN_API std::optional<LocalFrameOptions> marker_frame_joints(const Skeleton& skeleton);

// World → local and back for every entry (exact inverses up to rounding).
BAN_API at::Tensor to_local(const at::Tensor& positions, const LocalFrame& frame);
BAN_API at::Tensor from_local(const at::Tensor& local, const LocalFrame& frame);

// ---- (c) normalisation -------------------------------------------------------------------

// y = (x − mean) / scale, with mean the per-joint, per-axis mean pose [J, 3] and scale the largest
// |x − mean| over all observed training entries (one scalar, as in the paper).
class BAN_API Normaliser {
 public:
  Normaliser() = default;  // not fitted: defined() is false and forward/inverse throw
  // Throws ArgumentError unless mean is [J, 3] finite and scale is finite and > 0.
  Normaliser(at::Tensor mean, double scale);

  // Fits on local-frame training clips ([..., F, J, 3] each, with their observed masks; every
  // clip must have the same J). Only observed entries count. A joint never observed gets mean 0.
  // Throws DataError when nothing is observed or all observed values equal the mean.
  static Normaliser fit(const std::vector<at::Tensor>& positions, const std::vector<at::Tensor>& observed);

  bool defined() const noexcept { return mean_.defined(); }
  int64_t joints() const { return defined() ? mean_.size(0) : 0; }
  const at::Tensor& mean() const noexcept { return mean_; }
  double scale() const noexcept { return scale_; }

  at::Tensor forward(const at::Tensor& local) const;       // [..., J, 3] → same shape
  at::Tensor inverse(const at::Tensor& normalised) const;  // exact inverse of forward

  // {"format":"ban-normaliser","version":1,"joints":J,"mean":[[x,y,z],...],"scale":s}; doubles
  // are written so they read back bit for bit. from_json throws ParseError on malformed text.
  std::string to_json() const;
  static Normaliser from_json(const std::string& text);
  // {"mean": [J,3] kFloat64, "scale": [] kFloat64}, e.g. to store inside a checkpoint.
  std::map<std::string, at::Tensor> named_tensors() const;
  static Normaliser from_named_tensors(const std::map<std::string, at::Tensor>& tensors);

 private:
  at::Tensor mean_;
  double scale_ = 1.0;
};

// ---- the three together ------------------------------------------------------------------

struct BAN_API PreprocessOptions {
  // (a): every clip is scaled so its average bone length becomes this (in output units).
  TORCH_ARG(double, reference_bone_length) = 1.0;
  TORCH_ARG(LocalFrameOptions, frame) = {};
  // forward() writes 0 (the mean pose) at entries that are not observed, so the network input
  // holds no NaN; off keeps the transformed input value there.
  TORCH_ARG(bool, zero_missing) = true;
};

// What forward() did to each clip, so inverse() is exact.
struct BAN_API ClipTransform {
  at::Tensor scale;  // [...] factor applied in (a)
  LocalFrame frame;  // (b), in scaled units
};

// Frames [start, start + length) of a single clip's transform (origin [F, 3], heading [F]),
// e.g. for one window of the clip. Throws ArgumentError when out of range.
BAN_API ClipTransform slice_frames(const ClipTransform& transform, int64_t start, int64_t length);

struct BAN_API Preprocessed {
  at::Tensor data;  // [..., F, J, 3] kFloat64
  ClipTransform transform;
};

class BAN_API Preprocessor {
 public:
  Preprocessor() = default;
  // Throws SkeletonError when a joint named in options.frame() is not in the skeleton.
  Preprocessor(Skeleton skeleton, PreprocessOptions options = {}, Normaliser normaliser = {});

  // (a) + (b): local-frame positions (what Normaliser::fit takes) and the transform.
  Preprocessed to_local(const at::Tensor& positions, const at::Tensor& observed) const;
  // Exact inverse of to_local (every entry).
  at::Tensor from_local(const at::Tensor& local, const ClipTransform& transform) const;

  // (a) + (b) + (c); needs a fitted normaliser (ArgumentError otherwise).
  Preprocessed forward(const at::Tensor& positions, const at::Tensor& observed) const;
  // Exact inverse of forward (every entry, so recovered values at missing entries map back).
  at::Tensor inverse(const at::Tensor& data, const ClipTransform& transform) const;

  const Skeleton& skeleton() const noexcept { return skeleton_; }
  const PreprocessOptions& options() const noexcept { return options_; }
  const Normaliser& normaliser() const noexcept { return normaliser_; }
  void set_normaliser(Normaliser normaliser);

 private:
  Skeleton skeleton_;
  PreprocessOptions options_;
  Normaliser normaliser_;
};

}  // namespace ban
