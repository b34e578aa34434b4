// ban::Recoverer: the torch-free half of recovery. Joint matching, resampling, the window
// schedule and the edge blend run here; the network itself runs in the backend
// (ban/recover/backend.hpp), loaded on first use.
#include "ban/recover.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ban/error.hpp"
#include "library_dir.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/recover/backend.hpp"
#include "ban/recover/boundary_blend.hpp"
#include "ban/recover/joint_match.hpp"
#include "ban/recover/window_schedule.hpp"
#include "../util/parallel.hpp"

#ifndef BAN_DATA_RELATIVE
#error "BAN_DATA_RELATIVE (share/ban relative to the library folder) must be defined by the build"
#endif

namespace ban {

namespace fs = std::filesystem;

struct Recoverer::Impl {
  RecoverOptions options;
  std::string path;
  std::unique_ptr<NetworkModel> model;
};

namespace {

// Positions [F, J, 3] sampled at fractional frame positions (linear, clamped at the ends).
std::vector<double> sample_frames(const std::vector<double>& x, std::size_t frames, std::size_t joints,
                                  const std::vector<double>& at) {
  const std::size_t row = joints * 3;
  std::vector<double> out(at.size() * row);
  for (std::size_t k = 0; k < at.size(); ++k) {
    const double t = std::clamp(at[k], 0.0, static_cast<double>(frames - 1));
    const auto i0 = static_cast<std::size_t>(std::floor(t));
    const std::size_t i1 = std::min(i0 + 1, frames - 1);
    const double w = t - static_cast<double>(i0);
    for (std::size_t i = 0; i < row; ++i) {
      const double a = x[i0 * row + i], b = x[i1 * row + i];
      out[k * row + i] = a + w * (b - a);
    }
  }
  return out;
}

// The model frames the output reads: for each clip frame with a missing sample of a joint the
// model knows, the model frames sample_frames interpolates it from (the frame itself when `at`
// is empty: no resampling).
std::vector<bool> model_frames_read(const Motion& damaged, const JointMatch& match, const std::vector<double>& at,
                                    std::size_t Fm) {
  std::vector<bool> read(Fm, false);
  for (std::size_t f = 0; f < damaged.frames(); ++f) {
    bool missing = false;
    for (std::size_t j = 0; j < damaged.joints() && !missing; ++j)
      missing = match.model_of[j] >= 0 && !damaged.is_observed(f, j);
    if (!missing) continue;
    if (at.empty()) {
      read[f] = true;
      continue;
    }
    const double t = std::clamp(at[f], 0.0, static_cast<double>(Fm - 1));
    const auto i0 = static_cast<std::size_t>(std::floor(t));
    read[i0] = read[std::min(i0 + 1, Fm - 1)] = true;
  }
  return read;
}

// models/<relative> in share/ban next to libban_core (installed layout), then in the build
// tree's share/ban next to its lib/ folder.
bool find_shipped(const std::string& relative, std::string& found, std::vector<std::string>& tried) {
  std::vector<fs::path> candidates;
  if (const std::string lib = detail::library_dir(); !lib.empty()) {
    candidates.push_back((fs::path(lib) / BAN_DATA_RELATIVE / "models" / relative).lexically_normal());
    candidates.push_back((fs::path(lib) / ".." / "share" / "ban" / "models" / relative).lexically_normal());
  }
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

void check_options(const RecoverOptions& options) {
  if (!(options.overlap >= 0.0 && options.overlap < 1.0)) throw ArgumentError("recover: overlap must be in [0, 1)");
  if (options.batch_size <= 0) throw ArgumentError("recover: batch size must be positive");
  if (options.threads < 0) throw ArgumentError("recover: threads must be 0 (one per core) or more");
  if (!(options.boundary_blend_seconds >= 0.0 && std::isfinite(options.boundary_blend_seconds))) {
    throw ArgumentError("recover: the boundary blend time must be a finite number >= 0 (0 = off)");
  }
}

void check_clip(const Motion& damaged) {
  if (damaged.joints() == 0) throw DataError("the clip has no joints", damaged.source);
  if (!(damaged.fps > 0.0)) throw DataError("the clip has no frame rate (set its fps)", damaged.source);
  damaged.validate();
  if (damaged.frames() == 0) throw DataError("the clip has no frames", damaged.source);
  if (damaged.observed_count() == 0) throw DataError("nothing to recover from: every value is missing", damaged.source);
}

// The clip in the model's joint order (at the clip's fps); joints absent from the clip missing.
Motion in_model_order(const Motion& damaged, const Skeleton& model, const JointMatch& match) {
  const std::size_t F = damaged.frames(), Jm = model.size();
  Motion mapped = Motion::make(model, F, damaged.fps, false);
  mapped.unit = damaged.unit;
  mapped.file_unit_metres = damaged.file_unit_metres;
  mapped.source = damaged.source;
  bool any = false;
  for (std::size_t f = 0; f < F; ++f) {
    for (std::size_t m = 0; m < Jm; ++m) {
      const int c = match.clip_of[m];
      if (c < 0 || !damaged.is_observed(f, static_cast<std::size_t>(c))) continue;
      mapped.observed[f * Jm + m] = 1;
      any = true;
      for (int a = 0; a < 3; ++a) mapped.at(f, m, a) = damaged.at(f, static_cast<std::size_t>(c), a);
    }
  }
  if (!any) throw DataError("nothing to recover from: no joint the model knows is observed", damaged.source);
  return mapped;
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
  check_options(options);
  impl_->options = options;
  impl_->path = options.model_path.empty() ? default_model_path() : options.model_path;
  impl_->model = network_backend().load(impl_->path);
}

Recoverer::~Recoverer() = default;
Recoverer::Recoverer(Recoverer&&) noexcept = default;
Recoverer& Recoverer::operator=(Recoverer&&) noexcept = default;

const std::vector<std::string>& Recoverer::joint_names() const { return impl_->model->info().skeleton.names(); }
const Skeleton& Recoverer::skeleton() const { return impl_->model->info().skeleton; }
double Recoverer::fps() const { return impl_->model->info().fps; }
std::size_t Recoverer::window() const { return impl_->model->info().window; }
const std::string& Recoverer::model_path() const { return impl_->path; }
std::string Recoverer::name() const { return impl_->model->info().architecture; }

Motion Recoverer::fill(const Motion& damaged) const { return recover(damaged).motion; }

Recovery Recoverer::recover(const Motion& damaged) const {
  const auto started = std::chrono::steady_clock::now();
  const NetworkInfo& info = impl_->model->info();
  check_clip(damaged);
  const JointMatch match = match_joints(damaged.skeleton, info.skeleton, impl_->options.joint_map, damaged.source);
  if (!impl_->options.allow_unmatched_joints && !match.exact())
    throw SkeletonError(mismatch_message(match), damaged.source);

  // The network's estimate of every sample, at the model's fps, then at the clip's.
  const Motion at_model = resample(in_model_order(damaged, info.skeleton, match), info.fps);
  if (at_model.observed_count() == 0) {
    throw DataError("nothing left to recover from after resampling to the model's frame rate", damaged.source);
  }
  const std::size_t F = damaged.frames(), Jc = damaged.joints(), Jm = info.skeleton.size(), Fm = at_model.frames();
  const bool resampled = info.fps != damaged.fps || Fm != F;
  std::vector<double> at;  // model time of each clip frame
  for (std::size_t f = 0; f < F && resampled; ++f) at.push_back(static_cast<double>(f) * info.fps / damaged.fps);
  const std::vector<std::size_t> starts = windows_holding(window_starts(Fm, info.window, impl_->options.overlap),
                                                          info.window, model_frames_read(damaged, match, at, Fm));
  std::vector<double> rec;
  const std::size_t batches = (starts.size() + static_cast<std::size_t>(impl_->options.batch_size) - 1) /
                              static_cast<std::size_t>(impl_->options.batch_size);
  const std::size_t threads = detail::thread_count(static_cast<std::size_t>(impl_->options.threads), batches);
  detail::run_with_helpers(threads - 1,
                           [&] { rec = impl_->model->predict(at_model, starts, impl_->options.batch_size); });
  if (resampled) rec = sample_frames(rec, Fm, Jm, at);

  // Observed values pass through; missing ones get the network, blended with the local spline
  // next to gap edges (and the spline alone for joints the model does not know).
  Recovery out;
  out.motion = damaged;
  out.stats.frames = F;
  out.stats.joints = Jc;
  out.stats.windows = starts.size();
  out.stats.filled_per_joint.assign(Jc, 0);
  out.stats.interpolated_joints = match.unknown;
  const double blend = impl_->options.boundary_blend_seconds;
  Motion interpolated;
  if (!match.unknown.empty() || blend > 0.0) interpolated = SplineFiller().fill(damaged);
  std::vector<std::size_t> distance;
  if (blend > 0.0) distance = distance_to_observed(damaged);
  for (std::size_t f = 0; f < F; ++f) {
    for (std::size_t j = 0; j < Jc; ++j) {
      if (damaged.is_observed(f, j)) continue;
      const int m = match.model_of[j];
      const double w = m < 0 ? 1.0 : (blend > 0.0 ? boundary_weight(distance[f * Jc + j], F, damaged.fps, blend) : 0.0);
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
