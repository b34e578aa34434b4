// `ban convert FILE [--asf SKELETON.asf] [--units cm] [--fps N] [--end-sites named|all|none] [--nan-free]
// [--no-rewrite]
//  -o OUT.csv|OUT.trc|OUT.c3d`
#include <fmt/core.h>

#include <memory>

#include "ban/io/manifest.hpp"
#include "commands.hpp"

namespace ban::cli {

namespace {

// The command's inputs, bound to the library's LoadOptions and WriteOptions (their defaults).
struct ConvertArgs {
  std::string file, units = "file", out, end_sites = "named";
  io::LoadOptions load;
  io::WriteOptions write;
  bool nan_free = false, fresh = false;
};

void run_convert(ConvertArgs a) {
  a.load.unit = parse_unit(a.units);
  a.load.include_end_sites = a.end_sites == "all";
  a.load.convention_end_sites = a.end_sites == "named";
  const Motion m = io::read_motion(a.file, a.load);
  if (a.nan_free) a.write.trc_missing = io::TrcMissing::Refuse;
  if (a.fresh) a.write.rewrite_source = false;
  io::write_motion(m, a.out, a.write);
  fmt::print("wrote {} ({} frames, {} joints, {:g} fps, units {})\n", a.out, m.frames(), m.joints(), m.fps,
             to_string(m.unit));
}

}  // namespace

void add_convert_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "convert", "Convert an AMC, BVH, CSV, C3D or TRC clip to positions as CSV, TRC or C3D (by the output extension)");
  auto a = std::make_shared<ConvertArgs>();
  cmd->add_option("FILE", a->file, "clip to read")->required();
  cmd->add_option("--asf", a->load.asf, "ASF skeleton for an AMC clip (default: <subject>.asf near the file)");
  cmd->add_option("--units", a->units, "output length unit: file, mm, cm, m, in")->capture_default_str();
  cmd->add_option("--fps", a->load.fps, "frame rate for formats that carry none (AMC; default 120)");
  cmd->add_option("--end-sites", a->end_sites,
                  "BVH End Sites as joints '<parent>_end': named (those a naming convention names, where the "
                  "offset is not zero: the CMU BVH's tips), all, none")
      ->capture_default_str()
      ->check(CLI::IsMember({"named", "all", "none"}));
  cmd->add_option("-o,--output", a->out, "file to write: .csv, .trc or .c3d")->required();
  cmd->add_flag("--nan-free", a->nan_free, "TRC output: refuse to write missing samples (for tools that fail on NaN)");
  cmd->add_flag("--no-rewrite", a->fresh,
                "C3D output from a C3D file: write a new file instead of rewriting the source");
  cmd->callback([a] { run_convert(*a); });
}

}  // namespace ban::cli
