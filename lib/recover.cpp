#include "ban/recover.hpp"

#include <dlfcn.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ban/error.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/motion_tensor.hpp"
#include "ban/preprocess.hpp"
#include "ban/runtime.hpp"
#include "ban/train/checkpoint.hpp"

namespace ban {

namespace fs = std::filesystem;
using torch::Tensor;

struct Recoverer::Impl {
  RecoverOptions options;
  std::string path;
  LoadedModel loaded;
  Preprocessor preprocessor;
};

namespace {

// Where libban.so itself lives, to find the installed share/ban/models beside it.
std::string library_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&library_dir), &info) && info.dli_fname) {
    std::error_code ec;
    const fs::path p = fs::canonical(info.dli_fname, ec);
    if (!ec) return p.parent_path().string();
  }
  return {};
}

// Samples a [F, J, 3] trajectory at fractional frame positions (linear, clamped at the ends).
Tensor sample_frames(const Tensor& x, const std::vector<double>& at) {
  const int64_t F = x.size(0);
  std::vector<int64_t> i0(at.size()), i1(at.size());
  std::vector<double> w(at.size());
  for (std::size_t k = 0; k < at.size(); ++k) {
    const double t = std::clamp(at[k], 0.0, static_cast<double>(F - 1));
    i0[k] = static_cast<int64_t>(std::floor(t));
    i1[k] = std::min(i0[k] + 1, F - 1);
    w[k] = t - static_cast<double>(i0[k]);
  }
  const Tensor a = x.index_select(0, torch::tensor(i0, torch::kLong));
  const Tensor b = x.index_select(0, torch::tensor(i1, torch::kLong));
  const Tensor wt = torch::tensor(w, torch::kFloat64).view({-1, 1, 1});
  return a + wt * (b - a);
}

// models/<relative> in the installed share next to libban, the configured prefix, the source tree.
bool find_shipped(const std::string& relative, std::string& found, std::vector<std::string>& tried) {
  std::vector<fs::path> candidates;
  if (const std::string lib = library_dir(); !lib.empty()) {
    candidates.push_back((fs::path(lib) / ".." / "share" / "ban" / "models" / relative).lexically_normal());
  }
  candidates.push_back(fs::path(BAN_INSTALL_DATADIR) / "models" / relative);
  candidates.push_back(fs::path(BAN_SOURCE_MODELS_DIR) / relative);
  for (const fs::path& candidate : candidates) {
    if (fs::exists(candidate)) {
      found = candidate.string();
      return true;
    }
    tried.push_back(candidate.string());
  }
  return false;
}

std::string joined(const std::vector<std::string>& items) {
  std::string list;
  for (const auto& item : items) list += (list.empty() ? "" : ", ") + item;
  return list;
}

}  // namespace

std::string Recoverer::shipped_model_path(const std::string& relative_path) {
  std::vector<std::string> tried;
  if (std::string path; find_shipped(relative_path, path, tried)) return path;
  throw IoError("no shipped model '" + relative_path + "' found (looked at " + joined(tried) + ")");
}

std::string Recoverer::default_model_path() {
  std::vector<std::string> tried;
  if (const char* env = std::getenv("BAN_MODEL"); env && *env) {
    if (fs::exists(env)) return env;
    tried.push_back(std::string(env) + " ($BAN_MODEL)");
  }
  if (std::string path; find_shipped("ban-cmu31.pt", path, tried)) return path;
  throw IoError("no default model found (looked at " + joined(tried) + "); pass a model file or set BAN_MODEL");
}

Recoverer::Recoverer(const RecoverOptions& options) : impl_(std::make_unique<Impl>()) {
  apply_thread_policy();
  if (!(options.overlap >= 0.0 && options.overlap < 1.0)) throw ArgumentError("recover: overlap must be in [0, 1)");
  if (options.batch_size <= 0) throw ArgumentError("recover: batch size must be positive");
  if (!(options.boundary_blend_seconds >= 0.0 && std::isfinite(options.boundary_blend_seconds))) {
    throw ArgumentError("recover: the boundary blend time must be a finite number >= 0 (0 = off)");
  }
  impl_->options = options;
  impl_->path = options.model_path.empty() ? default_model_path() : options.model_path;
  impl_->loaded = load_checkpoint(impl_->path);
  impl_->loaded.network.module().eval();
  const ModelInfo& info = impl_->loaded.info;
  impl_->preprocessor = Preprocessor(info.skeleton, info.preprocess, info.normaliser);
}

Recoverer::~Recoverer() = default;
Recoverer::Recoverer(Recoverer&&) noexcept = default;
Recoverer& Recoverer::operator=(Recoverer&&) noexcept = default;

const std::vector<std::string>& Recoverer::joint_names() const { return impl_->loaded.info.skeleton.names(); }
const Skeleton& Recoverer::skeleton() const { return impl_->loaded.info.skeleton; }
double Recoverer::fps() const { return impl_->loaded.info.fps; }
std::size_t Recoverer::window() const { return static_cast<std::size_t>(impl_->loaded.info.options.window()); }
const std::string& Recoverer::model_path() const { return impl_->path; }
std::string Recoverer::name() const { return to_string(impl_->loaded.info.architecture); }

Motion Recoverer::fill(const Motion& damaged) const { return recover(damaged).motion; }

Recovery Recoverer::recover(const Motion& damaged) const {
  const auto started = std::chrono::steady_clock::now();
  const ModelInfo& info = impl_->loaded.info;
  const Skeleton& model_skeleton = info.skeleton;
  if (damaged.joints() == 0) throw DataError("the clip has no joints", damaged.source);
  if (!(damaged.fps > 0.0)) throw DataError("the clip has no frame rate (set its fps)", damaged.source);
  damaged.validate();
  const std::size_t F = damaged.frames(), Jc = damaged.joints(), Jm = model_skeleton.size();
  if (F == 0) throw DataError("the clip has no frames", damaged.source);
  if (damaged.observed_count() == 0) throw DataError("nothing to recover from: every value is missing", damaged.source);

  // ---- match joints by name ------------------------------------------------------------------
  std::vector<int> model_of(Jc, -1);  // clip joint -> model joint
  std::vector<int> clip_of(Jm, -1);   // model joint -> clip joint
  std::vector<std::string> unknown, absent;
  for (std::size_t j = 0; j < Jc; ++j) {
    std::string n = damaged.skeleton.name(j);
    if (auto it = impl_->options.joint_map.find(n); it != impl_->options.joint_map.end()) n = it->second;
    if (auto m = model_skeleton.find(n)) {
      if (clip_of[*m] >= 0) throw SkeletonError("two clip joints map to model joint '" + n + "'", damaged.source);
      model_of[j] = static_cast<int>(*m);
      clip_of[*m] = static_cast<int>(j);
    } else {
      unknown.push_back(damaged.skeleton.name(j));
    }
  }
  for (std::size_t m = 0; m < Jm; ++m)
    if (clip_of[m] < 0) absent.push_back(model_skeleton.name(m));
  if (!impl_->options.allow_unmatched_joints && (!unknown.empty() || !absent.empty())) {
    std::string what = "the clip's joints do not match the model's";
    if (!unknown.empty()) what += "; unknown to the model: " + joined(unknown);
    if (!absent.empty()) what += "; missing from the clip: " + joined(absent);
    what += " (rename with a joint map, or allow unmatched joints to interpolate them)";
    throw SkeletonError(what, damaged.source);
  }
  bool any_matched_observed = false;

  // ---- the clip in the model's joint order, at the model's fps --------------------------------
  Motion mapped = Motion::make(model_skeleton, F, damaged.fps, false);
  mapped.unit = damaged.unit;
  mapped.file_unit_metres = damaged.file_unit_metres;
  mapped.source = damaged.source;
  for (std::size_t f = 0; f < F; ++f) {
    for (std::size_t m = 0; m < Jm; ++m) {
      const int c = clip_of[m];
      if (c < 0 || !damaged.is_observed(f, static_cast<std::size_t>(c))) continue;
      mapped.observed[f * Jm + m] = 1;
      any_matched_observed = true;
      for (int a = 0; a < 3; ++a) mapped.at(f, m, a) = damaged.at(f, static_cast<std::size_t>(c), a);
    }
  }
  if (!any_matched_observed) throw DataError("nothing to recover from: no joint the model knows is observed", damaged.source);
  const Motion at_model = resample(mapped, info.fps);
  const int64_t Fm = static_cast<int64_t>(at_model.frames());
  if (at_model.observed_count() == 0) {
    throw DataError("nothing left to recover from after resampling to the model's frame rate", damaged.source);
  }

  // ---- preprocess, windows, model, cross-fade -------------------------------------------------
  const Tensor pos = positions_tensor(at_model), obs = observed_tensor(at_model);
  const Preprocessed pre = impl_->preprocessor.forward(pos, obs);
  const int64_t T = info.options.window(), D = static_cast<int64_t>(Jm) * 3;
  const int64_t hop = std::max<int64_t>(1, static_cast<int64_t>(std::lround(static_cast<double>(T) * (1.0 - impl_->options.overlap))));
  std::vector<int64_t> starts;
  if (Fm <= T) {
    starts.push_back(0);
  } else {
    for (int64_t s = 0; s + T < Fm; s += hop) starts.push_back(s);
    starts.push_back(Fm - T);
  }
  const Tensor data = pre.data.to(torch::kFloat32).reshape({Fm, D});
  const Tensor mask = obs.unsqueeze(-1).expand({Fm, static_cast<int64_t>(Jm), 3}).reshape({Fm, D}).to(torch::kFloat32);
  // Triangular cross-fade weights: a window's edges, where it has the least context, count least.
  std::vector<float> wv(static_cast<std::size_t>(T));
  for (int64_t t = 0; t < T; ++t) wv[static_cast<std::size_t>(t)] = static_cast<float>(std::min(t + 1, T - t));
  const Tensor weights = torch::tensor(wv).view({T, 1});
  Tensor sum = torch::zeros({std::max(Fm, T), D});
  Tensor norm = torch::zeros({std::max(Fm, T), 1});
  {
    torch::InferenceMode guard;
    const Network& model = impl_->loaded.network;  // any architecture
    for (std::size_t b = 0; b < starts.size(); b += static_cast<std::size_t>(impl_->options.batch_size)) {
      const std::size_t e = std::min(starts.size(), b + static_cast<std::size_t>(impl_->options.batch_size));
      std::vector<Tensor> xs, ms;
      for (std::size_t k = b; k < e; ++k) {
        const int64_t s = starts[k], len = std::min(T, Fm - s);
        Tensor x = torch::zeros({T, D}), m = torch::zeros({T, D});
        x.slice(0, 0, len).copy_(data.slice(0, s, s + len));
        m.slice(0, 0, len).copy_(mask.slice(0, s, s + len));
        xs.push_back(x);
        ms.push_back(m);
      }
      const Tensor y = model.forward(torch::stack(xs), torch::stack(ms));
      for (std::size_t k = b; k < e; ++k) {
        const int64_t s = starts[k];
        sum.slice(0, s, s + T).add_(y[static_cast<int64_t>(k - b)] * weights);
        norm.slice(0, s, s + T).add_(weights);
      }
    }
  }
  const Tensor recovered_norm = (sum.slice(0, 0, Fm) / norm.slice(0, 0, Fm)).to(torch::kFloat64).view({Fm, static_cast<int64_t>(Jm), 3});
  const Tensor recovered_model = impl_->preprocessor.inverse(recovered_norm, pre.transform);

  // ---- back to the clip's fps and joint order; observed values pass through --------------------
  Tensor recovered = recovered_model;
  if (info.fps != damaged.fps || Fm != static_cast<int64_t>(F)) {
    std::vector<double> at(F);
    for (std::size_t f = 0; f < F; ++f) at[f] = static_cast<double>(f) * info.fps / damaged.fps;
    recovered = sample_frames(recovered_model, at);
  }
  recovered = recovered.contiguous();
  const double* rec = recovered.data_ptr<double>();

  Recovery out;
  out.motion = damaged;
  out.stats.frames = F;
  out.stats.joints = Jc;
  out.stats.windows = starts.size();
  out.stats.filled_per_joint.assign(Jc, 0);
  const double blend = impl_->options.boundary_blend_seconds;
  Motion interpolated;
  if (!unknown.empty()) out.stats.interpolated_joints = unknown;
  if (!unknown.empty() || blend > 0.0) interpolated = SplineFiller().fill(damaged);
  // Frames from each sample to the nearest observed sample of its joint (F + 1 = none observed).
  std::vector<std::size_t> distance;
  if (blend > 0.0) {
    distance.assign(F * Jc, F + 1);
    for (std::size_t j = 0; j < Jc; ++j) {
      std::size_t d = F + 1;
      for (std::size_t f = 0; f < F; ++f) {
        d = damaged.is_observed(f, j) ? 0 : std::min(d + 1, F + 1);
        distance[f * Jc + j] = d;
      }
      d = F + 1;
      for (std::size_t f = F; f-- > 0;) {
        d = damaged.is_observed(f, j) ? 0 : std::min(d + 1, F + 1);
        distance[f * Jc + j] = std::min(distance[f * Jc + j], d);
      }
    }
  }
  for (std::size_t f = 0; f < F; ++f) {
    for (std::size_t j = 0; j < Jc; ++j) {
      if (damaged.is_observed(f, j)) continue;
      const int m = model_of[j];
      // The spline's weight: all of it for joints the model does not know, none without an edge.
      double w = (m < 0) ? 1.0 : 0.0;
      if (m >= 0 && blend > 0.0 && distance[f * Jc + j] <= F) {
        w = std::exp(-static_cast<double>(distance[f * Jc + j]) / (damaged.fps * blend));
      }
      for (int a = 0; a < 3; ++a) {
        const double net = m >= 0 ? rec[(f * Jm + static_cast<std::size_t>(m)) * 3 + static_cast<std::size_t>(a)] : 0.0;
        out.motion.at(f, j, a) = w > 0.0 ? w * interpolated.at(f, j, a) + (1.0 - w) * net : net;
      }
      out.motion.observed[f * Jc + j] = 1;
      ++out.stats.filled;
      ++out.stats.filled_per_joint[j];
    }
  }
  for (double v : out.motion.positions) {
    if (!std::isfinite(v)) throw InternalError("recovery produced a non-finite value", damaged.source);
  }
  out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

std::map<std::string, std::string> read_joint_map(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open joint map", path);
  std::map<std::string, std::string> out;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    for (char& c : line)
      if (c == ',' || c == '\t') c = ' ';
    std::istringstream ss(line);
    std::string from, to, extra;
    if (!(ss >> from)) continue;
    if (!(ss >> to) || (ss >> extra)) throw ParseError("expected 'clip_name model_name'", path, n);
    if (!out.emplace(from, to).second) throw ParseError("joint '" + from + "' is mapped twice", path, n);
  }
  return out;
}

}  // namespace ban
