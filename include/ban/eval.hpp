// `ban eval`: every method fills identical damage on the same clips; results as the paper's
// Table 1 (RMSE per activity x missing time, one joint removed), Table 2 (bone-length error
// per activity at 40 % missing) and Fig. 4 (RMSE against 10-40 % missing joints), written as
// Markdown, CSV and JSON, with SVG plots and skeleton strips.
#pragma once

#include "ban/export.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ban/fill/gap_filler.hpp"
#include "ban/fill/sr_l1.hpp"
#include "ban/metrics.hpp"

namespace ban {

struct BAN_API EvalOptions {
  std::string data_dir;                // folder with manifest.tsv (or holding cmu/manifest.tsv)
  std::vector<std::string> manifests;  // instead of manifest.tsv: io::read_manifests(found data_dir, manifests)
  std::string split = "val";
  std::vector<std::string> protocols{"long-gap:0.5", "long-gap:1", "long-gap:1.5", "long-gap:2",
                                     "random:0.1",   "random:0.2", "random:0.3",   "random:0.4"};
  std::uint64_t seed = 1;
  int repeats = 3;            // masks per (clip, protocol), each with its own seed
  std::size_t max_clips = 0;  // 0 = every clip of the split
  std::string out_dir;        // empty = no files
  bool strips = true;         // skeleton strips for a few clips (long-gap 1 s)
  // Stress test for poses the training data rarely has: every clip is turned by this many
  // degrees about the world x axis before damage (CMU is y-up: 90 = lying, 180 = upside down).
  double turn_degrees = 0.0;
};

struct BAN_API EvalCell {
  std::string method, protocol, activity;  // activity "all" = every clip pooled
  Scores scores;
  double seconds = 0;  // fill time summed over the cell's clips
};

struct BAN_API EvalResult {
  std::vector<std::string> methods, protocols, activities;
  std::vector<EvalCell> cells;
  std::map<std::string, int> clips_per_protocol;  // clips long enough for the protocol
  double seconds = 0;
  const EvalCell* find(const std::string& method, const std::string& protocol, const std::string& activity) const;
};

// What make_filler's methods read, beyond their name.
struct BAN_API FillerSources {
  // The BAN model of methods ban, ban-network, ensemble and auto; empty = per clip, the installed
  // model set its skeleton fits (pick_model, as `ban recover` picks: a Bandai Namco clip gets
  // ban-bn22.pt and its members). A clip no set fits gets the classical ensemble (ensemble,
  // auto) or a SkeletonError saying why (the networks).
  std::string model_path;
  // sr-l1: the pose dictionary is the train split of this folder (in cm); empty = each clip's own
  // complete frames.
  std::string data_dir;
  // lstm, fcnn: <name>-<tag>.pt here (empty = the shipped models/baselines), tag that of
  // model_path (ban-<tag>.pt; "cmu31" when otherwise named; when empty, the tag of the set each
  // clip fits); ensemble and auto:
  // lstm-<tag>.pt and sr-l1-<tag>.json here replace the model set's own when they exist.
  std::string baseline_dir;
  // ban: the boundary blend (RecoverOptions::boundary_blend_seconds); empty = the recoverer's default.
  std::optional<double> boundary_blend_seconds;
};

// A gap filler by name: ensemble, auto, linear, spline, lrmc, sr-l1, pca, rigid-body, pattern,
// ban, ban-network, lstm, fcnn. "ensemble" is the default fill (DefaultFiller) of the model set of
// sources.model_path, "auto" the same with EnsembleOptions::pick_best. "ban" is the Recoverer as
// users get it (with its boundary blend), "ban-network" the network alone (no blend). lstm and
// fcnn, the learned baselines, use baseline_model_path(name, baseline_dir), the network alone as
// published. ArgumentError for an unknown name or a model file of another architecture than the
// name says.
BAN_API std::shared_ptr<GapFiller> make_filler(const std::string& name, const FillerSources& sources = {});
// The positional form of earlier releases; kept for one release.
[[deprecated("use make_filler(name, FillerSources)")]] inline std::shared_ptr<GapFiller> make_filler(
    const std::string& name, const std::string& model_path, const std::string& data_dir = {},
    const std::string& baseline_dir = {}, double boundary_blend_seconds = -1.0) {
  FillerSources s{model_path, data_dir, baseline_dir, std::nullopt};
  if (boundary_blend_seconds >= 0.0) s.boundary_blend_seconds = boundary_blend_seconds;
  return make_filler(name, s);
}
// The protocol groups of `ban eval --protocols` expanded: long-gap (0.5, 1, 1.5, 2 s), random
// (10-40 %), extremity (0.5-2 s), long-random (10-40 %), hard (extremity and long-random); any
// other entry (long-gap:1.5, random:0.2, ...) is kept as it is.
BAN_API std::vector<std::string> expand_protocol_groups(const std::vector<std::string>& list);
// SR-L1 over the fully observed frames of the AMC clips of data_dir's train split, in cm.
BAN_API SrL1Filler sr_l1_from_manifest(const std::string& data_dir, const SrL1Options& options = {});

// The model file of a learned baseline ("lstm" | "fcnn") of the model set `tag` (ban-<tag>.pt;
// empty = "cmu31"): baseline_dir/<name>-<tag>.pt when baseline_dir is given, else the shipped
// models/baselines/<name>-<tag>.pt (Recoverer::shipped_model_path). IoError when it does not exist.
BAN_API std::string baseline_model_path(const std::string& name, const std::string& baseline_dir = {},
                                        const std::string& tag = "cmu31");
// "all" = every method available (ban, lstm, fcnn only when their model files are found).
BAN_API std::vector<std::string> available_methods(const std::string& model_path = {},
                                                   const std::string& baseline_dir = {});

// The clip turned by `degrees` about the world x axis (y towards z), as EvalOptions::turn_degrees
// does to every clip; NaN stays NaN.
BAN_API Motion turn_about_x(Motion motion, double degrees);

// Runs the evaluation; `progress` (may be empty) is told each finished clip.
BAN_API EvalResult evaluate(const EvalOptions& options, const std::vector<std::shared_ptr<GapFiller>>& methods,
                            const std::function<void(const std::string&)>& progress = {});

BAN_API std::string table1_markdown(const EvalResult& result);     // RMSE per activity x missing time
BAN_API std::string table2_markdown(const EvalResult& result);     // bone-length error at random 40 %
BAN_API std::string fig4_markdown(const EvalResult& result);       // RMSE against missing ratio
BAN_API std::string extremity_markdown(const EvalResult& result);  // RMSE per activity x missing time, extremity joint
BAN_API std::string long_random_markdown(const EvalResult& result);  // RMSE against ratio, long random gaps
BAN_API std::string limb_markdown(const EvalResult& result);         // RMSE per activity x missing time, a limb segment
// The tables above under "## " headings, each only where the result has its protocols (a run of
// `--protocols extremity` prints no empty Table 1); what results.md and `ban eval` print.
BAN_API std::string tables_markdown(const EvalResult& result);
BAN_API std::string to_csv(const EvalResult& result);
BAN_API std::string to_json(const EvalResult& result);

// Writes results.md/.csv/.json, rmse_vs_time.svg, rmse_vs_ratio.svg (+ PNG copies) to dir.
BAN_API void write_eval_outputs(const EvalResult& result, const std::string& dir);

}  // namespace ban
