// `ban bench-recover`: recovery throughput and peak memory of the shipped (or a given) model on
// a long clip: frames per second of Recoverer::recover, wall time, and the process's peak
// resident set. Torch-free: it measures what a pipeline linking the facade gets.
//
// The clip is a real file (--clip, tiled or cut to --frames) or, by default, a synthetic clip on
// the model's skeleton (smooth per-joint trajectories; the model's cost does not depend on the
// motion). Damage: in every 60-frame block, --missing of the joints (seeded) are missing, so
// every model window has gaps to fill.
#include <fmt/core.h>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "ban/cmu_skeleton.hpp"
#include "ban/error.hpp"
#include "ban/io/manifest.hpp"
#include "ban/fill/default_fill.hpp"
#include "ban/recover.hpp"
#include "ban/runtime.hpp"
#include "../commands.hpp"
#include "../torch_commands.hpp"

namespace ban::cli {

namespace {

struct BenchRecoverSettings {
  std::string model;
  std::string clip;
  std::size_t frames = 10000;
  double fps = 30.0;
  double missing = 0.4;
  int repeats = 3;
  unsigned seed = 1;
  std::string method = "ensemble";  // or "ban" (the network with its boundary blend)
};

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

// A clip of `frames` frames on `skeleton`: each joint at a fixed offset plus slow sinusoids.
Motion synthetic_clip(const Skeleton& skeleton, std::size_t frames, double fps) {
  Motion m = Motion::make(skeleton, frames, fps);
  m.unit = Unit::Centimetre;
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = static_cast<double>(f) / fps;
    for (std::size_t j = 0; j < skeleton.size(); ++j) {
      const double jd = static_cast<double>(j);
      m.at(f, j, 0) = 10.0 * std::sin(0.3 * jd) + 5.0 * std::sin(2.0 * t + jd) + 20.0 * t;
      m.at(f, j, 1) = 100.0 + 3.0 * jd + 4.0 * std::cos(3.0 * t + 0.5 * jd);
      m.at(f, j, 2) = 10.0 * std::cos(0.3 * jd) + 5.0 * std::sin(1.5 * t + 2.0 * jd);
    }
  }
  return m;
}

// `source` repeated (or cut) to `frames` frames.
Motion tiled(const Motion& source, std::size_t frames) {
  if (source.frames() == 0) throw DataError("the clip has no frames", source.source);
  Motion m = Motion::make(source.skeleton, frames, source.fps);
  m.unit = source.unit;
  m.file_unit_metres = source.file_unit_metres;
  m.source = source.source;
  const std::size_t per_frame = source.joints() * 3;
  for (std::size_t f = 0; f < frames; ++f) {
    const std::size_t s = f % source.frames();
    std::copy_n(source.pose(s), per_frame, m.pose(f));
    std::copy_n(source.observed.begin() + static_cast<std::ptrdiff_t>(s * source.joints()), source.joints(),
                m.observed.begin() + static_cast<std::ptrdiff_t>(f * source.joints()));
  }
  return m;
}

void damage(Motion& m, double missing, unsigned seed) {
  std::mt19937 rng(seed);
  const std::size_t J = m.joints(), block = 60;
  const std::size_t k =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(missing * static_cast<double>(J))));
  std::vector<std::size_t> joints(J);
  for (std::size_t b = 0; b < m.frames(); b += block) {
    std::iota(joints.begin(), joints.end(), std::size_t{0});
    std::shuffle(joints.begin(), joints.end(), rng);
    for (std::size_t f = b; f < std::min(m.frames(), b + block); ++f) {
      for (std::size_t i = 0; i < k; ++i) {
        m.observed[f * J + joints[i]] = 0;
        for (int a = 0; a < 3; ++a) m.at(f, joints[i], a) = std::nan("");
      }
    }
  }
}

void run(const BenchRecoverSettings& s) {
  if (s.frames == 0) throw ArgumentError("bench-recover: --frames must be positive");
  if (!(s.missing > 0.0 && s.missing < 1.0)) throw ArgumentError("bench-recover: --missing must be in (0, 1)");
  if (s.method != "ensemble" && s.method != "ban")
    throw ArgumentError("bench-recover: --method must be ensemble or ban");
  RecoverOptions options;
  options.model_path = s.model;
  const double rss_before_model = peak_rss_mib();
  const Recoverer recoverer(options);
  std::shared_ptr<DefaultFiller> ensemble;
  if (s.method == "ensemble") {
    DefaultFillOptions d;
    d.ban = options;
    ensemble = std::make_shared<DefaultFiller>(d);
  }
  const double rss_model = peak_rss_mib();

  Motion clip;
  if (s.clip.empty()) {
    clip = synthetic_clip(cmu_skeleton_for(recoverer.joint_names()), s.frames, s.fps);
  } else {
    Motion source = io::read_motion(s.clip);
    if (s.fps > 0 && !(source.fps > 0)) source.fps = s.fps;
    clip = tiled(source, s.frames);
  }
  damage(clip, s.missing, s.seed);

  const RuntimeInfo info = runtime_info();
  fmt::print("model {} ({} joints, {} fps, window {}); threads: torch {}, BLAS {}; BLAS {}\n", recoverer.model_path(),
             recoverer.joint_names().size(), recoverer.fps(), recoverer.window(), info.torch_threads,
             info.blas_threads < 0 ? std::string("?") : std::to_string(info.blas_threads), info.blas_library);
  fmt::print("clip {}: {} frames at {} fps, {} joints, {:.0f} % of joints missing in 60-frame blocks\n",
             s.clip.empty() ? std::string("synthetic") : s.clip, clip.frames(), clip.fps, clip.joints(),
             100.0 * s.missing);
  std::vector<double> seconds;
  std::size_t windows = 0, filled = 0;
  for (int r = 0; r < s.repeats + 1; ++r) {  // the first run warms up allocator and caches
    if (ensemble) {
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<EnsembleGap> gaps;
      std::vector<double> member_seconds;
      (void)ensemble->fill(clip, &gaps, &member_seconds);
      if (r == s.repeats) {
        std::string parts;
        for (std::size_t k = 0; k < member_seconds.size(); ++k)
          parts +=
              fmt::format("{}{} {:.2f} s", k ? ", " : "", ensemble->ensemble().members()[k].name, member_seconds[k]);
        fmt::print("members (last run): {}\n", parts);
        std::map<std::string, std::size_t> sources;  // where the gaps' weights came from
        for (const auto& g : gaps) ++sources[g.source];
        std::string counts;
        for (const auto& [source, n] : sources) counts += fmt::format("{}{} {}", counts.empty() ? "" : ", ", source, n);
        fmt::print("gap evidence (last run): {}\n", counts);
      }
      filled = 0;
      for (const auto& g : gaps) filled += g.frames;
      windows = gaps.size();
      if (r > 0) seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      continue;
    }
    const Recovery out = recoverer.recover(clip);
    windows = out.stats.windows;
    filled = out.stats.filled;
    if (r > 0) seconds.push_back(out.stats.seconds);
  }
  std::sort(seconds.begin(), seconds.end());
  const double median = seconds[seconds.size() / 2];
  fmt::print("recover ({}): {} {}, {} samples filled; median {:.3f} s over {} runs (min {:.3f}, max {:.3f})\n",
             s.method, windows, ensemble ? "gaps" : "windows", filled, median, seconds.size(), seconds.front(),
             seconds.back());
  fmt::print("throughput: {:.0f} frames/s\n", static_cast<double>(clip.frames()) / median);
  fmt::print("peak resident memory: {:.0f} MiB (process start to model loaded: {:.0f} -> {:.0f} MiB)\n", peak_rss_mib(),
             rss_before_model, rss_model);
}

}  // namespace

void add_bench_recover_command(CLI::App& app) {
  auto s = std::make_shared<BenchRecoverSettings>();
  auto* cmd = add_torch_subcommand(app, "bench-recover");
  cmd->add_option("--model", s->model, "model file (default: the shipped ban-cmu31.pt)");
  cmd->add_option("--clip", s->clip, "a real clip to tile to --frames (default: a synthetic clip)");
  cmd->add_option("--frames", s->frames, "clip length in frames")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  cmd->add_option("--fps", s->fps, "frame rate of the synthetic clip (or of a clip without one)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 10000.0));
  cmd->add_option("--missing", s->missing, "fraction of joints missing in each 60-frame block")->capture_default_str();
  cmd->add_option("--repeats", s->repeats, "timed runs (median reported) after one warm-up run")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--seed", s->seed, "seed of the damage")->capture_default_str();
  cmd->add_option("--method", s->method, "ensemble (the default fill) or ban (the network with its blend)")
      ->capture_default_str();
  cmd->callback([s] { run(*s); });
}

}  // namespace ban::cli
