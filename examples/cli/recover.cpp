// `ban recover DAMAGED.csv -o RECOVERED.csv [--model MODEL.pt] [--fps N]
//              [--method ban|linear|spline] [--joint-map FILE] [--allow-unmatched-joints]`
#include <fmt/core.h>

#include <cmath>
#include <memory>

#include "ban/error.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/io/manifest.hpp"
#include "ban/io/csv.hpp"
#include "ban/recover.hpp"
#include "commands.hpp"

namespace ban::cli {

void add_recover_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("recover", "Fill the missing cells of a clip (CSV, BVH or AMC) and write a CSV");
  static std::string in, out, method = "ban", model, joint_map, asf;
  static double fps = 0.0;
  static double blend = RecoverOptions{}.boundary_blend_seconds;
  static bool allow_unmatched = false;
  cmd->add_option("DAMAGED", in, "clip with missing cells (CSV: empty or nan cells)")->required();
  cmd->add_option("-o,--output", out, "CSV to write (written atomically; nothing is written on error)")->required();
  cmd->add_option("--model", model, "model file (default: the shipped ban-cmu31.pt)");
  auto* fps_option = cmd->add_option("--fps", fps, "frame rate (default: the file's '# fps=' comment; required if absent)");
  cmd->add_option("--method", method, "gap filler: ban, linear or spline")->capture_default_str();
  cmd->add_option("--blend-seconds", blend,
                  "near a gap's edge blend in the spline: its weight is exp(-d/S) at d s from the edge (0 = the network alone)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 60.0));
  cmd->add_option("--joint-map", joint_map, "file of 'clip_joint model_joint' lines to rename joints");
  cmd->add_flag("--allow-unmatched-joints", allow_unmatched,
                "interpolate clip joints the model does not know instead of failing");
  cmd->add_option("--asf", asf, "ASF skeleton when DAMAGED is an AMC file");
  cmd->callback([fps_option] {
    // A given --fps that is not a frame rate is an error, not "absent" (0, -30 and nan were ignored).
    if (fps_option->count() > 0 && !(fps > 0 && std::isfinite(fps))) {
      throw ArgumentError("--fps must be a positive number, got " + fps_option->results().front(), in);
    }
    if (method != "ban" && method != "linear" && method != "spline") {
      throw ArgumentError("unknown --method '" + method + "' (use ban, linear or spline)");
    }
    ban::io::LoadOptions load;
    load.asf = asf;
    Motion damaged = io::read_motion(in, load);
    if (fps_option->count() > 0) damaged.fps = fps;
    if (!(damaged.fps > 0)) throw ArgumentError("no frame rate: pass --fps or add a '# fps=' comment", in);
    if (damaged.frames() == 0) throw DataError("the clip has no frames", in);
    const std::size_t total = damaged.frames() * damaged.joints();
    const std::size_t missing = total - damaged.observed_count();
    if (damaged.observed_count() == 0) throw DataError("every cell is missing: nothing to recover from", in);
    Motion filled;
    std::string detail, used = method;
    if (method == "ban") {
      RecoverOptions options;
      options.model_path = model;
      options.allow_unmatched_joints = allow_unmatched;
      options.boundary_blend_seconds = blend;
      if (!joint_map.empty()) options.joint_map = read_joint_map(joint_map);
      const Recoverer recoverer(options);
      Recovery r = recoverer.recover(damaged);
      filled = std::move(r.motion);
      used = recoverer.name();  // the model file's architecture: ban, lstm or fcnn
      detail = fmt::format(" ({} windows, {:.2f} s, {:.0f} frames/s)", r.stats.windows, r.stats.seconds,
                           static_cast<double>(r.stats.frames) / std::max(r.stats.seconds, 1e-9));
      if (!r.stats.interpolated_joints.empty()) {
        std::string names;
        for (const auto& n : r.stats.interpolated_joints) names += (names.empty() ? "" : ", ") + n;
        detail += "; interpolated (unknown to the model): " + names;
      }
    } else if (method == "linear") {
      filled = LinearFiller().fill(damaged);
    } else if (method == "spline") {
      filled = SplineFiller().fill(damaged);
    } else {
      throw ArgumentError("unknown --method '" + method + "' (use ban, linear or spline)");
    }
    io::write_csv(filled, out);
    fmt::print("{}: filled {} of {} joint samples with {}{}; wrote {}\n", in, missing, total, used, detail, out);
  });
}

}  // namespace ban::cli
