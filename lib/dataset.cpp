#include "ban/dataset.hpp"

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <random>

#include "ban/convention.hpp"
#include "ban/error.hpp"
#include "ban/io/manifest.hpp"
#include "ban/marker_tree.hpp"
#include "ban/up_axis.hpp"
#include "ban/motion_tensor.hpp"

namespace ban {

namespace fs = std::filesystem;

namespace {

bool wanted(const std::vector<std::string>& list, const std::string& value) {
  return list.empty() || std::find(list.begin(), list.end(), value) != list.end();
}

void check_same_joints(const std::vector<Clip>& clips) {
  for (const Clip& c : clips) {
    if (c.motion.skeleton.names() != clips.front().motion.skeleton.names() ||
        c.motion.skeleton.parents() != clips.front().motion.skeleton.parents()) {
      throw SkeletonError("clip '" + c.name + "' does not have the joints of clip '" + clips.front().name +
                              "' (a dataset needs one skeleton layout)",
                          c.path);
    }
  }
}

// The shard of each of n entries: position k of a shuffle seeded by shard_seed gets k mod S.
std::vector<int64_t> deal_shards(std::size_t n, const DatasetOptions& options) {
  const int64_t count = options.shard_count();
  if (count < 1) throw ArgumentError("dataset shard count must be at least 1");
  for (int64_t s : options.shards())
    if (s < 0 || s >= count)
      throw ArgumentError("dataset shard " + std::to_string(s) + " is not in [0, " + std::to_string(count) + ")");
  std::vector<int64_t> shard(n, 0);
  if (count == 1) return shard;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::mt19937_64 rng(options.shard_seed());
  std::shuffle(order.begin(), order.end(), rng);
  for (std::size_t k = 0; k < n; ++k) shard[order[k]] = static_cast<int64_t>(k) % count;
  return shard;
}

bool wanted_shard(const std::vector<int64_t>& shards, int64_t shard) {
  return std::find(shards.begin(), shards.end(), shard) != shards.end();
}

std::vector<const Motion*> pointers(const std::vector<Motion>& motions) {
  std::vector<const Motion*> out;
  for (const Motion& m : motions) out.push_back(&m);
  return out;
}

// Whether the clips are a marker set (no bones) that needs a tree built from the data.
bool needs_structure(const std::vector<Motion>& motions, const DatasetOptions& options) {
  return options.structure().empty() && !motions.empty() && motions.front().skeleton.bones().empty();
}

// `motion` with its joints in the order of `target` when it has target's names in another order
// (OpenCap's subjects list the same markers in two orders); unchanged otherwise.
Motion in_order_of(Motion motion, const Skeleton& target) {
  if (target.empty() || motion.skeleton.names() == target.names()) return motion;
  const auto map = map_by_names(motion.skeleton, target);
  if (!map) return motion;  // check_same_joints names the clip
  Skeleton reordered(target.names(), std::vector<int>(target.size(), -1));
  if (!motion.skeleton.bones().empty()) reordered = target;
  Motion out = to_model_order(motion, reordered, *map);
  out.up = motion.up;
  out.file_unit_metres = motion.file_unit_metres;
  return out;
}

// The motion with the structure it is prepared with: its own bones, else `structure` (same names,
// in any order).
Motion with_structure(Motion motion, const Skeleton& structure) {
  if (!motion.skeleton.bones().empty() || motion.skeleton.empty()) return motion;
  motion = in_order_of(std::move(motion), structure);
  if (structure.empty()) {
    motion.skeleton = rigid_marker_tree({&motion});
    return motion;
  }
  if (structure.names() != motion.skeleton.names()) {
    throw SkeletonError("the clip's markers are not those of the dataset's structure (" +
                            std::to_string(motion.skeleton.size()) + " names against " +
                            std::to_string(structure.size()) + ")",
                        motion.source);
  }
  motion.skeleton = structure;
  return motion;
}

// Every motion in the joint order of options.structure() (when given) or of the first motion.
void align_joint_order(std::vector<Motion>& motions, const DatasetOptions& options) {
  if (motions.empty()) return;
  const Skeleton target = options.structure().empty() ? motions.front().skeleton : options.structure();
  for (Motion& m : motions) m = in_order_of(std::move(m), target);
}

// The rigid marker tree over every matching entry (read again when only some shards were read).
// Distances do not depend on the up axis, so the files are used as read.
Skeleton marker_tree(const io::Manifest& manifest, const std::vector<const io::ManifestEntry*>& matching,
                     const std::vector<Motion>& motions, std::size_t read_count) {
  if (read_count == matching.size()) return rigid_marker_tree(pointers(motions));
  std::vector<Motion> all;
  for (const io::ManifestEntry* e : matching)
    all.push_back(in_order_of(io::read_entry(manifest, *e), motions[0].skeleton));
  return rigid_marker_tree(pointers(all));
}

}  // namespace

Clip prepare_clip(Motion motion, const DatasetOptions& options, std::string name, std::string activity,
                  std::string split) {
  if (motion.frames() == 0) throw DataError("clip has no frames", motion.source);
  motion.validate();
  motion = with_structure(turn_to_y_up(motion, resolve_up_axis(motion)), options.structure());
  Clip clip;
  clip.path = motion.source;
  clip.name = name.empty() ? fs::path(motion.source).stem().string() : std::move(name);
  clip.activity = std::move(activity);
  clip.split = std::move(split);
  if (motion.unit != options.unit()) motion = convert_units(motion, options.unit());
  clip.motion = resample(motion, options.fps());
  if (clip.motion.frames() == 0) throw DataError("clip has no frames after resampling", motion.source);
  PreprocessOptions popt = options.preprocess();
  popt.frame(frame_joints_for(clip.motion.skeleton, popt.frame()));
  const Preprocessor pre(clip.motion.skeleton, popt);
  clip.observed = observed_tensor(clip.motion);
  Preprocessed local = pre.to_local(positions_tensor(clip.motion), clip.observed);
  clip.local = local.data;
  clip.transform = local.transform;
  return clip;
}

std::vector<Clip> load_clips(const DatasetOptions& options) {
  const std::string& split = options.split();
  if (split != "train" && split != "val" && split != "all") {
    throw ArgumentError("dataset split must be train, val or all, got '" + split + "'");
  }
  const io::Manifest manifest = io::read_manifests(options.root(), options.manifests());
  const std::vector<std::string> formats =
      options.formats().empty() ? std::vector<std::string>{io::main_format(manifest)} : options.formats();
  std::vector<const io::ManifestEntry*> matching;
  for (const io::ManifestEntry& e : manifest.entries) {
    if (split != "all" && e.split != split) continue;
    if (!wanted(options.activities(), e.activity) || !wanted(formats, e.format)) continue;
    if (options.max_clips() > 0 && matching.size() >= options.max_clips()) break;
    matching.push_back(&e);
  }
  const std::vector<int64_t> shard = deal_shards(matching.size(), options);
  std::vector<std::size_t> read;  // the entries of the wanted shards
  for (std::size_t k = 0; k < matching.size(); ++k) {
    if (options.shards().empty() || wanted_shard(options.shards(), shard[k])) read.push_back(k);
  }
  if (read.empty()) throw DataError("no clip in the manifest matches the dataset filters and shards", options.root());
  std::vector<Motion> motions;
  for (std::size_t k : read) motions.push_back(io::read_entry(manifest, *matching[k]));
  align_joint_order(motions, options);
  DatasetOptions prepared = options;
  if (needs_structure(motions, options)) prepared.structure(marker_tree(manifest, matching, motions, read.size()));
  std::vector<Clip> clips;
  for (std::size_t i = 0; i < read.size(); ++i) {
    const io::ManifestEntry& e = *matching[read[i]];
    clips.push_back(prepare_clip(std::move(motions[i]), prepared, e.clip, e.activity, e.split));
    clips.back().shard = shard[read[i]];
  }
  check_same_joints(clips);
  return clips;
}

std::vector<Clip> load_clip_files(const std::vector<std::string>& paths, const DatasetOptions& options) {
  std::vector<Motion> motions;
  io::LoadOptions load;
  load.convention_end_sites = false;  // as read_entry: the clips share one layout
  for (const std::string& path : paths) {
    if (options.max_clips() > 0 && motions.size() >= options.max_clips()) break;
    motions.push_back(io::read_motion(path, load));
  }
  if (motions.empty()) throw DataError("no clip files given");
  align_joint_order(motions, options);
  DatasetOptions prepared = options;
  if (needs_structure(motions, options)) prepared.structure(rigid_marker_tree(pointers(motions)));
  std::vector<Clip> clips;
  for (Motion& m : motions) clips.push_back(prepare_clip(std::move(m), prepared));
  check_same_joints(clips);
  return clips;
}

Normaliser fit_normaliser(const std::vector<Clip>& clips) {
  std::vector<at::Tensor> local, observed;
  for (const Clip& c : clips) {
    if (c.split != "train") continue;
    local.push_back(c.local);
    observed.push_back(c.observed);
  }
  if (local.empty()) throw DataError("no training clips to fit the normaliser on");
  return Normaliser::fit(local, observed);
}

MotionWindows::MotionWindows(const std::vector<Clip>& clips, const Normaliser& normaliser, const WindowOptions& options,
                             const std::string& split)
    : options_(options) {
  const int64_t t = options.window();
  if (t <= 0 || options.stride() <= 0) throw ArgumentError("window and stride must be positive");
  if (!normaliser.defined()) throw ArgumentError("dataset windows need a fitted normaliser");
  joints_ = normaliser.joints();

  std::vector<at::Tensor> data, observed;
  for (std::size_t c = 0; c < clips.size(); ++c) {
    const Clip& clip = clips[c];
    if (split != "all" && clip.split != split) continue;
    if (clip.local.size(1) != joints_) {
      throw SkeletonError("clip '" + clip.name + "' has " + std::to_string(clip.local.size(1)) +
                              " joints, the normaliser " + std::to_string(joints_),
                          clip.path);
    }
    const int64_t f = clip.local.size(0);
    const at::Tensor hidden = clip.observed.logical_not().unsqueeze(-1);
    const at::Tensor normalised = normaliser.forward(clip.local).masked_fill(hidden, 0.0).to(at::kFloat);
    auto add = [&](int64_t start, int64_t frames) {
      at::Tensor d = at::zeros({t, joints_ * 3}, at::kFloat);
      at::Tensor o = at::zeros({t, joints_}, at::kBool);
      d.narrow(0, 0, frames).copy_(normalised.narrow(0, start, frames).reshape({frames, joints_ * 3}));
      o.narrow(0, 0, frames).copy_(clip.observed.narrow(0, start, frames));
      data.push_back(d);
      observed.push_back(o);
      windows_.push_back({static_cast<int64_t>(c), start, frames});
    };
    if (f < t) {
      if (options.pad_short()) add(0, f);
      continue;
    }
    int64_t start = 0;
    for (; start + t <= f; start += options.stride()) add(start, t);
    if (start - options.stride() + t < f) add(f - t, t);  // cover the tail
  }
  if (data.empty()) {
    data_ = at::zeros({0, t, joints_ * 3}, at::kFloat);
    observed_ = at::zeros({0, t, joints_}, at::kBool);
  } else {
    data_ = at::stack(data);
    observed_ = at::stack(observed);
  }
}

torch::data::Example<> MotionWindows::get(size_t index) {
  if (index >= windows_.size()) {
    throw ArgumentError("window " + std::to_string(index) + " is out of range (" + std::to_string(windows_.size()) +
                        " windows)");
  }
  const auto i = static_cast<int64_t>(index);
  return {data_[i], observed_[i]};
}

}  // namespace ban
