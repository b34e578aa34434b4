#include "ban/train/checkpoint.hpp"

#include <torch/serialize.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <type_traits>
#include <vector>

#include "ban/error.hpp"
#include "ban/train/checkpoint_file.hpp"
#include "ban/util/atomic_file.hpp"
#include "ban/version.hpp"

namespace ban {

using nlohmann::json;

namespace {

constexpr const char* kMetaFormat = "ban-model";
constexpr int kMetaVersion = 1;

json options_json(const BanModelOptions& o) {
  return json{{"input_size", o.input_size()},
              {"window", o.window()},
              {"hidden_size", o.hidden_size()},
              {"attention_size", o.attention_size()},
              {"dropout", o.dropout()},
              {"mask_as_input", o.mask_as_input()},
              {"input_feeding", nn::to_string(o.input_feeding())},
              {"input_fill", nn::to_string(o.input_fill())},
              {"residual", o.residual()},
              {"pose_prior", o.pose_prior()},
              {"attention", nn::to_string(o.attention())}};
}

// An integer in T's range. nlohmann's get<int>() casts a float such as 1e100 to int, which is
// undefined behaviour: a hostile file must not reach it.
template <class T>
bool integer_in_range(const json& v, T& out) {
  if (!v.is_number_integer()) return false;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) return false;
    out = static_cast<T>(u);
    return true;
  }
  const auto i = v.get<std::int64_t>();
  if (i < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
      i > static_cast<std::int64_t>(std::numeric_limits<T>::max())) {
    return false;
  }
  out = static_cast<T>(i);
  return true;
}

template <class T>
T field(const json& j, const char* key, const std::string& source) {
  if (!j.is_object() || !j.contains(key)) throw CheckpointError(std::string("model file lacks '") + key + "'", source);
  const auto malformed = [&] {
    return CheckpointError(std::string("model file has a malformed '") + key + "'", source);
  };
  const json& v = j.at(key);
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    T out{};
    if (!integer_in_range(v, out)) throw malformed();
    return out;
  } else if constexpr (std::is_same_v<T, std::vector<int>>) {
    if (!v.is_array()) throw malformed();
    std::vector<int> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!integer_in_range(v[i], out[i])) throw malformed();
    return out;
  } else {
    try {
      return v.get<T>();
    } catch (const json::exception&) {
      throw malformed();
    }
  }
}

BanModelOptions options_from(const json& j, const std::string& source) {
  BanModelOptions o(field<int64_t>(j, "input_size", source), field<int64_t>(j, "window", source));
  o.hidden_size(field<int64_t>(j, "hidden_size", source))
      .attention_size(field<int64_t>(j, "attention_size", source))
      .dropout(field<double>(j, "dropout", source))
      .mask_as_input(field<bool>(j, "mask_as_input", source));
  try {
    o.input_feeding(nn::parse_input_feeding(field<std::string>(j, "input_feeding", source)));
    o.attention(nn::parse_attention_mode(field<std::string>(j, "attention", source)));
    o.input_fill(nn::parse_input_fill(field<std::string>(j, "input_fill", source)));
    o.residual(field<bool>(j, "residual", source));
    // Files before the pose prior (session 19) have no such key.
    if (j.contains("pose_prior")) o.pose_prior(field<bool>(j, "pose_prior", source));
  } catch (const ArgumentError& e) {
    throw CheckpointError(e.message(), source);
  }
  const auto positive = [&](int64_t v, const char* what) {
    if (v <= 0 || v > (int64_t{1} << 20))
      throw CheckpointError(std::string("model file has an invalid ") + what, source);
  };
  positive(o.input_size(), "input size");
  positive(o.window(), "window");
  positive(o.hidden_size(), "hidden size");
  positive(o.attention_size(), "attention size");
  return o;
}

json lstm_json(const MaskedLSTMOptions& o, int64_t window) {
  return json{{"input_size", o.input_size()},
              {"window", window},
              {"hidden_size", o.hidden_size()},
              {"num_layers", o.num_layers()},
              {"dropout", o.dropout()},
              {"mask_as_input", o.mask_as_input()},
              {"input_fill", nn::to_string(o.input_fill())},
              {"residual", o.residual()}};
}

json fcnn_json(const WindowFCNNOptions& o, int64_t window) {
  return json{{"input_size", o.input_size()},
              {"window", window},
              {"frames", o.frames()},
              {"hidden_sizes", o.hidden_sizes()},
              {"dropout", o.dropout()},
              {"mask_as_input", o.mask_as_input()},
              {"input_fill", nn::to_string(o.input_fill())},
              {"residual", o.residual()}};
}

void check_size(int64_t v, const char* what, const std::string& source, int64_t max = int64_t{1} << 20) {
  if (v <= 0 || v > max) throw CheckpointError(std::string("model file has an invalid ") + what, source);
}

nn::InputFill fill_from(const json& j, const std::string& source) {
  try {
    return nn::parse_input_fill(field<std::string>(j, "input_fill", source));
  } catch (const ArgumentError& e) {
    throw CheckpointError(e.message(), source);
  }
}

// The options both baselines share, and the sizes every file must have.
template <typename BaselineOptions>
void read_shared_options(BaselineOptions& o, const json& j, const std::string& source, int64_t window) {
  o.dropout(field<double>(j, "dropout", source))
      .mask_as_input(field<bool>(j, "mask_as_input", source))
      .input_fill(fill_from(j, source))
      .residual(field<bool>(j, "residual", source));
  check_size(o.input_size(), "input size", source);
  check_size(window, "window", source);
}

// The baselines' options; `window` is the training window (checked against the top level).
MaskedLSTMOptions lstm_from(const json& j, const std::string& source, int64_t& window) {
  MaskedLSTMOptions o(field<int64_t>(j, "input_size", source));
  window = field<int64_t>(j, "window", source);
  o.hidden_size(field<int64_t>(j, "hidden_size", source)).num_layers(field<int64_t>(j, "num_layers", source));
  read_shared_options(o, j, source, window);
  check_size(o.hidden_size(), "hidden size", source);
  check_size(o.num_layers(), "number of layers", source, 64);
  return o;
}

WindowFCNNOptions fcnn_from(const json& j, const std::string& source, int64_t& window) {
  WindowFCNNOptions o(field<int64_t>(j, "input_size", source));
  window = field<int64_t>(j, "window", source);
  const json hs = field<json>(j, "hidden_sizes", source);
  if (!hs.is_array() || hs.empty() || hs.size() > 64)
    throw CheckpointError("model file has invalid hidden sizes", source);
  std::vector<int64_t> hidden(hs.size());
  for (std::size_t i = 0; i < hs.size(); ++i) {
    if (!integer_in_range(hs[i], hidden[i])) throw CheckpointError("model file has invalid hidden sizes", source);
    check_size(hidden[i], "hidden size", source);
  }
  o.frames(field<int64_t>(j, "frames", source)).hidden_sizes(hidden);
  read_shared_options(o, j, source, window);
  check_size(o.frames(), "frame count", source);
  return o;
}

// A lower bound on the float32 bytes of the weights the options need: a file whose weights
// section is smaller is corrupt, and is refused before the model is constructed (which would
// otherwise allocate and initialise whatever a hostile file asks for).
double min_weight_bytes(const ModelInfo& info) {
  const double d = static_cast<double>(info.options.input_size());
  switch (info.architecture) {
    case Architecture::Lstm: {
      // Per layer and direction weight_hh [4H, H]; the output layer [D, 2H].
      const double h = static_cast<double>(info.lstm.hidden_size());
      const double l = static_cast<double>(info.lstm.num_layers());
      return 4.0 * (2.0 * l * 4.0 * h * h + 2.0 * h * d);
    }
    case Architecture::Fcnn: {
      // Every layer's weight matrix; the first takes F x D inputs at least, the last gives F x D.
      const auto& hs = info.fcnn.hidden_sizes();
      const double f = static_cast<double>(info.fcnn.frames());
      double n = f * d * static_cast<double>(hs.front()) + static_cast<double>(hs.back()) * f * d;
      for (std::size_t i = 1; i < hs.size(); ++i) n += static_cast<double>(hs[i - 1]) * static_cast<double>(hs[i]);
      return 4.0 * n;
    }
    case Architecture::Ban:
      break;
  }
  // Each of the 4 attention-LSTM cells has weight_hh [4H, H] and attention_state [A, 2H]; the
  // output layer is [D, 2H].
  const double h = static_cast<double>(info.options.hidden_size());
  const double a = static_cast<double>(info.options.attention_size());
  return 4.0 * (4.0 * (4.0 * h * h + 2.0 * a * h) + 2.0 * h * d);
}

json preprocess_json(const PreprocessOptions& p) {
  const LocalFrameOptions& f = p.frame();
  return json{{"reference_bone_length", p.reference_bone_length()},
              {"zero_missing", p.zero_missing()},
              {"frame",
               {{"root", f.root()},
                {"left_shoulder", f.left_shoulder()},
                {"right_shoulder", f.right_shoulder()},
                {"left_hip", f.left_hip()},
                {"right_hip", f.right_hip()}}}};
}

PreprocessOptions preprocess_from(const json& j, const std::string& source) {
  PreprocessOptions p;
  p.reference_bone_length(field<double>(j, "reference_bone_length", source));
  p.zero_missing(field<bool>(j, "zero_missing", source));
  const json f = field<json>(j, "frame", source);
  LocalFrameOptions lf;
  lf.root(field<std::string>(f, "root", source))
      .left_shoulder(field<std::string>(f, "left_shoulder", source))
      .right_shoulder(field<std::string>(f, "right_shoulder", source))
      .left_hip(field<std::string>(f, "left_hip", source))
      .right_hip(field<std::string>(f, "right_hip", source));
  p.frame(lf);
  if (!(p.reference_bone_length() > 0))
    throw CheckpointError("model file has an invalid reference bone length", source);
  return p;
}

std::string archive_bytes(torch::serialize::OutputArchive& archive) {
  std::ostringstream os;
  archive.save_to(os);
  return os.str();
}

}  // namespace

std::string model_options_to_json(const BanModelOptions& options) { return options_json(options).dump(); }

BanModelOptions model_options_from_json(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw CheckpointError(std::string("model options are not valid JSON: ") + e.what(), source);
  }
  return options_from(j, source);
}

Network make_network(const ModelInfo& info) {
  switch (info.architecture) {
    case Architecture::Lstm:
      return MaskedLSTM(info.lstm);
    case Architecture::Fcnn:
      return WindowFCNN(info.fcnn);
    case Architecture::Ban:
      break;
  }
  return BanModel(info.options);
}

void save_checkpoint(const std::string& path, const ModelInfo& info, BanModel& model, const TrainingState* state) {
  save_checkpoint(path, info, Network(model), state);
}

void save_checkpoint(const std::string& path, const ModelInfo& info, const Network& network,
                     const TrainingState* state) {
  if (!network.defined()) throw ArgumentError("save_checkpoint: the network is undefined");
  if (network.architecture() != info.architecture) {
    throw ArgumentError(std::string("save_checkpoint: the network is '") + to_string(network.architecture()) +
                        "' but the model info says '" + to_string(info.architecture) + "'");
  }
  if (!info.normaliser.defined()) throw ArgumentError("save_checkpoint: the normaliser is not fitted");
  if (info.skeleton.size() * 3 != static_cast<std::size_t>(info.options.input_size())) {
    throw ArgumentError("save_checkpoint: skeleton has " + std::to_string(info.skeleton.size()) +
                        " joints but the model takes " + std::to_string(info.options.input_size()) + " inputs");
  }
  json training;
  try {
    training = json::parse(info.training_json);
  } catch (const json::exception&) {
    throw ArgumentError("save_checkpoint: training metadata is not valid JSON");
  }
  json meta{{"format", kMetaFormat},
            {"version", kMetaVersion},
            {"library_version", version()},
            {"architecture", to_string(info.architecture)},
            {"model", info.architecture == Architecture::Lstm   ? lstm_json(info.lstm, info.options.window())
                      : info.architecture == Architecture::Fcnn ? fcnn_json(info.fcnn, info.options.window())
                                                                : options_json(info.options)},
            {"skeleton", {{"names", info.skeleton.names()}, {"parents", info.skeleton.parents()}}},
            {"fps", info.fps},
            {"window", info.options.window()},
            {"preprocess", preprocess_json(info.preprocess)},
            {"normaliser", json::parse(info.normaliser.to_json())},
            {"training", training}};
  CheckpointSections sections;
  sections.set("meta", meta.dump());
  torch::serialize::OutputArchive weights;
  network.module().save(weights);
  sections.set("weights", archive_bytes(weights));
  if (state) {
    sections.set("optimizer", state->optimizer);
    json trainer{{"step", state->step},
                 {"seconds", state->seconds},
                 {"best_score", std::isfinite(state->best_score) ? json(state->best_score) : json(nullptr)},
                 {"best_step", state->best_step},
                 {"config", json::parse(state->config_json)}};
    sections.set("trainer", trainer.dump());
  }
  write_checkpoint_file(path, sections);
}

namespace {

// The container's "meta" section as JSON, checked to be libban model metadata of this version.
json read_meta(const CheckpointSections& sections, const std::string& source) {
  json meta;
  try {
    meta = json::parse(sections.at("meta", source));
  } catch (const json::exception& e) {
    throw CheckpointError(std::string("model metadata is not valid JSON: ") + e.what(), source);
  }
  if (field<std::string>(meta, "format", source) != kMetaFormat)
    throw CheckpointError("not a libban model (format field)", source);
  const int meta_version = field<int>(meta, "version", source);
  if (meta_version != kMetaVersion) {
    throw CheckpointError("model metadata version " + std::to_string(meta_version) + " is not supported", source);
  }
  return meta;
}

// The architecture and its network options; info.options carries the input size and window
// for every architecture.
void read_network_options(const json& meta, const std::string& source, ModelInfo& info) {
  // Files written before the architecture field existed hold BAN.
  if (meta.contains("architecture")) {
    try {
      info.architecture = parse_architecture(field<std::string>(meta, "architecture", source));
    } catch (const ArgumentError& e) {
      throw CheckpointError("model file has an unknown architecture: " + e.message(), source);
    }
  }
  if (info.architecture == Architecture::Ban) {
    info.options = options_from(field<json>(meta, "model", source), source);
    return;
  }
  int64_t window = 0;
  int64_t inputs = 0;
  if (info.architecture == Architecture::Lstm) {
    info.lstm = lstm_from(field<json>(meta, "model", source), source, window);
    inputs = info.lstm.input_size();
  } else {
    info.fcnn = fcnn_from(field<json>(meta, "model", source), source, window);
    inputs = info.fcnn.input_size();
  }
  info.options = BanModelOptions(inputs, window);
}

// Skeleton, frame rate, preprocessing, normaliser and training metadata.
void read_data_options(const json& meta, const std::string& source, ModelInfo& info) {
  const json sk = field<json>(meta, "skeleton", source);
  try {
    info.skeleton =
        Skeleton(field<std::vector<std::string>>(sk, "names", source), field<std::vector<int>>(sk, "parents", source));
  } catch (const ArgumentError& e) {
    throw CheckpointError("model file has an invalid skeleton: " + e.message(), source);
  }
  info.fps = field<double>(meta, "fps", source);
  if (!(info.fps > 0) || info.fps > 100000) throw CheckpointError("model file has an invalid fps", source);
  if (field<int64_t>(meta, "window", source) != info.options.window())
    throw CheckpointError("model file's window disagrees with its options", source);
  info.preprocess = preprocess_from(field<json>(meta, "preprocess", source), source);
  try {
    info.normaliser = Normaliser::from_json(field<json>(meta, "normaliser", source).dump());
  } catch (const Error& e) {
    throw CheckpointError("model file has invalid normalisation statistics: " + e.message(), source);
  }
  info.training_json = field<json>(meta, "training", source).dump();
}

// Everything the metadata says, checked to agree with itself.
ModelInfo info_from_meta(const json& meta, const std::string& source) {
  ModelInfo info;
  info.library_version = field<std::string>(meta, "library_version", source);
  read_network_options(meta, source, info);
  read_data_options(meta, source, info);
  const std::size_t J = info.skeleton.size();
  if (J * 3 != static_cast<std::size_t>(info.options.input_size()) ||
      static_cast<std::size_t>(info.normaliser.joints()) != J) {
    throw CheckpointError("model file is inconsistent: " + std::to_string(J) + " skeleton joints, " +
                              std::to_string(info.options.input_size()) + " model inputs, " +
                              std::to_string(info.normaliser.joints()) + " normaliser joints",
                          source);
  }
  return info;
}

// SkeletonError listing the differences unless the model's skeleton is `expected`.
void check_skeleton(const Skeleton& model, const Skeleton& expected, const std::string& source) {
  if (expected == model) return;
  std::string missing, extra;
  for (const auto& n : expected.names())
    if (!model.find(n)) missing += (missing.empty() ? "" : ", ") + n;
  for (const auto& n : model.names())
    if (!expected.find(n)) extra += (extra.empty() ? "" : ", ") + n;
  std::string what = "the model was trained for another skeleton";
  if (!missing.empty()) what += "; joints the model does not know: " + missing;
  if (!extra.empty()) what += "; joints the model expects: " + extra;
  if (missing.empty() && extra.empty()) what += " (same joints, different order or parents)";
  throw SkeletonError(what, source);
}

// A fresh network of info's options, refused before construction when the weights section
// `weights` is too small for them (min_weight_bytes).
Network construct_network(const ModelInfo& info, const std::string& weights, const std::string& source) {
  if (min_weight_bytes(info) > static_cast<double>(weights.size())) {
    throw CheckpointError(
        "model weights (" + std::to_string(weights.size()) + " bytes) are too small for the model options", source);
  }
  try {
    return make_network(info);
  } catch (const Error& e) {
    throw CheckpointError("model file has invalid model options: " + e.message(), source);
  } catch (const c10::Error& e) {
    throw CheckpointError(std::string("model file has invalid model options: ") + e.what_without_backtrace(), source);
  } catch (const std::bad_alloc&) {
    throw CheckpointError("model file asks for a model too large to allocate", source);
  }
}

// A BAN model's pose prior must be usable: finite, symmetric, a non-negative diagonal.
void check_pose_prior(const Network& network, const std::string& source) {
  if (network.architecture() != Architecture::Ban || !network.ban()->options.pose_prior()) return;
  const nn::PosePrior p = network.ban()->pose_prior();
  const bool ok = p.mean.scalar_type() == torch::kFloat64 && p.cov.scalar_type() == torch::kFloat64 &&
                  torch::isfinite(p.mean).all().item<bool>() && torch::isfinite(p.cov).all().item<bool>() &&
                  torch::allclose(p.cov, p.cov.t()) && p.cov.diagonal().ge(0).all().item<bool>() &&
                  nn::pose_prior_positive_definite(p);
  if (!ok) throw CheckpointError("model file has an invalid pose prior (pose_mean, pose_cov)", source);
}

// The weights section into `network`, every parameter's and buffer's shape kept.
void load_weights(Network& network, const std::string& weights, const std::string& source) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(weights.data(), weights.size());
    // Module::load replaces tensors whatever their shape, so check shapes against the options.
    std::vector<std::pair<std::string, std::vector<int64_t>>> shapes;
    torch::nn::Module& module = network.module();
    for (const auto& p : module.named_parameters()) shapes.emplace_back(p.key(), p.value().sizes().vec());
    for (const auto& b : module.named_buffers()) shapes.emplace_back(b.key(), b.value().sizes().vec());
    module.load(archive);
    auto params = module.named_parameters();
    auto buffers = module.named_buffers();
    for (const auto& [name, shape] : shapes) {
      const torch::Tensor* t = params.find(name);
      if (!t) t = buffers.find(name);
      if (!t || t->sizes().vec() != shape) {
        throw CheckpointError("model weights do not match the model options (parameter '" + name + "')", source);
      }
    }
    check_pose_prior(network, source);
  } catch (const Error&) {
    throw;
  } catch (const c10::Error& e) {
    throw CheckpointError(std::string("model weights do not match the model options: ") + e.what_without_backtrace(),
                          source);
  } catch (const std::exception& e) {
    // A damaged archive can also fail in TorchScript's type parser (torch::jit::ErrorReport,
    // not a c10::Error), e.g. "Unknown type name '__tnrch__...'".
    throw CheckpointError(std::string("model weights are not a readable torch archive: ") + e.what(), source);
  }
}

// The "trainer" and "optimizer" sections of a resumable checkpoint; none in a model file.
std::optional<TrainingState> read_training_state(const CheckpointSections& sections, const std::string& source) {
  const std::string* trainer = sections.find("trainer");
  if (!trainer) return std::nullopt;
  json t;
  try {
    t = json::parse(*trainer);
  } catch (const json::exception&) {
    throw CheckpointError("training state is not valid JSON", source);
  }
  TrainingState st;
  st.step = field<int64_t>(t, "step", source);
  st.seconds = field<double>(t, "seconds", source);
  st.best_score = t.contains("best_score") && t["best_score"].is_number() ? t["best_score"].get<double>()
                                                                          : std::numeric_limits<double>::infinity();
  st.best_step = field<int64_t>(t, "best_step", source);
  st.config_json = field<json>(t, "config", source).dump();
  st.optimizer = sections.at("optimizer", source);
  if (st.step < 0) throw CheckpointError("training state has a negative step", source);
  return st;
}

}  // namespace

LoadedModel load_checkpoint_bytes(const std::string& bytes, const std::string& source, const Skeleton* expected) {
  const CheckpointSections sections = parse_checkpoint(bytes, source);
  LoadedModel out;
  out.info = info_from_meta(read_meta(sections, source), source);
  if (expected) check_skeleton(out.info.skeleton, *expected, source);
  // The weights section holds every parameter as float32, so options that need far more
  // parameters than it has bytes are corrupt (min_weight_bytes).
  const std::string& weights = sections.at("weights", source);
  out.network = construct_network(out.info, weights, source);
  load_weights(out.network, weights, source);
  out.network.module().eval();
  out.model = out.network.ban();
  out.state = read_training_state(sections, source);
  return out;
}

LoadedModel load_checkpoint(const std::string& path, const Skeleton* expected) {
  return load_checkpoint_bytes(read_file(path, kCheckpointMaxBytes), path, expected);
}

}  // namespace ban
