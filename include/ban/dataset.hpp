// Training data: clips from the data manifest (or a list of files), resampled to the model's
// frame rate, preprocessed (ban/preprocess.hpp) and cut into windows of T frames, kept in memory
// and served through torch::data. Typical use:
//   auto clips = ban::load_clips(ban::DatasetOptions().root(dir));        // train + val
//   ban::Normaliser n = ban::fit_normaliser(clips);                      // train split only
//   ban::MotionWindows train(clips, n, ban::WindowOptions(), "train"), val(clips, n, {}, "val");
//   auto loader = torch::data::make_data_loader(
//       train.map(torch::data::transforms::Stack<>()), 128);              // needs <torch/torch.h>
#pragma once

#include "ban/export.hpp"

#include <torch/arg.h>
#include <torch/data/datasets/base.h>
#include <torch/data/example.h>

#include <cstdint>
#include <string>
#include <vector>

#include "ban/motion.hpp"
#include "ban/preprocess.hpp"

namespace ban {

struct BAN_API DatasetOptions {
  TORCH_ARG(std::string, root);  // folder holding manifest.tsv
  // Manifest files (or folders: every manifest*.tsv in them) to read instead of
  // <root>/manifest.tsv, relative to root unless absolute; e.g. {"manifest.tsv",
  // "manifest-extra.tsv"} or {"."}. See ban::io::read_manifests.
  TORCH_ARG(std::vector<std::string>, manifests) = {};
  TORCH_ARG(std::string, split) = "all";                 // "train", "val" or "all"
  TORCH_ARG(std::vector<std::string>, activities) = {};  // empty = every activity
  // Formats to load; empty = the manifest's main format (io::main_format: the CMU manifests' AMC,
  // whose bvh_samples duplicate AMC clips under other joint names; a BVH-only manifest's BVH).
  TORCH_ARG(std::vector<std::string>, formats) = {};
  TORCH_ARG(double, fps) = 30.0;       // model frame rate (ban::resample)
  TORCH_ARG(Unit, unit) = Unit::File;  // positions of Clip::motion
  TORCH_ARG(PreprocessOptions, preprocess) = {};
  TORCH_ARG(std::size_t, max_clips) = 0;  // 0 = all (after filtering)
  // The bones of clips whose files give none (C3D, TRC and CSV marker sets): a skeleton with the
  // clips' marker names, e.g. the training clips' (so that validation clips share it) or a
  // model's. Empty (the default) = ban::rigid_marker_tree over the clips read (load_clips: over
  // every matching entry, whatever the shards, so that all ranks get the same tree).
  TORCH_ARG(Skeleton, structure) = {};
  // Data-parallel shards (ban/train/distributed.hpp): the matching entries (after max_clips)
  // are dealt to `shard_count` shards, entry k of a shuffle seeded by `shard_seed` to shard
  // k mod shard_count, and only the clips of the shards in `shards` are read (empty = all).
  // One shard (the default) reads every entry in manifest order.
  TORCH_ARG(int64_t, shard_count) = 1;
  TORCH_ARG(std::vector<int64_t>, shards) = {};
  TORCH_ARG(std::uint64_t, shard_seed) = 0;
};

// One preprocessed clip.
struct BAN_API Clip {
  std::string name, activity, split, path;
  Motion motion;            // resampled to options.fps, in options.unit: the ground truth
  at::Tensor local;         // [F, J, 3] kFloat64 after (a) uniform height and (b) local frame
  at::Tensor observed;      // [F, J] kBool
  ClipTransform transform;  // Preprocessor::from_local(local, transform) gives motion's positions
  int64_t shard = 0;        // DatasetOptions::shard_count's shard this clip was dealt to
};

// Turns the clip Y-up (ban::resolve_up_axis: a Z-up C3D is turned), gives a clip without bones
// options.structure() (or the rigid marker tree of the clip itself when that is empty; a
// structure with other names is a SkeletonError), resamples, converts units and runs (a) + (b),
// with the local frame's joints from frame_joints_for(skeleton, options.preprocess().frame()).
// Throws DataError for an empty clip.
BAN_API Clip prepare_clip(Motion motion, const DatasetOptions& options, std::string name = {},
                          std::string activity = {}, std::string split = "train");

// The manifests' entries of options.split / activities / formats, loaded with
// ban::io::read_motion (AMC with the entry's ASF) and prepared, only those of the wanted shards.
// Every clip must have the same joint names in the same order (SkeletonError naming the clip
// otherwise). Throws DataError when nothing matches the filters (or the shards), ArgumentError
// for a shard outside [0, shard_count).
BAN_API std::vector<Clip> load_clips(const DatasetOptions& options);
// The same for plain files (AMC needs an ASF near it, see ban::io::LoadOptions); split "train",
// activity "".
BAN_API std::vector<Clip> load_clip_files(const std::vector<std::string>& paths, const DatasetOptions& options);

// Normaliser statistics from the clips whose split is "train" (DataError if there are none).
BAN_API Normaliser fit_normaliser(const std::vector<Clip>& clips);

struct BAN_API WindowOptions {
  TORCH_ARG(int64_t, window) = 64;  // T frames
  TORCH_ARG(int64_t, stride) = 32;
  // A clip shorter than T gives one window whose frames past the clip's end are padding:
  // zeros, observed false. Off: such clips are left out.
  TORCH_ARG(bool, pad_short) = true;
};

// Windows of T frames taken every `stride` frames from each clip, plus one window flush with
// the clip's end when the stride does not reach it, so every frame is covered.
// get(i): data = [T, J*3] kFloat32 normalised positions (joint-major: x, y, z of joint 0, then
// joint 1, ...), 0 where not observed; target = [T, J] kBool observed mask.
class BAN_API MotionWindows : public torch::data::datasets::Dataset<MotionWindows> {
 public:
  struct Window {
    int64_t clip;    // index into the clips given to the constructor
    int64_t start;   // first frame in the clip
    int64_t frames;  // real frames (< T for a padded window)
  };

  // Uses the clips whose split equals `split` ("all" = every clip). Throws ArgumentError for a
  // bad window/stride and SkeletonError when the normaliser's joint count differs.
  MotionWindows(const std::vector<Clip>& clips, const Normaliser& normaliser, const WindowOptions& options = {},
                const std::string& split = "all");

  torch::data::Example<> get(size_t index) override;
  c10::optional<size_t> size() const override { return windows_.size(); }

  const std::vector<Window>& windows() const noexcept { return windows_; }
  // All windows at once: [N, T, J*3] kFloat32 and [N, T, J] kBool.
  const at::Tensor& data() const noexcept { return data_; }
  const at::Tensor& observed() const noexcept { return observed_; }
  int64_t window() const noexcept { return options_.window(); }
  int64_t joints() const noexcept { return joints_; }

 private:
  WindowOptions options_;
  int64_t joints_ = 0;
  std::vector<Window> windows_;
  at::Tensor data_, observed_;
};

}  // namespace ban
