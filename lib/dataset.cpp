#include "ban/dataset.hpp"

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <random>

#include "ban/error.hpp"
#include "ban/io/manifest.hpp"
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

}  // namespace

Clip prepare_clip(Motion motion, const DatasetOptions& options, std::string name, std::string activity,
                  std::string split) {
  if (motion.frames() == 0) throw DataError("clip has no frames", motion.source);
  motion.validate();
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
  std::vector<Clip> clips;
  for (std::size_t k = 0; k < matching.size(); ++k) {
    if (!options.shards().empty() && !wanted_shard(options.shards(), shard[k])) continue;
    const io::ManifestEntry& e = *matching[k];
    clips.push_back(prepare_clip(io::read_entry(manifest, e), options, e.clip, e.activity, e.split));
    clips.back().shard = shard[k];
  }
  if (clips.empty()) throw DataError("no clip in the manifest matches the dataset filters and shards", options.root());
  check_same_joints(clips);
  return clips;
}

std::vector<Clip> load_clip_files(const std::vector<std::string>& paths, const DatasetOptions& options) {
  std::vector<Clip> clips;
  for (const std::string& path : paths) {
    if (options.max_clips() > 0 && clips.size() >= options.max_clips()) break;
    clips.push_back(prepare_clip(io::read_motion(path), options));
  }
  if (clips.empty()) throw DataError("no clip files given");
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
