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
#include <random>
#include <sstream>

#include "ban/dataset.hpp"
#include "ban/error.hpp"
#include "ban/io/manifest.hpp"
#include "ban/masking_tensor.hpp"
#include "ban/metrics_tensor.hpp"
#include "ban/nn/input_fill.hpp"
#include "ban/nn/loss.hpp"
#include "ban/nn/model.hpp"
#include "ban/nn/network.hpp"
#include "ban/runtime.hpp"
#include "ban/train/checkpoint.hpp"
#include "ban/train/distributed.hpp"
#include "ban/train/progress.hpp"
#include "ban/version.hpp"

namespace ban {

using nlohmann::json;
using torch::Tensor;
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {  // splitmix64 of a combination
  std::uint64_t z = a * 0x9E3779B97F4A7C15ULL + b + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// The network options of o.architecture() and o.preset() for `inputs` features per frame.
void preset_options(const TrainerOptions& o, int64_t inputs, ModelInfo& info) {
  const Preset preset = o.preset();
  info.architecture = o.architecture();
  const nn::InputFill fill = o.input_fill();
  ModelOptions m(inputs, o.window());
  if (info.architecture == Architecture::lstm) {
    MaskedLSTMOptions l = preset == Preset::paper ? MaskedLSTMOptions::paper(inputs) : MaskedLSTMOptions::cpu(inputs);
    if (preset == Preset::tiny) l.hidden_size(16).num_layers(1).dropout(0.0);
    if (o.hidden_size() > 0) l.hidden_size(o.hidden_size());
    if (o.dropout() >= 0) l.dropout(o.dropout());
    info.lstm = l.mask_as_input(o.mask_as_input()).input_fill(fill).residual(o.residual());
  } else if (info.architecture == Architecture::fcnn) {
    WindowFCNNOptions f = preset == Preset::paper ? WindowFCNNOptions::paper(inputs) : WindowFCNNOptions::cpu(inputs);
    if (preset == Preset::tiny) f.frames(16).hidden_sizes({32}).dropout(0.0);
    if (o.frames() > 0) f.frames(o.frames());
    if (o.hidden_size() > 0) f.hidden_sizes(std::vector<int64_t>(f.hidden_sizes().size(), o.hidden_size()));
    if (o.dropout() >= 0) f.dropout(o.dropout());
    info.fcnn = f.mask_as_input(o.mask_as_input()).input_fill(fill).residual(o.residual());
  } else {
    if (preset == Preset::cpu)
      m = ModelOptions::cpu(inputs, o.window());
    else if (preset == Preset::paper)
      m = ModelOptions::paper(inputs, o.window());
    else
      m = ModelOptions(inputs, o.window()).hidden_size(16).attention_size(16).dropout(0.0);
    if (o.hidden_size() > 0) m.hidden_size(o.hidden_size());
    if (o.dropout() >= 0) m.dropout(o.dropout());
    m.input_feeding(o.input_feeding());
    m.mask_as_input(o.mask_as_input());
    m.input_fill(fill);
    m.residual(o.residual());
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
              {"mirror", o.mirror()},
              {"bone_weight", o.bone_weight()},
              {"rotate_probability", o.rotate_probability()},
              {"init", o.init()},
              {"extremity_share", o.extremity_share()},
              {"val_every", o.val_every()},
              {"val_protocols", o.val_protocols()},
              {"val_seed", o.val_seed()},
              {"max_clips", o.max_clips()}};
}

// The options that must not change when a run is resumed.
void check_resume_compatible(const json& stored, const json& now, const std::string& source) {
  // Keys absent from an older checkpoint's config (architecture, frames, dropout) are not compared.
  for (const char* key : {"architecture",   "preset",        "seed",        "batch_size", "fps",
                          "window",         "stride",        "hidden_size", "frames",     "dropout",
                          "input_feeding",  "mask_as_input", "input_fill",  "residual",   "mirror",
                          "bone_weight",    "val_protocols", "val_seed",    "max_clips",  "rotate_probability",
                          "extremity_share"}) {
    if (stored.contains(key) && stored[key] != now[key]) {
      throw ArgumentError(std::string("--resume with a different '") + key + "' (checkpoint: " + stored[key].dump() +
                              ", now: " + now[key].dump() + ")",
                          source);
    }
  }
}

// Index permutation that swaps left/right joints (ban::mirror_joints).
std::vector<int64_t> mirror_permutation(const Skeleton& s) {
  const std::vector<std::size_t> m = mirror_joints(s);  // ban/skeleton.hpp
  return std::vector<int64_t>(m.begin(), m.end());
}

// A damage mask [T, J] (true = kept) for a window with `frames` real frames; a long gap hits
// `joint` (-1 = a random one).
Tensor window_mask(const MaskProtocol& protocol, int64_t frames, int64_t T, int64_t J, double fps, std::uint64_t seed,
                   int64_t joint = -1) {
  Tensor m;
  if (protocol.kind == MaskProtocol::Kind::LongGap) {
    m = to_tensor(long_gap_mask(frames, J, LongGapMaskOptions().seconds(protocol.seconds).fps(fps).joint(joint), seed));
  } else {
    m = to_tensor(random_joint_mask(frames, J, RandomJointMaskOptions().ratio(protocol.ratio).fps(fps), seed));
  }
  if (frames == T) return m;
  Tensor full = torch::ones({T, J}, torch::kBool);
  full.slice(0, 0, frames).copy_(m);
  return full;
}

// The training mix: half random joints (10-40 %), half one joint missing for 0.5-2 s.
MaskProtocol training_protocol(std::uint64_t seed, int64_t frames, double fps) {
  std::mt19937_64 rng(seed);
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  const double v = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  MaskProtocol p;
  const double seconds = 0.5 + 1.5 * v;
  if (u < 0.5 && std::lround(seconds * fps) < frames) {
    p.kind = MaskProtocol::Kind::LongGap;
    p.seconds = seconds;
  } else {
    p.kind = MaskProtocol::Kind::RandomJoints;
    p.ratio = 0.1 + 0.3 * v;
  }
  return p;
}

// A uniformly random rotation (Shoemake's quaternion method) as a row-major 3x3 matrix.
std::array<float, 9> random_rotation(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  const double u1 = u(), u2 = 2 * M_PI * u(), u3 = 2 * M_PI * u();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  const double w = a * std::sin(u2), x = a * std::cos(u2), y = b * std::sin(u3), z = b * std::cos(u3);
  return {static_cast<float>(1 - 2 * (y * y + z * z)), static_cast<float>(2 * (x * y - z * w)),
          static_cast<float>(2 * (x * z + y * w)),     static_cast<float>(2 * (x * y + z * w)),
          static_cast<float>(1 - 2 * (x * x + z * z)), static_cast<float>(2 * (y * z - x * w)),
          static_cast<float>(2 * (x * z - y * w)),     static_cast<float>(2 * (y * z + x * w)),
          static_cast<float>(1 - 2 * (x * x + y * y))};
}

struct ValSet {
  std::vector<std::string> names;
  std::vector<Tensor> index;  // window indices per protocol
  std::vector<Tensor> masks;  // [N, T, J] kept-mask per protocol
};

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

}  // namespace

const char* to_string(Preset preset) noexcept {
  switch (preset) {
    case Preset::paper:
      return "paper";
    case Preset::tiny:
      return "tiny";
    case Preset::cpu:
      break;
  }
  return "cpu";
}

Preset parse_preset(const std::string& text) {
  for (Preset p : {Preset::cpu, Preset::paper, Preset::tiny})
    if (text == to_string(p)) return p;
  throw ArgumentError("unknown preset '" + text + "' (use cpu, paper or tiny)");
}

TrainResult train(const TrainerOptions& o) {
  apply_thread_policy();
  if (o.out().empty()) throw ArgumentError("train: --out is required");
  if (o.batch_size() <= 0 || o.window() <= 1 || o.stride() <= 0 || !(o.fps() > 0) || !(o.learning_rate() > 0)) {
    throw ArgumentError("train: batch size, window, stride, fps and learning rate must be positive");
  }
  if (o.bone_weight() < 0 || o.bone_weight() >= 1) throw ArgumentError("train: bone weight must be in [0, 1)");
  const Architecture architecture = o.architecture();
  const std::string state_path = o.out() + ".train";
  DataParallel dp(resolve_identity(o.distributed()));  // [distributed] one process unless configured
  const int64_t shards = o.data_shards() > 0 ? o.data_shards() : dp.world_size();
  const json config = with_world(options_to_json(o), dp, shards);
  dp.check_same_options(shared_options(config, o));

  // ---- data --------------------------------------------------------------------------------
  DatasetOptions dopt;
  dopt.root(io::find_manifest_dir(o.data_dir()))
      .manifests(o.manifests())
      .fps(o.fps())
      .unit(Unit::Centimetre)
      .max_clips(o.max_clips());
  // Train and val are loaded separately so that max_clips limits each split.
  std::vector<Clip> clips = load_clips(
      DatasetOptions(dopt).split("train").shard_count(shards).shards(dp.held_shards(shards)).shard_seed(o.seed()));
  for (Clip& c : load_clips(DatasetOptions(dopt).split("val"))) clips.push_back(std::move(c));
  const Skeleton skeleton = clips.front().motion.skeleton;
  const int64_t J = static_cast<int64_t>(skeleton.size()), D = 3 * J, T = o.window();

  // ---- model, optimizer, state (fresh or resumed) --------------------------------------------
  ModelInfo info;
  Network model;
  TrainingState state;
  state.config_json = config.dump();
  if (o.resume()) {
    if (!fs::exists(state_path)) throw ArgumentError("--resume: no checkpoint at '" + state_path + "'");
    LoadedModel loaded = load_checkpoint(state_path, &skeleton);
    if (!loaded.state) throw CheckpointError("not a resumable checkpoint (no training state)", state_path);
    check_resume_compatible(json::parse(loaded.state->config_json), config, state_path);
    if (loaded.info.architecture != architecture) {
      throw ArgumentError(std::string("--resume with a different 'architecture' (checkpoint: ") +
                              to_string(loaded.info.architecture) + ", now: " + to_string(architecture) + ")",
                          state_path);
    }
    info = loaded.info;
    model = loaded.network;
    state = *loaded.state;
  } else if (!o.init().empty()) {
    LoadedModel loaded = load_checkpoint(o.init(), &skeleton);
    if (loaded.info.architecture != architecture) {
      throw ArgumentError(std::string("--init model is of architecture ") + to_string(loaded.info.architecture) +
                              ", not " + to_string(architecture),
                          o.init());
    }
    if (loaded.info.fps != o.fps()) throw ArgumentError("--init model runs at another fps than --fps", o.init());
    if (architecture == Architecture::ban && loaded.info.options.window() != o.window()) {
      throw ArgumentError("--init model has window " + std::to_string(loaded.info.options.window()) +
                              ", not --window " + std::to_string(o.window()),
                          o.init());
    }
    info = loaded.info;
    model = loaded.network;
  } else {
    preset_options(o, D, info);
    info.skeleton = skeleton;
    info.fps = o.fps();
    info.preprocess = dopt.preprocess();
    info.preprocess.frame(frame_joints_for(skeleton, info.preprocess.frame()));  // as prepare_clip did
    info.normaliser = dp.fit_normaliser(clips);
    torch::manual_seed(static_cast<std::uint64_t>(mix(o.seed(), 0xA11CE)));
    model = make_network(info);
  }
  model.module().train();
  torch::optim::Adam optimizer(model.module().parameters(), torch::optim::AdamOptions(o.learning_rate()));
  if (o.resume()) {
    torch::serialize::InputArchive archive;
    archive.load_from(state.optimizer.data(), state.optimizer.size());
    optimizer.load(archive);
    // The learning rate asked for now wins, so a resumed run can anneal (--lr may change on
    // resume and is logged). LibTorch 1.13's load() keeps the constructed options (checked);
    // setting them here keeps that true if a later load() restores the stored ones.
    for (auto& group : optimizer.param_groups()) {
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(o.learning_rate());
    }
  }

  // [distributed] every rank starts from rank 0's weights and step (checked to agree).
  const std::vector<Tensor> parameters = model.module().parameters();
  {
    std::vector<Tensor> start = parameters;
    start.push_back(torch::tensor({static_cast<double>(state.step)}, torch::kDouble));
    dp.broadcast_and_check(start, o.resume() ? "resumed weights and step" : "initial weights");
  }

  MotionWindows train_windows(clips, info.normaliser, WindowOptions().window(T).stride(o.stride()), "train");
  MotionWindows val_windows(clips, info.normaliser, WindowOptions().window(T).stride(T), "val");
  const auto N = static_cast<int64_t>(train_windows.windows().size());
  if (N == 0) throw DataError("no training windows", dopt.root());

  // Per-window factor from normalised units to centimetres: normaliser scale / clip scale (a).
  auto cm_factor = [&](const MotionWindows& w) {
    std::vector<double> f;
    for (const auto& win : w.windows()) {
      f.push_back(info.normaliser.scale() / clips[static_cast<std::size_t>(win.clip)].transform.scale.item<double>());
    }
    return torch::tensor(f, torch::kFloat32);
  };
  const Tensor val_cm = val_windows.windows().empty() ? Tensor() : cm_factor(val_windows);

  // ---- fixed validation masks ------------------------------------------------------------------
  ValSet val;
  for (std::size_t p = 0; p < o.val_protocols().size(); ++p) {
    const MaskProtocol protocol = parse_mask_protocol(o.val_protocols()[p]);
    std::vector<int64_t> idx;
    std::vector<Tensor> masks;
    for (std::size_t i = 0; i < val_windows.windows().size(); ++i) {
      const auto& w = val_windows.windows()[i];
      if (protocol.kind == MaskProtocol::Kind::LongGap && std::lround(protocol.seconds * o.fps()) >= w.frames) continue;
      masks.push_back(window_mask(protocol, w.frames, T, J, o.fps(), mix(o.val_seed(), mix(p, i))));
      idx.push_back(static_cast<int64_t>(i));
    }
    if (idx.empty()) continue;
    val.names.push_back(to_string(protocol));
    val.index.push_back(torch::tensor(idx, torch::kLong));
    val.masks.push_back(torch::stack(masks));
  }

  const std::vector<int64_t> mirror = mirror_permutation(skeleton);
  const std::vector<std::size_t> extremities = extremity_joints(skeleton);  // ban/masking.hpp
  const Tensor mirror_index = torch::tensor(mirror, torch::kLong);
  const Tensor mean = info.normaliser.mean().to(torch::kFloat32).reshape({1, 1, D});
  const float norm_scale = static_cast<float>(info.normaliser.scale());
  nn::BoneList bones;
  for (const auto& [p, c] : skeleton.bones()) bones.emplace_back(p, c);

  auto expand3 = [&](const Tensor& m) {
    return m.unsqueeze(-1).expand({m.size(0), m.size(1), J, 3}).reshape({m.size(0), m.size(1), D});
  };

  // Mean RMSE (cm) per protocol on the fixed validation masks.
  auto validate = [&]() {
    std::map<std::string, double> out;
    if (val.names.empty()) return out;
    torch::NoGradGuard no_grad;
    model.module().eval();
    for (std::size_t p = 0; p < val.names.size(); ++p) {
      MetricsAccumulator acc(skeleton);
      const int64_t n = val.index[p].size(0);
      for (int64_t s = 0; s < n; s += 64) {
        const Tensor idx = val.index[p].slice(0, s, std::min(n, s + 64));
        const Tensor x = val_windows.data().index_select(0, idx);
        const Tensor obs = val_windows.observed().index_select(0, idx);
        const Tensor keep = val.masks[p].slice(0, s, std::min(n, s + 64)) & obs;
        const Tensor m3 = expand3(keep).to(torch::kFloat32);
        const Tensor y = model.forward(x, m3);
        const Tensor cm = val_cm.index_select(0, val.index[p].slice(0, s, std::min(n, s + 64))).view({-1, 1, 1});
        add(acc, (x * cm).view({-1, T, J, 3}), (y * cm).view({-1, T, J, 3}), keep, {}, obs);
      }
      out[val.names[p]] = acc.total().rmse;  // NaN when the masks remove nothing
    }
    model.module().train();
    return out;
  };

  // The same masks filled by per-window linear interpolation: the bar the model must clear.
  std::map<std::string, double> linear_val;
  for (std::size_t p = 0; p < val.names.size(); ++p) {
    const Tensor x = val_windows.data().index_select(0, val.index[p]);
    const Tensor obs = val_windows.observed().index_select(0, val.index[p]);
    const Tensor keep = val.masks[p] & obs;
    const Tensor cm = val_cm.index_select(0, val.index[p]).view({-1, 1, 1});
    MetricsAccumulator acc(skeleton);
    add(acc, (x * cm).view({-1, T, J, 3}), (nn::linear_fill(x, expand3(keep)) * cm).view({-1, T, J, 3}), keep, {}, obs);
    linear_val[val.names[p]] = acc.total().rmse;
  }

  JsonlLog log(dp.is_root() ? o.log_path() : std::string());
  if (o.resume()) {
    // Steps after the saved one and before a kill are logged again by this run: readers take
    // the last record per step (or drop records after a resume's step).
    log.write(json{{"type", "resume"}, {"step", state.step}, {"seconds", state.seconds}, {"from", state_path}}.dump());
  }
  if (!linear_val.empty()) {
    log.write(
        json{{"type", "baseline"}, {"method", "linear (per window)"}, {"step", state.step}, {"rmse_cm", linear_val}}
            .dump());
  }
  install_stop_handlers();
  TrainResult result;
  const auto started = Clock::now();
  const double seconds_before = state.seconds;
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - started).count(); };
  auto last_checkpoint = Clock::now();
  auto save_state = [&] {
    if (!dp.is_root()) return;
    state.seconds = seconds_before + elapsed();
    torch::serialize::OutputArchive archive;
    optimizer.save(archive);
    std::ostringstream os;
    archive.save_to(os);
    state.optimizer = os.str();
    info.training_json = json{
        {"steps", state.step},
        {"seconds", state.seconds},
        {"best_step", state.best_step},
        {"config", config}}.dump();
    save_checkpoint(state_path, info, model, &state);
    last_checkpoint = Clock::now();
  };
  auto run_validation = [&] {
    if (!dp.is_root()) return;
    auto scores = validate();
    if (scores.empty()) return;
    // The mean over the protocols that scored anything (a protocol whose masks remove nothing
    // from these clips has no RMSE).
    double mean_rmse = 0;
    std::size_t scored = 0;
    for (const auto& [k, v] : scores) {
      if (std::isnan(v)) continue;
      mean_rmse += v;
      ++scored;
    }
    mean_rmse = scored ? mean_rmse / static_cast<double>(scored) : std::numeric_limits<double>::quiet_NaN();
    const bool best = mean_rmse < state.best_score;
    if (best) {
      state.best_score = mean_rmse;
      state.best_step = state.step;
      ModelInfo best_info = info;
      best_info.training_json = json{{"steps", state.step},   {"seconds", seconds_before + elapsed()},
                                     {"val_rmse_cm", scores}, {"val_mean_rmse_cm", mean_rmse},
                                     {"config", config},      {"data", "CMU train split of " + dopt.root()}}
                                    .dump();
      save_checkpoint(o.out(), best_info, model);
    }
    result.last_validation = scores;
    log.write(json{{"type", "val"},
                   {"step", state.step},
                   {"rmse_cm", scores},
                   {"mean_rmse_cm", mean_rmse},
                   {"best", best},
                   {"seconds", seconds_before + elapsed()}}
                  .dump());
  };

  ProgressLine progress(state.step, o.max_steps(), o.max_minutes() * 60.0, o.progress() && dp.is_root());
  std::vector<int64_t> window_shard;
  for (const auto& w : train_windows.windows()) window_shard.push_back(clips[static_cast<std::size_t>(w.clip)].shard);
  const ShardSampler sampler(window_shard, dp.held_shards(shards), per_shard_batch(o, dp, shards, N), o.seed());
  // [distributed] per-rank throughput between log records: busy = this rank's own work.
  double busy_seconds = 0, allreduce_seconds = 0, wall_mark = elapsed();
  int64_t steps_since_log = 0;
  auto throughput = [&](json record) {
    const double wall = elapsed() - wall_mark;
    const double local = static_cast<double>(steps_since_log) * static_cast<double>(o.batch_size());
    record["world_size"] = dp.world_size();
    record["steps_per_second"] = static_cast<double>(steps_since_log) / wall;
    record["samples_per_second"] = local * static_cast<double>(dp.world_size()) / wall;
    record["rank_samples_per_second"] = dp.gather(local / busy_seconds);
    record["allreduce_bytes"] = dp.allreduce_bytes();
    record["allreduce_seconds_per_step"] = allreduce_seconds / static_cast<double>(steps_since_log);  // rank 0's
    busy_seconds = 0;
    allreduce_seconds = 0;
    steps_since_log = 0;
    wall_mark = elapsed();
    return record;
  };
  double loss_sum = 0, first_sum = 0;
  int64_t loss_count = 0, first_count = 0, recent_count = 0;
  std::array<double, 10> recent{};
  std::string val_text;
  while (true) {
    if (o.max_steps() > 0 && state.step >= o.max_steps()) break;
    // [distributed] the ranks stop together (a time limit or signal on any rank).
    const StopReason stop =
        dp.begin_step(state.step, o.max_minutes() > 0 && elapsed() >= o.max_minutes() * 60.0, stop_requested());
    if (stop == StopReason::time_limit) break;
    if (stop == StopReason::signal) {
      result.interrupted = true;
      break;
    }
    const double step_started = elapsed();
    // Batch: a fixed permutation per epoch (per data shard), so step s always sees the same
    // windows; a window's slot in the global batch seeds its mask and augmentation.
    const BatchPlan plan = sampler.plan(state.step);
    const std::vector<int64_t>& idx = plan.windows;
    const auto B = static_cast<int64_t>(idx.size());
    const Tensor index = torch::tensor(idx, torch::kLong);
    Tensor x = train_windows.data().index_select(0, index);
    Tensor obs = train_windows.observed().index_select(0, index);
    std::vector<Tensor> masks;
    std::vector<int64_t> flip, turned;
    std::vector<Tensor> rotations;
    for (int64_t b = 0; b < B; ++b) {
      const auto& w = train_windows.windows()[static_cast<std::size_t>(idx[static_cast<std::size_t>(b)])];
      const std::uint64_t s =
          mix(o.seed() ^ 0x5EED, mix(static_cast<std::uint64_t>(state.step),
                                     static_cast<std::uint64_t>(plan.slots[static_cast<std::size_t>(b)])));
      int64_t joint = -1;
      const double pick = static_cast<double>(mix(s, 0xE7) >> 11) * 0x1.0p-53;
      if (!extremities.empty() && pick < o.extremity_share()) {
        joint = static_cast<int64_t>(extremities[static_cast<std::size_t>(mix(s, 0xE8) % extremities.size())]);
      }
      masks.push_back(window_mask(training_protocol(s, w.frames, o.fps()), w.frames, T, J, o.fps(), s + 1, joint));
      if (o.mirror() && (s >> 7) % 2 == 1) flip.push_back(b);
      const double turn = static_cast<double>(mix(s, 0x207) >> 11) * 0x1.0p-53;
      if (turn < o.rotate_probability()) {
        turned.push_back(b);
        const auto r = random_rotation(mix(s, 0x208));
        rotations.push_back(torch::tensor(std::vector<float>(r.begin(), r.end())).view({3, 3}));
      }
    }
    if (!turned.empty()) {
      // Rotate about the root (the local frame's origin): un-normalise, p -> R p, normalise.
      const Tensor ti = torch::tensor(turned, torch::kLong);
      const Tensor R = torch::stack(rotations);  // [n, 3, 3]
      Tensor local = (x.index_select(0, ti) * norm_scale + mean).view({-1, T * J, 3});
      local = torch::bmm(local, R.transpose(1, 2));
      x.index_copy_(0, ti, (local.view({-1, T, D}) - mean) / norm_scale);
    }
    if (!flip.empty()) {
      // Mirror in the local frame: x -> -x and swap left/right joints (un-normalise first, as
      // the mean pose is not symmetric).
      const Tensor fi = torch::tensor(flip, torch::kLong);
      Tensor local = (x.index_select(0, fi) * norm_scale + mean).view({-1, T, J, 3});
      local = local.index_select(2, mirror_index);
      local.select(3, 0).neg_();
      x.index_copy_(0, fi, ((local.view({-1, T, D}) - mean) / norm_scale));
      obs.index_copy_(0, fi, obs.index_select(0, fi).index_select(2, mirror_index));
    }
    const Tensor keep = torch::stack(masks) & obs;
    const Tensor m3 = expand3(keep).to(torch::kFloat32);
    // Entries missing in the truth (padding) are neither input nor target: mark them "kept" for
    // the loss, which only scores entries that are not kept.
    const Tensor loss_mask = expand3(keep | ~obs).to(torch::kFloat32);

    torch::manual_seed(mix(o.seed() ^ 0xD0, static_cast<std::uint64_t>(state.step)) +
                       static_cast<std::uint64_t>(dp.rank()));
    const Tensor y = model.forward(x, m3);
    // Eq. 9; the bone term over the frames with every joint known, in the local frame.
    const Tensor full = obs.all(-1).view({-1});
    const bool any_full = o.bone_weight() > 0 && full.any().item<bool>();
    const nn::Unnormalize to_local = [&](const Tensor& z) {
      return (z * norm_scale + mean).view({-1, J, 3}).index({full}).unsqueeze(0);
    };
    const nn::LossTerms terms =
        nn::joint_loss(y, x, loss_mask, any_full ? bones : nn::BoneList{}, to_local,
                       nn::LossOptions().reconstruction_weight(1.0 - o.bone_weight()).bone_weight(o.bone_weight()));
    const Tensor loss =
        dp.world_size() == 1 ? terms.total : rank_part(terms, loss_mask, full, any_full, o.bone_weight(), dp);
    optimizer.zero_grad();
    loss.backward();
    const double busy_step = elapsed() - step_started;
    busy_seconds += busy_step;
    const double l = dp.allreduce_gradients(parameters, loss.item<double>());  // [distributed]
    allreduce_seconds += elapsed() - step_started - busy_step;
    optimizer.step();
    ++state.step;
    ++steps_since_log;

    if (!std::isfinite(l))
      throw DataError("training diverged: loss is not finite at step " + std::to_string(state.step));
    loss_sum += l;
    ++loss_count;
    if (first_count < 10) {
      first_sum += l;
      ++first_count;
    }
    recent[static_cast<std::size_t>(recent_count++ % 10)] = l;
    result.last_loss = std::accumulate(recent.begin(), recent.begin() + std::min<int64_t>(recent_count, 10), 0.0) /
                       static_cast<double>(std::min<int64_t>(recent_count, 10));
    if (state.step % o.log_every() == 0) {
      log.write(throughput(json{{"type", "step"},
                                {"step", state.step},
                                {"loss", loss_sum / static_cast<double>(loss_count)},
                                {"lr", o.learning_rate()},
                                {"seconds", seconds_before + elapsed()}})
                    .dump());
      loss_sum = 0;
      loss_count = 0;
    }
    if (o.val_every() > 0 && state.step % o.val_every() == 0) {
      run_validation();
      if (!result.last_validation.empty()) {
        double m = 0;
        for (const auto& [k, v] : result.last_validation) m += v / static_cast<double>(result.last_validation.size());
        char buf[64];
        std::snprintf(buf, sizeof buf, "val %.2f cm (best %.2f)", m, state.best_score);
        val_text = buf;
      }
    }
    progress.update(state.step, l, val_text);
    if (std::chrono::duration<double>(Clock::now() - last_checkpoint).count() >= o.checkpoint_seconds()) save_state();
  }
  progress.finish();
  // Always leave a best model behind: validate once more unless this step was just validated.
  if (!result.interrupted && (o.val_every() <= 0 || state.step % o.val_every() != 0 || !fs::exists(o.out())))
    run_validation();
  if (dp.is_root() && !fs::exists(o.out()) && val.names.empty()) {
    ModelInfo final_info = info;
    final_info.training_json =
        json{{"steps", state.step}, {"config", config}, {"note", "no validation windows"}}.dump();
    save_checkpoint(o.out(), final_info, model);
  }
  save_state();
  log.write(json{{"type", "end"},
                 {"step", state.step},
                 {"seconds", state.seconds},
                 {"interrupted", result.interrupted},
                 {"best_mean_rmse_cm", std::isfinite(state.best_score) ? json(state.best_score) : json(nullptr)}}
                .dump());
  result.step = state.step;
  result.rank = dp.rank();
  result.world_size = dp.world_size();
  result.seconds = state.seconds;
  result.best_score = state.best_score;
  result.best_step = state.best_step;
  result.first_loss = first_count ? first_sum / static_cast<double>(first_count) : 0.0;
  return result;
}

}  // namespace ban
