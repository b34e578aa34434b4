// `ban eval --data DIR [--split val] [--methods all|list] [--protocols long-gap,random]
//           [--seed N] [--out DIR] [--quick] [--model MODEL.pt] [--baselines DIR]`
#include <fmt/core.h>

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
}  // namespace

void add_eval_command(CLI::App& app) {
  auto* cmd = add_torch_subcommand(app, "eval");
  static std::string data, split = "val", methods = "all", protocols = "long-gap,random", out, model, baselines;
  static std::vector<std::string> manifests;
  static std::uint64_t seed = 1;
  static int repeats = 3;
  static std::size_t max_clips = 0;
  static bool quick = false;
  static double blend = -1.0, turn = 0.0;
  cmd->add_option("--data", data, "folder with manifest.tsv (or holding cmu/manifest.tsv)")->required();
  cmd->add_option(
      "--manifest", manifests,
      "manifest file (or folder: its manifest*.tsv) to read instead of manifest.tsv, "
      "relative to the data folder; repeatable, e.g. --manifest manifest.tsv --manifest manifest-extra.tsv");
  cmd->add_option("--split", split, "train or val")->capture_default_str();
  cmd->add_option("--methods", methods,
                  "all, or a comma list of ensemble, linear, spline, lrmc, sr-l1, pca, ban, ban-network, lstm, fcnn")
      ->capture_default_str();
  cmd->add_option(
         "--protocols", protocols,
         "comma list: long-gap (0.5, 1, 1.5, 2 s), random (10-40 %), extremity (knee/ankle/elbow/wrist, 0.5-2 s), "
         "long-random (10-40 %, long stretches), hard (extremity + long-random), or explicit forms like long-gap:1.5")
      ->capture_default_str();
  cmd->add_option("--seed", seed, "seed of the damage masks")->capture_default_str();
  cmd->add_option("--repeats", repeats, "masks per clip and protocol")->capture_default_str();
  cmd->add_option("--max-clips", max_clips, "use at most this many clips (0 = all)");
  cmd->add_option("--out", out, "folder for results.md/.csv/.json, plots and strips");
  cmd->add_option("--model", model, "BAN model (default: the shipped one)");
  cmd->add_option("--baselines", baselines,
                  "folder with lstm-cmu31.pt and fcnn-cmu31.pt (default: the shipped models/baselines)");
  cmd->add_option("--blend-seconds", blend,
                  "boundary blend of method ban: spline weight exp(-d/S) at d s from the gap's edge (0 = off; "
                  "default: the recoverer's)")
      ->check(CLI::Range(0.0, 60.0));
  cmd->add_option("--turn", turn, "turn every clip by this many degrees about x before damage (180 = upside down)")
      ->check(CLI::Range(-360.0, 360.0));
  cmd->add_flag("--quick", quick, "a few clips, one mask each (minutes on 2 cores)");
  cmd->callback([] {
    EvalOptions o;
    o.data_dir = data;
    o.manifests = manifests;
    o.split = split;
    o.seed = seed;
    o.repeats = quick ? 1 : repeats;
    o.max_clips = quick && max_clips == 0 ? 4 : max_clips;
    o.out_dir = out;
    o.turn_degrees = turn;
    o.protocols.clear();
    for (const auto& p : split_list(protocols)) {
      if (p == "long-gap")
        for (const char* s : {"long-gap:0.5", "long-gap:1", "long-gap:1.5", "long-gap:2"}) o.protocols.push_back(s);
      else if (p == "random")
        for (const char* s : {"random:0.1", "random:0.2", "random:0.3", "random:0.4"}) o.protocols.push_back(s);
      else if (p == "extremity" || p == "hard")
        for (const char* s : {"extremity:0.5", "extremity:1", "extremity:1.5", "extremity:2"}) o.protocols.push_back(s);
      if (p == "long-random" || p == "hard")
        for (const char* s : {"long-random:0.1", "long-random:0.2", "long-random:0.3", "long-random:0.4"})
          o.protocols.push_back(s);
      if (p != "long-gap" && p != "random" && p != "extremity" && p != "long-random" && p != "hard")
        o.protocols.push_back(p);
    }
    std::vector<std::string> names = methods == "all" ? available_methods(model, baselines) : split_list(methods);
    std::vector<std::shared_ptr<GapFiller>> fillers;
    for (const auto& n : names) fillers.push_back(make_filler(n, model, data, baselines, blend));
    const EvalResult r = evaluate(o, fillers, [](const std::string& clip) { fmt::print(stderr, "  {}\n", clip); });
    fmt::print("{}\n{}\n{}\n", table1_markdown(r), table2_markdown(r), fig4_markdown(r));
    fmt::print("{}\n{}\n", extremity_markdown(r), long_random_markdown(r));
    fmt::print("wall time {:.1f} s{}\n", r.seconds, out.empty() ? std::string() : "; outputs in " + out);
  });
}

}  // namespace ban::cli
