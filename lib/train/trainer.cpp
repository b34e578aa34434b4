#include "ban/train/trainer.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "ban/dataset.hpp"
#include "ban/error.hpp"
#include "ban/io/manifest.hpp"
#include "ban/masking.hpp"
#include "ban/metrics_tensor.hpp"
#include "ban/nn/input_fill.hpp"
#include "ban/nn/loss.hpp"
#include "ban/nn/model.hpp"
#include "ban/nn/network.hpp"
#include "ban/nn/pose_prior.hpp"
#include "ban/runtime.hpp"
#include "ban/train/checkpoint.hpp"
#include "ban/train/distributed.hpp"
#include "ban/train/progress.hpp"
#include "ban/version.hpp"
#include "batch_sampler.hpp"

namespace ban {

using nlohmann::json;
using torch::Tensor;
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
using train_detail::expand3;
using train_detail::mix;
using train_detail::window_mask;

// The network options of o.architecture() and o.preset() for `inputs` features per frame.
void preset_options(const TrainerOptions& o, int64_t inputs, ModelInfo& info) {
  const Preset preset = o.preset();
  info.architecture = o.architecture();
  const nn::InputFill fill = o.input_fill();
  BanModelOptions m(inputs, o.window());
  if (info.architecture == Architecture::Lstm) {
    MaskedLSTMOptions l = preset == Preset::Paper ? MaskedLSTMOptions::paper(inputs) : MaskedLSTMOptions::cpu(inputs);
    if (preset == Preset::Tiny) l.hidden_size(16).num_layers(1).dropout(0.0);
    if (o.hidden_size() > 0) l.hidden_size(o.hidden_size());
    if (o.dropout() >= 0) l.dropout(o.dropout());
    info.lstm = l.mask_as_input(o.mask_as_input()).input_fill(fill).residual(o.residual());
  } else if (info.architecture == Architecture::Fcnn) {
    WindowFCNNOptions f = preset == Preset::Paper ? WindowFCNNOptions::paper(inputs) : WindowFCNNOptions::cpu(inputs);
    if (preset == Preset::Tiny) f.frames(16).hidden_sizes({32}).dropout(0.0);
    if (o.frames() > 0) f.frames(o.frames());
    if (o.hidden_size() > 0) f.hidden_sizes(std::vector<int64_t>(f.hidden_sizes().size(), o.hidden_size()));
    if (o.dropout() >= 0) f.dropout(o.dropout());
    info.fcnn = f.mask_as_input(o.mask_as_input()).input_fill(fill).residual(o.residual());
  } else {
    if (preset == Preset::Cpu)
      m = BanModelOptions::cpu(inputs, o.window());
    else if (preset == Preset::Paper)
      m = BanModelOptions::paper(inputs, o.window());
    else
      m = BanModelOptions(inputs, o.window()).hidden_size(16).attention_size(16).dropout(0.0);
    if (o.hidden_size() > 0) m.hidden_size(o.hidden_size());
    if (o.dropout() >= 0) m.dropout(o.dropout());
    m.input_feeding(o.input_feeding());
    m.mask_as_input(o.mask_as_input());
    m.input_fill(fill);
    m.residual(o.residual());
    m.pose_prior(o.pose_prior());
  }
  info.options = m;
}

json options_to_json(const TrainerOptions& o) {
  return json{{"data_dir", o.data_dir()},
              {"architecture", to_string(o.architecture())},
              {"preset", to_string(o.preset())},
              {"seed", o.seed()},
              {"batch_size", o.batch_size()},
              {"learning_rate", o.learning_rate()},
              {"fps", o.fps()},
              {"window", o.window()},
              {"stride", o.stride()},
              {"hidden_size", o.hidden_size()},
              {"frames", o.frames()},
              {"dropout", o.dropout()},
              {"input_feeding", nn::to_string(o.input_feeding())},
              {"mask_as_input", o.mask_as_input()},
              {"input_fill", nn::to_string(o.input_fill())},
              {"residual", o.residual()},
              {"pose_prior", o.pose_prior()},
              {"mirror", o.mirror()},
              {"bone_weight", o.bone_weight()},
              {"rotate_probability", o.rotate_probability()},
              {"init", o.init()},
              {"extremity_share", o.extremity_share()},
              {"limb_share", o.limb_share()},
              {"val_every", o.val_every()},
              {"val_protocols", o.val_protocols()},
              {"val_seed", o.val_seed()},
              {"max_clips", o.max_clips()}};
}

// The options that must not change when a run is resumed.
void check_resume_compatible(const json& stored, const json& now, const std::string& source) {
  // Keys absent from an older checkpoint's config (architecture, frames, dropout) are not compared.
  for (const char* key : {"architecture",    "preset",        "seed",
                          "batch_size",      "fps",           "window",
                          "stride",          "hidden_size",   "frames",
                          "dropout",         "input_feeding", "mask_as_input",
                          "input_fill",      "residual",      "mirror",
                          "pose_prior",      "bone_weight",   "val_protocols",
                          "val_seed",        "max_clips",     "rotate_probability",
                          "extremity_share", "limb_share"}) {
    if (stored.contains(key) && stored[key] != now[key]) {
      throw ArgumentError(std::string("--resume with a different '") + key + "' (checkpoint: " + stored[key].dump() +
                              ", now: " + now[key].dump() + ")",
                          source);
    }
  }
}

// ---- data-parallel hooks (ban/train/distributed.hpp) ----------------------------------------

// The stored config of a data-parallel run: batch_size is the global batch (what a resume keeps).
json with_world(json config, const DataParallel& dp, int64_t shards) {
  config["batch_size"] = config["batch_size"].get<int64_t>() * dp.world_size();
  config["world_size"] = dp.world_size();
  config["data_shards"] = shards;
  return config;
}

// FNV-1a of the manifests' entries: the data every rank must agree on, whatever its mount point.
std::string manifest_fingerprint(const TrainerOptions& o) {
  const io::Manifest m = io::read_manifests(io::find_manifest_dir(o.data_dir()), o.manifests());
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const io::ManifestEntry& e : m.entries) {
    for (const std::string& field : {e.clip, e.split, e.path, e.format, std::string("\n")}) {
      for (char c : field) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
    }
  }
  return std::to_string(m.entries.size()) + " entries, " + std::to_string(h);
}

// What every rank must share: the config without rank-local paths (the data and --init files
// are checked by content: the manifest's fingerprint here, the weights after the broadcast).
std::string shared_options(json config, const TrainerOptions& o) {
  config.erase("data_dir");
  config.erase("init");
  config["manifests"] = o.manifests();
  config["manifest"] = manifest_fingerprint(o);
  config["max_steps"] = o.max_steps();
  config["log_every"] = o.log_every();
  config["resume"] = o.resume();
  config["learning_rate"] = o.learning_rate();
  return config.dump();
}

// The global batch's windows per shard (one shard keeps the single-process clamp to N).
int64_t per_shard_batch(const TrainerOptions& o, const DataParallel& dp, int64_t shards, int64_t N) {
  const int64_t global = o.batch_size() * dp.world_size();
  if (shards == 1) return std::min(global, N);
  if (global % shards != 0) {
    throw ArgumentError("the global batch " + std::to_string(global) + " (world size x --batch) is not a multiple of " +
                        "--data-shards " + std::to_string(shards));
  }
  return global / shards;
}

// This rank's part of the loss over the global batch: each term weighted by the rank's share
// of the entries it averages over, so the ranks' gradients sum to the global mean's.
Tensor rank_part(const nn::LossTerms& terms, const Tensor& loss_mask, const Tensor& full, bool any_full,
                 double bone_weight, DataParallel& dp) {
  const double missing = (loss_mask == 0).sum().item<double>();
  const double frames = any_full ? full.sum().item<double>() : 0.0;
  const std::vector<double> share = dp.shares({missing, frames});
  return (1.0 - bone_weight) * share[0] * terms.reconstruction + bone_weight * share[1] * terms.bone;
}

// ---- setup ------------------------------------------------------------------------------------

void check_options(const TrainerOptions& o) {
  if (o.out().empty()) throw ArgumentError("train: --out is required");
  if (o.batch_size() <= 0 || o.window() <= 1 || o.stride() <= 0 || !(o.fps() > 0) || !(o.learning_rate() > 0)) {
    throw ArgumentError("train: batch size, window, stride, fps and learning rate must be positive");
  }
  if (o.bone_weight() < 0 || o.bone_weight() >= 1) throw ArgumentError("train: bone weight must be in [0, 1)");
}

struct RunData {
  DatasetOptions dopt;      // what the clips were loaded with (split unset)
  std::vector<Clip> clips;  // this rank's train shards, then the val split
};

RunData load_data(const TrainerOptions& o, const DataParallel& dp, int64_t shards) {
  RunData d;
  d.dopt.root(io::find_manifest_dir(o.data_dir()))
      .manifests(o.manifests())
      .fps(o.fps())
      .unit(Unit::Centimetre)
      .max_clips(o.max_clips());
  // Train and val are loaded separately so that max_clips limits each split.
  d.clips = load_clips(
      DatasetOptions(d.dopt).split("train").shard_count(shards).shards(dp.held_shards(shards)).shard_seed(o.seed()));
  // A marker set's structure comes from the training clips, and validation uses the same.
  const Skeleton structure = d.clips.front().motion.skeleton;
  for (Clip& c : load_clips(DatasetOptions(d.dopt).split("val").structure(structure))) d.clips.push_back(std::move(c));
  return d;
}

// Where a run starts: its model and training state.
struct Start {
  ModelInfo info;
  Network model;
  TrainingState state;
};

Start resume_start(const std::string& state_path, const Skeleton& skeleton, const json& config,
                   Architecture architecture) {
  if (!fs::exists(state_path)) throw ArgumentError("--resume: no checkpoint at '" + state_path + "'");
  LoadedModel loaded = load_checkpoint(state_path, &skeleton);
  if (!loaded.state) throw CheckpointError("not a resumable checkpoint (no training state)", state_path);
  check_resume_compatible(json::parse(loaded.state->config_json), config, state_path);
  if (loaded.info.architecture != architecture) {
    throw ArgumentError(std::string("--resume with a different 'architecture' (checkpoint: ") +
                            to_string(loaded.info.architecture) + ", now: " + to_string(architecture) + ")",
                        state_path);
  }
  return {loaded.info, loaded.network, *loaded.state};
}

// The init model with the pose prior's input channels added: every parameter copied, the ones
// whose last (input) dimension grew padded with zeros; the output layer starts at 0, so the
// widened (residual) model starts as the prior's estimate itself and training learns the
// correction to it from the init model's features.
Start widened_with_pose_prior(const LoadedModel& loaded) {
  ModelInfo info = loaded.info;
  info.options.pose_prior(true);
  Network wide = make_network(info);
  auto old_params = loaded.network.module().named_parameters();
  torch::NoGradGuard no_grad;
  for (auto& p : wide.module().named_parameters()) {
    const Tensor* from = old_params.find(p.key());
    Tensor& to = p.value();
    if (!from || from->dim() != to.dim()) throw ArgumentError("--pose-prior: cannot widen parameter " + p.key());
    if (from->sizes() == to.sizes()) {
      to.copy_(*from);
      continue;
    }
    const int64_t last = to.dim() - 1;
    if (from->sizes().slice(0, last) != to.sizes().slice(0, last) || from->size(last) > to.size(last))
      throw ArgumentError("--pose-prior: cannot widen parameter " + p.key());
    to.zero_();
    to.narrow(last, 0, from->size(last)).copy_(*from);
  }
  if (info.options.residual()) {
    wide.ban()->output->weight.zero_();
    wide.ban()->output->bias.zero_();
  }
  return {info, wide, {}};
}

Start init_start(const TrainerOptions& o, const Skeleton& skeleton) {
  LoadedModel loaded = load_checkpoint(o.init(), &skeleton);
  if (loaded.info.architecture != o.architecture()) {
    throw ArgumentError(std::string("--init model is of architecture ") + to_string(loaded.info.architecture) +
                            ", not " + to_string(o.architecture()),
                        o.init());
  }
  if (loaded.info.fps != o.fps()) throw ArgumentError("--init model runs at another fps than --fps", o.init());
  if (o.architecture() == Architecture::Ban && loaded.info.options.window() != o.window()) {
    throw ArgumentError("--init model has window " + std::to_string(loaded.info.options.window()) + ", not --window " +
                            std::to_string(o.window()),
                        o.init());
  }
  if (o.pose_prior() && o.architecture() == Architecture::Ban && !loaded.info.options.pose_prior())
    return widened_with_pose_prior(loaded);
  return {loaded.info, loaded.network, {}};
}

Start fresh_start(const TrainerOptions& o, const RunData& data, DataParallel& dp) {
  const Skeleton& skeleton = data.clips.front().motion.skeleton;
  Start s;
  preset_options(o, 3 * static_cast<int64_t>(skeleton.size()), s.info);
  s.info.skeleton = skeleton;
  s.info.fps = o.fps();
  s.info.preprocess = data.dopt.preprocess();
  s.info.preprocess.frame(frame_joints_for(skeleton, s.info.preprocess.frame()));  // as prepare_clip did
  s.info.normaliser = dp.fit_normaliser(data.clips);
  torch::manual_seed(static_cast<std::uint64_t>(mix(o.seed(), 0xA11CE)));
  s.model = make_network(s.info);
  return s;
}

// The resumed state, the --init model or a fresh one, in training mode.
Start start_model(const TrainerOptions& o, const RunData& data, const json& config, DataParallel& dp) {
  const Skeleton& skeleton = data.clips.front().motion.skeleton;
  Start s = o.resume()          ? resume_start(o.out() + ".train", skeleton, config, o.architecture())
            : !o.init().empty() ? init_start(o, skeleton)
                                : fresh_start(o, data, dp);
  if (!o.resume()) s.state.config_json = config.dump();
  s.model.module().train();
  return s;
}

void restore_optimizer(torch::optim::Adam& optimizer, const TrainingState& state, double learning_rate) {
  torch::serialize::InputArchive archive;
  archive.load_from(state.optimizer.data(), state.optimizer.size());
  optimizer.load(archive);
  // The learning rate asked for now wins, so a resumed run can anneal (--lr may change on
  // resume and is logged). LibTorch 1.13's load() keeps the constructed options (checked);
  // setting them here keeps that true if a later load() restores the stored ones.
  for (auto& group : optimizer.param_groups()) {
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(learning_rate);
  }
}

// The pose prior fitted on the complete frames of the training windows that start at a multiple
// of T (each frame counts about once, every clip is in), joints that do not move with the body
// decoupled. Data-parallel: over every rank's windows (each rank holds other clips).
void set_pose_prior(Start& start, const MotionWindows& windows, DataParallel& dp) {
  std::vector<int64_t> starts_at_multiples;  // non-overlapping windows: each frame about once, every clip
  for (std::size_t i = 0; i < windows.windows().size(); ++i)
    if (windows.windows()[i].start % windows.window() == 0) starts_at_multiples.push_back(static_cast<int64_t>(i));
  const Tensor idx = torch::tensor(starts_at_multiples, torch::kLong);
  const Tensor x = windows.data().index_select(0, idx).reshape({-1, windows.data().size(2)});
  const Tensor full = windows.observed().index_select(0, idx).reshape({-1, windows.observed().size(2)}).all(1);
  nn::PosePrior prior = dp.fit_pose_prior(x.index({full}));
  nn::decouple_unbounded_joints(prior);
  start.model.ban()->set_pose_prior(prior);
}

// ---- validation -------------------------------------------------------------------------------

// The fixed validation masks: per protocol the val windows it fits in and their masks.
struct ValSet {
  std::vector<std::string> names;
  std::vector<Tensor> index;  // window indices per protocol
  std::vector<Tensor> masks;  // [N, T, J] kept-mask per protocol
};

ValSet fixed_val_masks(const TrainerOptions& o, const MotionWindows& windows, int64_t J) {
  ValSet val;
  for (std::size_t p = 0; p < o.val_protocols().size(); ++p) {
    const MaskProtocol protocol = parse_mask_protocol(o.val_protocols()[p]);
    std::vector<int64_t> idx;
    std::vector<Tensor> masks;
    for (std::size_t i = 0; i < windows.windows().size(); ++i) {
      const auto& w = windows.windows()[i];
      if (protocol.kind == MaskProtocol::Kind::LongGap && std::lround(protocol.seconds * o.fps()) >= w.frames) continue;
      masks.push_back(window_mask(protocol, w.frames, windows.window(), J, o.fps(), mix(o.val_seed(), mix(p, i))));
      idx.push_back(static_cast<int64_t>(i));
    }
    if (idx.empty()) continue;
    val.names.push_back(to_string(protocol));
    val.index.push_back(torch::tensor(idx, torch::kLong));
    val.masks.push_back(torch::stack(masks));
  }
  return val;
}

// Per-window factor from normalised units to centimetres: normaliser scale / clip scale (a).
Tensor cm_factor(const MotionWindows& w, const Normaliser& normaliser, const std::vector<Clip>& clips) {
  std::vector<double> f;
  for (const auto& win : w.windows()) {
    f.push_back(normaliser.scale() / clips[static_cast<std::size_t>(win.clip)].transform.scale.item<double>());
  }
  return torch::tensor(f, torch::kFloat32);
}

// RMSE (cm) per protocol on the fixed validation masks, of the model and of the bar it must
// clear (per-window linear interpolation).
class Validator {
 public:
  Validator(const TrainerOptions& o, const MotionWindows& windows, const std::vector<Clip>& clips,
            const Normaliser& normaliser, const Skeleton& skeleton)
      : windows_(windows),
        skeleton_(skeleton),
        J_(static_cast<int64_t>(skeleton.size())),
        cm_(windows.windows().empty() ? Tensor() : cm_factor(windows, normaliser, clips)),
        val_(fixed_val_masks(o, windows, J_)) {}

  bool empty() const { return val_.names.empty(); }

  // The model's scores (empty without validation windows; NaN when the masks remove nothing).
  std::map<std::string, double> model(Network& model) const {
    std::map<std::string, double> out;
    if (empty()) return out;
    torch::NoGradGuard no_grad;
    model.module().eval();
    for (std::size_t p = 0; p < val_.names.size(); ++p) {
      MetricsAccumulator acc(skeleton_);
      const int64_t n = val_.index[p].size(0);
      for (int64_t s = 0; s < n; s += 64) add_part(acc, model, p, s, std::min(n, s + 64));
      out[val_.names[p]] = acc.total().rmse;
    }
    model.module().train();
    return out;
  }

  // The scores of a fill without training: per-window linear interpolation, or the pose prior.
  std::map<std::string, double> linear() const {
    return fill_scores([](const Tensor& x, const Tensor& m) { return nn::linear_fill(x, m); });
  }
  std::map<std::string, double> prior(const nn::PosePrior& prior) const {
    return fill_scores(
        [&](const Tensor& x, const Tensor& m) { return nn::pose_prior_fill(x, m, prior, nn::linear_fill(x, m)); });
  }

 private:
  template <class Fill>
  std::map<std::string, double> fill_scores(const Fill& fill) const {
    std::map<std::string, double> out;
    for (std::size_t p = 0; p < val_.names.size(); ++p) {
      const Tensor x = windows_.data().index_select(0, val_.index[p]);
      const Tensor obs = windows_.observed().index_select(0, val_.index[p]);
      const Tensor keep = val_.masks[p] & obs;
      const Tensor cm = cm_.index_select(0, val_.index[p]).view({-1, 1, 1});
      MetricsAccumulator acc(skeleton_);
      add(acc, cm_positions(x, cm), cm_positions(fill(x, expand3(keep, J_)), cm), keep, {}, obs);
      out[val_.names[p]] = acc.total().rmse;
    }
    return out;
  }

  // Protocol p's windows [begin, end) recovered by the model, into acc.
  void add_part(MetricsAccumulator& acc, Network& model, std::size_t p, int64_t begin, int64_t end) const {
    const Tensor idx = val_.index[p].slice(0, begin, end);
    const Tensor x = windows_.data().index_select(0, idx);
    const Tensor obs = windows_.observed().index_select(0, idx);
    const Tensor keep = val_.masks[p].slice(0, begin, end) & obs;
    const Tensor y = model.forward(x, expand3(keep, J_).to(torch::kFloat32));
    const Tensor cm = cm_.index_select(0, idx).view({-1, 1, 1});
    add(acc, cm_positions(x, cm), cm_positions(y, cm), keep, {}, obs);
  }
  Tensor cm_positions(const Tensor& x, const Tensor& cm) const { return (x * cm).view({-1, windows_.window(), J_, 3}); }

  const MotionWindows& windows_;
  const Skeleton& skeleton_;
  int64_t J_;
  Tensor cm_;
  ValSet val_;
};

// The mean over the protocols that scored anything (a protocol whose masks remove nothing from
// these clips has no RMSE); NaN when none did.
double mean_scored(const std::map<std::string, double>& scores) {
  double sum = 0;
  std::size_t scored = 0;
  for (const auto& [k, v] : scores) {
    if (std::isnan(v)) continue;
    sum += v;
    ++scored;
  }
  return scored ? sum / static_cast<double>(scored) : std::numeric_limits<double>::quiet_NaN();
}

// "val 4.21 cm (best 4.02)" for the progress line: the mean over every protocol.
std::string val_text(const std::map<std::string, double>& scores, double best) {
  double m = 0;
  for (const auto& [k, v] : scores) m += v / static_cast<double>(scores.size());
  char buf[64];
  std::snprintf(buf, sizeof buf, "val %.2f cm (best %.2f)", m, best);
  return buf;
}

// ---- one step -----------------------------------------------------------------------------------

// What the loss needs besides the batch: the bones and the way back to the local frame.
struct LossContext {
  nn::BoneList bones;
  Tensor mean;  // [1, 1, 3 J] kFloat32
  float scale;
  int64_t J;
  double bone_weight;
};

LossContext loss_context(const Skeleton& skeleton, const Normaliser& normaliser, double bone_weight) {
  LossContext c;
  for (const auto& [p, ch] : skeleton.bones()) c.bones.emplace_back(p, ch);
  c.J = static_cast<int64_t>(skeleton.size());
  c.mean = normaliser.mean().to(torch::kFloat32).reshape({1, 1, 3 * c.J});
  c.scale = static_cast<float>(normaliser.scale());
  c.bone_weight = bone_weight;
  return c;
}

// Forward and eq. 9 on one batch: this rank's part of the loss (all of it on one process). The
// bone term is over the frames with every joint known, in the local frame.
Tensor batch_loss(Network& model, const train_detail::TrainBatch& batch, const LossContext& c, DataParallel& dp) {
  const Tensor y = model.forward(batch.x, batch.input_mask);
  const Tensor full = batch.observed.all(-1).view({-1});
  const bool any_full = c.bone_weight > 0 && full.any().item<bool>();
  const nn::Unnormalise to_local = [&](const Tensor& z) {
    return (z * c.scale + c.mean).view({-1, c.J, 3}).index({full}).unsqueeze(0);
  };
  const nn::LossTerms terms =
      nn::joint_loss(y, batch.x, batch.loss_mask, any_full ? c.bones : nn::BoneList{}, to_local,
                     nn::LossOptions().reconstruction_weight(1.0 - c.bone_weight).bone_weight(c.bone_weight));
  return dp.world_size() == 1 ? terms.total : rank_part(terms, batch.loss_mask, full, any_full, c.bone_weight, dp);
}

// ---- bookkeeping --------------------------------------------------------------------------------

// Wall time of this invocation, and in total with the resumed run's.
struct RunClock {
  Clock::time_point started = Clock::now();
  double before = 0;
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - started).count(); }
  double total() const { return before + elapsed(); }
};

// The training losses: the mean since the last log record, of the first and the last 10 steps.
class LossStats {
 public:
  void add(double l) {
    sum_ += l;
    ++count_;
    if (first_count_ < 10) {
      first_sum_ += l;
      ++first_count_;
    }
    recent_[static_cast<std::size_t>(recent_count_++ % 10)] = l;
  }
  // The mean since the last call.
  double take_mean() {
    const double m = sum_ / static_cast<double>(count_);
    sum_ = 0;
    count_ = 0;
    return m;
  }
  double recent_mean() const {
    const int64_t n = std::min<int64_t>(recent_count_, 10);
    return std::accumulate(recent_.begin(), recent_.begin() + n, 0.0) / static_cast<double>(n);
  }
  double first_mean() const { return first_count_ ? first_sum_ / static_cast<double>(first_count_) : 0.0; }

 private:
  double sum_ = 0, first_sum_ = 0;
  int64_t count_ = 0, first_count_ = 0, recent_count_ = 0;
  std::array<double, 10> recent_{};
};

// [distributed] per-rank throughput between log records: busy = this rank's own work.
class Throughput {
 public:
  explicit Throughput(double now) : mark_(now) {}
  void add_step(double busy, double allreduce) {
    busy_ += busy;
    allreduce_ += allreduce;
    ++steps_;
  }
  // `record` with the rates since the last call.
  json take(json record, DataParallel& dp, int64_t batch_size, const RunClock& clock) {
    const double wall = clock.elapsed() - mark_;
    const double local = static_cast<double>(steps_) * static_cast<double>(batch_size);
    record["world_size"] = dp.world_size();
    record["steps_per_second"] = static_cast<double>(steps_) / wall;
    record["samples_per_second"] = local * static_cast<double>(dp.world_size()) / wall;
    record["rank_samples_per_second"] = dp.gather(local / busy_);
    record["allreduce_bytes"] = dp.allreduce_bytes();
    record["allreduce_seconds_per_step"] = allreduce_ / static_cast<double>(steps_);  // rank 0's
    busy_ = 0;
    allreduce_ = 0;
    steps_ = 0;
    mark_ = clock.elapsed();
    return record;
  }

 private:
  double busy_ = 0, allreduce_ = 0, mark_;
  int64_t steps_ = 0;
};

// ---- the loop -----------------------------------------------------------------------------------

std::string state_path(const TrainerOptions& o) { return o.out() + ".train"; }

// [distributed] every rank starts from rank 0's weights and step (checked to agree).
void broadcast_start(DataParallel& dp, Network& model, int64_t step, bool resumed) {
  std::vector<Tensor> start = model.module().parameters();
  start.push_back(torch::tensor({static_cast<double>(step)}, torch::kDouble));
  dp.broadcast_and_check(start, resumed ? "resumed weights and step" : "initial weights");
}

// The log, opened for append, with the records that precede the first step.
JsonlLog start_log(const TrainerOptions& o, const DataParallel& dp, const TrainingState& state,
                   const std::map<std::string, double>& linear_val) {
  JsonlLog log(dp.is_root() ? o.log_path() : std::string());
  if (o.resume()) {
    // Steps after the saved one and before a kill are logged again by this run: readers take
    // the last record per step (or drop records after a resume's step).
    log.write(
        json{{"type", "resume"}, {"step", state.step}, {"seconds", state.seconds}, {"from", state_path(o)}}.dump());
  }
  if (!linear_val.empty()) {
    log.write(
        json{{"type", "baseline"}, {"method", "linear (per window)"}, {"step", state.step}, {"rmse_cm", linear_val}}
            .dump());
  }
  return log;
}

// Which windows each step takes: a fixed permutation per epoch (per data shard), so step s
// always sees the same windows.
ShardSampler shard_sampler(const TrainerOptions& o, const DataParallel& dp, const MotionWindows& windows,
                           const std::vector<Clip>& clips, int64_t shards) {
  std::vector<int64_t> window_shard;
  for (const auto& w : windows.windows()) window_shard.push_back(clips[static_cast<std::size_t>(w.clip)].shard);
  const auto N = static_cast<int64_t>(windows.windows().size());
  return ShardSampler(window_shard, dp.held_shards(shards), per_shard_batch(o, dp, shards, N), o.seed());
}

train_detail::BatchOptions batch_options(const TrainerOptions& o) {
  return train_detail::BatchOptions()
      .seed(o.seed())
      .fps(o.fps())
      .mirror(o.mirror())
      .rotate_probability(o.rotate_probability())
      .extremity_share(o.extremity_share())
      .limb_share(o.limb_share());
}

// Steps until a limit or a signal, with the log records, validations (best model kept) and
// resumable checkpoints along the way.
class TrainingLoop {
 public:
  TrainingLoop(const TrainerOptions& o, DataParallel& dp, const json& config, const RunData& data, Start& start,
               torch::optim::Adam& optimizer, const MotionWindows& windows, const Validator& validator, JsonlLog log,
               int64_t shards)
      : o_(o),
        dp_(dp),
        config_(config),
        data_root_(data.dopt.root()),
        info_(start.info),
        model_(start.model),
        state_(start.state),
        optimizer_(optimizer),
        parameters_(start.model.module().parameters()),
        validator_(validator),
        log_(std::move(log)),
        loss_(loss_context(data.clips.front().motion.skeleton, start.info.normaliser, o.bone_weight())),
        clock_{Clock::now(), start.state.seconds},
        last_checkpoint_(Clock::now()),
        progress_(start.state.step, o.max_steps(), o.max_minutes() * 60.0, o.progress() && dp.is_root()),
        batches_(windows, data.clips.front().motion.skeleton, start.info.normaliser,
                 shard_sampler(o, dp, windows, data.clips, shards), batch_options(o)),
        throughput_(clock_.elapsed()) {}

  TrainResult run() {
    while (!stop_before_step()) after_step(step());
    progress_.finish();
    finish();
    return result();
  }

 private:
  // The step limit, or the ranks agreeing to stop (a time limit or signal on any rank).
  bool stop_before_step() {
    if (o_.max_steps() > 0 && state_.step >= o_.max_steps()) return true;
    const StopReason stop = dp_.begin_step(
        state_.step, o_.max_minutes() > 0 && clock_.elapsed() >= o_.max_minutes() * 60.0, stop_requested());
    if (stop == StopReason::Signal) result_.interrupted = true;
    return stop != StopReason::None;
  }

  // One optimiser step; the loss averaged over the ranks.
  double step() {
    const double started = clock_.elapsed();
    const train_detail::TrainBatch batch = batches_.batch(state_.step);
    torch::manual_seed(mix(o_.seed() ^ 0xD0, static_cast<std::uint64_t>(state_.step)) +
                       static_cast<std::uint64_t>(dp_.rank()));  // dropout
    const Tensor loss = batch_loss(model_, batch, loss_, dp_);
    optimizer_.zero_grad();
    loss.backward();
    const double busy = clock_.elapsed() - started;
    const double l = dp_.allreduce_gradients(parameters_, loss.item<double>());  // [distributed]
    throughput_.add_step(busy, clock_.elapsed() - started - busy);
    optimizer_.step();
    ++state_.step;
    if (!std::isfinite(l))
      throw DataError("training diverged: loss is not finite at step " + std::to_string(state_.step));
    return l;
  }

  void after_step(double l) {
    stats_.add(l);
    result_.last_loss = stats_.recent_mean();
    if (state_.step % o_.log_every() == 0) {
      log_.write(throughput_
                     .take(json{{"type", "step"},
                                {"step", state_.step},
                                {"loss", stats_.take_mean()},
                                {"lr", o_.learning_rate()},
                                {"seconds", clock_.total()}},
                           dp_, o_.batch_size(), clock_)
                     .dump());
    }
    if (o_.val_every() > 0 && state_.step % o_.val_every() == 0) {
      validate();
      if (!result_.last_validation.empty()) val_text_ = val_text(result_.last_validation, state_.best_score);
    }
    progress_.update(state_.step, l, val_text_);
    if (std::chrono::duration<double>(Clock::now() - last_checkpoint_).count() >= o_.checkpoint_seconds()) save_state();
  }

  // Rank 0: scores the model, keeps it when it is the best so far, logs.
  void validate() {
    if (!dp_.is_root()) return;
    const std::map<std::string, double> scores = validator_.model(model_);
    if (scores.empty()) return;
    const double mean_rmse = mean_scored(scores);
    const bool best = mean_rmse < state_.best_score;
    if (best) save_best(scores, mean_rmse);
    result_.last_validation = scores;
    log_.write(json{{"type", "val"},
                    {"step", state_.step},
                    {"rmse_cm", scores},
                    {"mean_rmse_cm", mean_rmse},
                    {"best", best},
                    {"seconds", clock_.total()}}
                   .dump());
  }

  void save_best(const std::map<std::string, double>& scores, double mean_rmse) {
    state_.best_score = mean_rmse;
    state_.best_step = state_.step;
    ModelInfo best_info = info_;
    best_info.training_json =
        json{{"steps", state_.step},          {"seconds", clock_.total()}, {"val_rmse_cm", scores},
             {"val_mean_rmse_cm", mean_rmse}, {"config", config_},         {"data", "CMU train split of " + data_root_}}
            .dump();
    save_checkpoint(o_.out(), best_info, model_);
  }

  // Rank 0: the resumable checkpoint (weights, Adam state, progress).
  void save_state() {
    if (!dp_.is_root()) return;
    state_.seconds = clock_.total();
    torch::serialize::OutputArchive archive;
    optimizer_.save(archive);
    std::ostringstream os;
    archive.save_to(os);
    state_.optimizer = os.str();
    info_.training_json = json{
        {"steps", state_.step},
        {"seconds", state_.seconds},
        {"best_step", state_.best_step},
        {"config", config_}}.dump();
    save_checkpoint(state_path(o_), info_, model_, &state_);
    last_checkpoint_ = Clock::now();
  }

  void finish() {
    // Always leave a best model behind: validate once more unless this step was just validated.
    if (!result_.interrupted && (o_.val_every() <= 0 || state_.step % o_.val_every() != 0 || !fs::exists(o_.out())))
      validate();
    if (dp_.is_root() && !fs::exists(o_.out()) && validator_.empty()) {
      ModelInfo final_info = info_;
      final_info.training_json =
          json{{"steps", state_.step}, {"config", config_}, {"note", "no validation windows"}}.dump();
      save_checkpoint(o_.out(), final_info, model_);
    }
    save_state();
    log_.write(json{{"type", "end"},
                    {"step", state_.step},
                    {"seconds", state_.seconds},
                    {"interrupted", result_.interrupted},
                    {"best_mean_rmse_cm", std::isfinite(state_.best_score) ? json(state_.best_score) : json(nullptr)}}
                   .dump());
  }

  TrainResult result() const {
    TrainResult r = result_;
    r.step = state_.step;
    r.rank = dp_.rank();
    r.world_size = dp_.world_size();
    r.seconds = state_.seconds;
    r.best_score = state_.best_score;
    r.best_step = state_.best_step;
    r.first_loss = stats_.first_mean();
    return r;
  }

  const TrainerOptions& o_;
  DataParallel& dp_;
  const json& config_;
  const std::string data_root_;
  ModelInfo& info_;
  Network& model_;
  TrainingState& state_;
  torch::optim::Adam& optimizer_;
  const std::vector<Tensor> parameters_;
  const Validator& validator_;
  JsonlLog log_;
  const LossContext loss_;
  const RunClock clock_;
  Clock::time_point last_checkpoint_;
  ProgressLine progress_;
  const train_detail::BatchSampler batches_;
  Throughput throughput_;
  LossStats stats_;
  TrainResult result_;
  std::string val_text_;
};

}  // namespace

const char* to_string(Preset preset) noexcept {
  switch (preset) {
    case Preset::Paper:
      return "paper";
    case Preset::Tiny:
      return "tiny";
    case Preset::Cpu:
      break;
  }
  return "cpu";
}

Preset parse_preset(const std::string& text) {
  for (Preset p : {Preset::Cpu, Preset::Paper, Preset::Tiny})
    if (text == to_string(p)) return p;
  throw ArgumentError("unknown preset '" + text + "' (use cpu, paper or tiny)");
}

TrainResult train(const TrainerOptions& o) {
  apply_thread_policy();
  check_options(o);
  DataParallel dp(resolve_identity(o.distributed()));  // [distributed] one process unless configured
  const int64_t shards = o.data_shards() > 0 ? o.data_shards() : dp.world_size();
  const json config = with_world(options_to_json(o), dp, shards);
  dp.check_same_options(shared_options(config, o));

  const RunData data = load_data(o, dp, shards);
  Start start = start_model(o, data, config, dp);
  torch::optim::Adam optimizer(start.model.module().parameters(), torch::optim::AdamOptions(o.learning_rate()));
  if (o.resume()) restore_optimizer(optimizer, start.state, o.learning_rate());
  broadcast_start(dp, start.model, start.state.step, o.resume());

  const int64_t T = o.window();
  const MotionWindows train_windows(data.clips, start.info.normaliser, WindowOptions().window(T).stride(o.stride()),
                                    "train");
  const MotionWindows val_windows(data.clips, start.info.normaliser, WindowOptions().window(T).stride(T), "val");
  if (train_windows.windows().empty()) throw DataError("no training windows", data.dopt.root());
  if (start.info.options.pose_prior() && !o.resume()) set_pose_prior(start, train_windows, dp);
  const Validator validator(o, val_windows, data.clips, start.info.normaliser, data.clips.front().motion.skeleton);
  const std::map<std::string, double> linear_val = validator.linear();

  JsonlLog log = start_log(o, dp, start.state, linear_val);
  if (start.info.options.pose_prior() && !validator.empty()) {
    log.write(json{{"type", "baseline"},
                   {"method", "pose prior (per frame)"},
                   {"step", start.state.step},
                   {"rmse_cm", validator.prior(start.model.ban()->pose_prior())}}
                  .dump());
  }
  install_stop_handlers();
  return TrainingLoop(o, dp, config, data, start, optimizer, train_windows, validator, std::move(log), shards).run();
}

}  // namespace ban
