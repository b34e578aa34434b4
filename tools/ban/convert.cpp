// `ban convert FILE [--asf SKELETON.asf] [--units cm] [--nan-free] -o OUT.csv|OUT.trc|OUT.c3d`
#include <fmt/core.h>

#include "ban/io/manifest.hpp"
#include "commands.hpp"

namespace ban::cli {

void add_convert_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "convert", "Convert an AMC, BVH, CSV, C3D or TRC clip to positions as CSV, TRC or C3D (by the output extension)");
  static std::string file, asf, units = "file", out;
  static double fps = 0.0;
  static bool nan_free = false, fresh = false;
  cmd->add_option("FILE", file, "clip to read")->required();
  cmd->add_option("--asf", asf, "ASF skeleton for an AMC clip (default: <subject>.asf near the file)");
  cmd->add_option("--units", units, "output length unit: file, mm, cm, m, in")->capture_default_str();
  cmd->add_option("--fps", fps, "frame rate for formats that carry none (AMC; default 120)");
  cmd->add_option("-o,--output", out, "file to write: .csv, .trc or .c3d")->required();
  cmd->add_flag("--nan-free", nan_free, "TRC output: refuse to write missing samples (for tools that fail on NaN)");
  cmd->add_flag("--no-rewrite", fresh, "C3D output from a C3D file: write a new file instead of rewriting the source");
  cmd->callback([] {
    ban::io::LoadOptions options;
    options.asf = asf;
    options.unit = ban::parse_unit(units);
    options.fps = fps;
    const ban::Motion m = ban::io::read_motion(file, options);
    ban::io::WriteOptions wo;
    wo.trc_missing = nan_free ? ban::io::TrcMissing::Refuse : ban::io::TrcMissing::Blank;
    wo.rewrite_source = !fresh;
    ban::io::write_motion(m, out, wo);
    fmt::print("wrote {} ({} frames, {} joints, {:g} fps, units {})\n", out, m.frames(), m.joints(), m.fps,
               ban::to_string(m.unit));
  });
}

}  // namespace ban::cli
