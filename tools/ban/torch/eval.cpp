// `ban eval --data DIR [--split val] [--methods all|list] [--protocols long-gap,random]
//           [--seed N] [--repeats N] [--max-clips N] [--out DIR] [--quick] [--model MODEL.pt]
//           [--baselines DIR] [--blend-seconds S] [--turn DEG]`
#include <fmt/core.h>

#include <memory>
#include <sstream>

#include "ban/error.hpp"
#include "ban/eval.hpp"
#include "../commands.hpp"
#include "../torch_commands.hpp"

namespace ban::cli {

namespace {
std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// The command's inputs: EvalOptions and FillerSources bound straight to their fields, so the
// defaults are the library's.
struct EvalArgs {
  EvalOptions options;
  FillerSources sources;
  std::string methods = "all", protocols = "long-gap,random";
  double blend = -1.0;
  bool quick = false;
};

void run_eval(EvalArgs a) {
  a.sources.data_dir = a.options.data_dir;
  if (a.blend >= 0.0) a.sources.boundary_blend_seconds = a.blend;
  if (a.quick) {
    a.options.repeats = 1;
    if (a.options.max_clips == 0) a.options.max_clips = 4;
  }
  a.options.protocols = expand_protocol_groups(split_list(a.protocols));
  const std::vector<std::string> names =
      a.methods == "all" ? available_methods(a.sources.model_path, a.sources.baseline_dir) : split_list(a.methods);
  std::vector<std::shared_ptr<GapFiller>> fillers;
  for (const auto& n : names) fillers.push_back(make_filler(n, a.sources));
  const EvalResult r =
      evaluate(a.options, fillers, [](const std::string& clip) { fmt::print(stderr, "  {}\n", clip); });
  fmt::print("{}", tables_markdown(r));
  fmt::print("wall time {:.1f} s{}\n", r.seconds,
             a.options.out_dir.empty() ? std::string() : "; outputs in " + a.options.out_dir);
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto* cmd = add_torch_subcommand(app, "eval");
  auto a = std::make_shared<EvalArgs>();
  EvalOptions& o = a->options;
  cmd->add_option("--data", o.data_dir, "folder with manifest.tsv (or holding cmu/manifest.tsv)")->required();
  cmd->add_option(
      "--manifest", o.manifests,
      "manifest file (or folder: its manifest*.tsv) to read instead of manifest.tsv, "
      "relative to the data folder; repeatable, e.g. --manifest manifest.tsv --manifest manifest-extra.tsv");
  cmd->add_option("--split", o.split, "train or val")->capture_default_str();
  cmd->add_option("--methods", a->methods,
                  "all, or a comma list of ensemble, auto, linear, spline, lrmc, sr-l1, pca, rigid-body, pattern, ban, "
                  "ban-network, lstm, fcnn")
      ->capture_default_str();
  cmd->add_option(
         "--protocols", a->protocols,
         "comma list: long-gap (0.5, 1, 1.5, 2 s), random (10-40 %), extremity (knee/ankle/elbow/wrist, 0.5-2 s), "
         "long-random (10-40 %, long stretches), limb (a limb segment, every joint of it, 0.5-2 s), hard (extremity + "
         "long-random + limb), or explicit forms like long-gap:1.5")
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "seed of the damage masks")->capture_default_str();
  cmd->add_option("--repeats", o.repeats, "masks per clip and protocol")->capture_default_str();
  cmd->add_option("--max-clips", o.max_clips, "use at most this many clips (0 = all)")->capture_default_str();
  cmd->add_option("--out", o.out_dir, "folder for results.md/.csv/.json, plots and strips");
  cmd->add_option(
      "--model", a->sources.model_path,
      "BAN model of ban, ensemble and auto (default: per clip, the installed model set its skeleton fits, as "
      "`ban recover` picks)");
  cmd->add_option("--baselines", a->sources.baseline_dir,
                  "folder with lstm-<tag>.pt and fcnn-<tag>.pt, <tag> that of --model ban-<tag>.pt (default: that of "
                  "the set each clip fits; "
                  "default folder: the shipped models/baselines)");
  cmd->add_option("--blend-seconds", a->blend,
                  "boundary blend of method ban: spline weight exp(-d/S) at d s from the gap's edge (0 = off; "
                  "default: the recoverer's)")
      ->check(CLI::Range(0.0, 60.0));
  cmd->add_option("--turn", o.turn_degrees,
                  "turn every clip by this many degrees about x before damage (180 = upside down)")
      ->check(CLI::Range(-360.0, 360.0));
  cmd->add_flag("--quick", a->quick, "a few clips, one mask each (minutes on 2 cores)");
  cmd->callback([a] { run_eval(*a); });
}

}  // namespace ban::cli
