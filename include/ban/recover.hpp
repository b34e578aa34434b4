// The stable recovery facade: load a model (or the shipped default) and fill the gaps of a clip.
// Any architecture a libban model file holds (BAN or a learned baseline) runs the same way.
// Torch-free (pimpl): a pipeline that includes only this header does not pay LibTorch compile
// times. For plain C, see ban/ban.h.
//
//   ban::Recoverer recoverer;                       // the shipped models/ban-cmu31.pt
//   ban::Motion filled = recoverer.fill(damaged);   // observed values pass through bit for bit
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "ban/fill/gap_filler.hpp"
#include "ban/motion.hpp"

namespace ban {

struct BAN_API RecoverOptions {
  // Model file; empty = the shipped default (see Recoverer::default_model_path()).
  std::string model_path;
  // Renames clip joints before matching them to the model's joints by name (clip name -> model
  // name), e.g. from a --joint-map file.
  std::map<std::string, std::string> joint_map;
  // false: a clip joint the model does not know, or a model joint absent from the clip, is a
  // SkeletonError listing them. true: unknown clip joints are filled by spline interpolation
  // and passed through; absent model joints are treated as missing everywhere.
  bool allow_unmatched_joints = false;
  // Windows overlap by this fraction of the model's window (cross-faded).
  double overlap = 0.5;
  // Windows per forward pass.
  int batch_size = 64;
  // Threads that run the batches when the Recoverer fills on its own (0 = one per core, 1 = the
  // calling thread only; negative is an ArgumentError). As a member of the default ensemble it
  // starts none: the ensemble's threads take its batches when they run out of members. Results
  // do not depend on it.
  int threads = 0;
  // Near a gap's edge the observed samples beside it say more than the network does, so a
  // missing sample d seconds from the nearest observed sample of its joint is
  //   w * spline + (1 - w) * network,  w = exp(-d / boundary_blend_seconds)
  // (the local spline of SplineFiller). 0 = the network alone; negative or NaN is an
  // ArgumentError. The default was chosen on the val split (docs/recovery.md).
  double boundary_blend_seconds = 0.05;
};

struct BAN_API RecoveryStats {
  std::size_t frames = 0;
  std::size_t joints = 0;
  std::size_t filled = 0;                        // (frame, joint) samples that were missing and are now filled
  std::size_t windows = 0;                       // model windows run
  double seconds = 0.0;                          // wall time of the recovery
  std::vector<std::size_t> filled_per_joint;     // in the clip's joint order
  std::vector<std::string> interpolated_joints;  // unknown to the model, filled by spline
};

struct BAN_API Recovery {
  Motion motion;  // every entry finite and observed
  RecoveryStats stats;
};

class BAN_API Recoverer : public GapFiller {
 public:
  // Loads the model now; throws IoError / CheckpointError when it cannot.
  explicit Recoverer(const RecoverOptions& options = {});
  ~Recoverer() override;
  Recoverer(Recoverer&&) noexcept;
  Recoverer& operator=(Recoverer&&) noexcept;

  // The architecture of the model file: "ban", or a learned baseline ("lstm", "fcnn").
  std::string name() const override;
  // Any length and frame rate: the clip is resampled to the model's fps, cut into overlapping
  // windows, recovered in batches, cross-faded and resampled back. Throws DataError for an empty
  // clip, no fps, or a clip with nothing observed; SkeletonError for unmatched joints.
  Motion fill(const Motion& damaged) const override;
  Recovery recover(const Motion& damaged) const;

  // The model's joints (and skeleton), frame rate and window.
  const std::vector<std::string>& joint_names() const;
  const Skeleton& skeleton() const;
  double fps() const;
  std::size_t window() const;
  const std::string& model_path() const;

  // $BAN_MODEL if set; else ban-cmu31.pt in the installed share/ban/models next to libban;
  // else the source tree's models/ (for the build tree). Throws IoError listing the places
  // looked at when none exists.
  static std::string default_model_path();
  // A model shipped with libban by its path under models/ (e.g. "baselines/lstm-cmu31.pt"): in
  // the installed share/ban/models next to libban, else the configured install prefix, else the
  // source tree. Throws IoError listing the places looked at when none exists.
  static std::string shipped_model_path(const std::string& relative_path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads a joint map: one "clip_name model_name" pair per line (tab, space or comma separated;
// '#' comments). ParseError with file and line on a malformed line or a repeated name.
BAN_API std::map<std::string, std::string> read_joint_map(const std::string& path);

}  // namespace ban
