// `ban recover DAMAGED.csv -o RECOVERED.csv [--model MODEL.pt] [--fps N]
//              [--method ensemble|auto|ban|lstm|fcnn|sr-l1|lrmc|pca|rigid-body|pattern|spline|linear]
//              [--joint-map FILE]
//              [--allow-unmatched-joints]`
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "ban/error.hpp"
#include "ban/fill/gap_policy.hpp"
#include "ban/fill/gap_report.hpp"
#include "ban/fill/method.hpp"
#include "ban/io/manifest.hpp"
#include "ban/io/csv.hpp"
#include "ban/recover.hpp"
#include "commands.hpp"

namespace ban::cli {

namespace {

// ", N of a static joint interpolated" when the ensemble interpolated gaps of joints that never move.
std::string static_note(const MethodFill& r) {
  const auto n = std::count_if(r.gaps.begin(), r.gaps.end(), [](const EnsembleGap& g) { return g.source == "static"; });
  return n ? fmt::format(", {} of a static joint interpolated", n) : std::string();
}

// Mean weight of each member over the gaps it could weigh (not a static joint's), as
// "ban 0.31, sr-l1 0.52, ...".
std::string weight_summary(const MethodFill& r) {
  std::vector<double> mean(r.member_names.size(), 0.0);
  std::size_t probed = 0, weighed = 0;
  for (const auto& g : r.gaps) {
    if (g.source == "static") continue;
    for (std::size_t k = 0; k < mean.size(); ++k) mean[k] += g.weights[k];
    probed += g.source == "probes";
    ++weighed;
  }
  std::string s;
  for (std::size_t k = 0; k < mean.size(); ++k)
    s += fmt::format("{}{} {:.2f}", k ? ", " : "", r.member_names[k],
                     weighed ? mean[k] / static_cast<double>(weighed) : 0.0);
  return fmt::format("{} gaps, {} weighted by their own probes{}; mean weights: {}", r.gaps.size(), probed,
                     static_note(r), s);
}

// How many gaps each member filled, as "sr-l1 12, rigid-body 3" (auto: one member per gap).
std::string pick_summary(const MethodFill& r) {
  std::vector<std::size_t> count(r.member_names.size(), 0);
  for (const auto& g : r.gaps)
    if (g.source != "static" && g.top_member() < count.size()) ++count[g.top_member()];
  std::string s;
  for (std::size_t k = 0; k < count.size(); ++k)
    if (count[k] > 0) s += fmt::format("{}{} {}", s.empty() ? "" : ", ", r.member_names[k], count[k]);
  return fmt::format("{} gaps, each filled by the member with the lowest error on its probes: {}{}", r.gaps.size(),
                     s.empty() ? "none" : s, static_note(r));
}

// " (...)" after the method's name in the report line.
std::string detail(const MethodFill& r, const MethodSpec& spec) {
  const FillMethod method = spec.method;
  if (r.network) {
    const RecoveryStats& st = *r.network;
    std::string d = fmt::format(" ({} windows, {:.2f} s, {:.0f} frames/s)", st.windows, st.seconds,
                                static_cast<double>(st.frames) / std::max(st.seconds, 1e-9));
    if (!st.interpolated_joints.empty()) {
      std::string names;
      for (const auto& n : st.interpolated_joints) names += (names.empty() ? "" : ", ") + n;
      d += "; interpolated (unknown to the model): " + names;
    }
    return d;
  }
  if (method != FillMethod::Ensemble && method != FillMethod::Auto) return {};
  const std::string summary = r.picked ? pick_summary(r) : weight_summary(r);
  if (r.used == "ensemble" || r.used == "auto") return " (" + summary + ")";
  if (!spec.use_models) return " (no model, as asked: " + summary + ")";
  return " (the clip's joints are not the model's, so no network: " + summary + ")";
}

// The names of `damaged`'s joints that are not in `only` (SkeletonError for a name it lacks).
std::vector<std::string> all_but(const Motion& damaged, const std::vector<std::string>& only) {
  std::vector<bool> keep(damaged.joints(), false);
  for (const auto& n : only) keep[damaged.skeleton.index(n)] = true;
  std::vector<std::string> out;
  for (std::size_t j = 0; j < damaged.joints(); ++j)
    if (!keep[j]) out.push_back(damaged.skeleton.name(j));
  return out;
}

void print_open(const Motion& damaged, const std::vector<GapOutcome>& outcomes) {
  std::size_t open = 0, shown = 0;
  for (const auto& o : outcomes) open += o.filled ? 0 : 1;
  if (open == 0) return;
  fmt::print("left open: {} gap{}\n", open, open == 1 ? "" : "s");
  for (const auto& o : outcomes) {
    if (o.filled || ++shown > 10) continue;
    fmt::print("  {} frames {}-{} ({:.2f} s): {}\n", damaged.skeleton.name(o.gap.joint), o.gap.first,
               o.gap.first + o.gap.length - 1, static_cast<double>(o.gap.length) / damaged.fps, to_string(o.reason));
  }
  if (open > 10) fmt::print("  ... and {} more (see --report)\n", open - 10);
}

}  // namespace

// The command's inputs; recovery options are bound straight to the library's MethodSpec, so
// their defaults are the library's.
struct RecoverArgs {
  std::string in, out, method = to_string(MethodSpec{}.method), joint_map, asf, report, mask_out, up;
  double fps = 0.0, max_gap = 0.0;
  std::vector<std::string> only, exclude;
  bool fill_unseen = false;
  MethodSpec spec;
};

// a.spec with --method and --up parsed (an ArgumentError naming the flag for a bad value).
MethodSpec parsed_spec(const RecoverArgs& a) {
  MethodSpec spec = a.spec;
  try {
    spec.method = parse_fill_method(a.method);
  } catch (const ArgumentError& e) {
    throw ArgumentError(std::string("--method: ") + e.what());
  }
  try {
    if (!a.up.empty()) spec.up = parse_up_axis(a.up);
  } catch (const ArgumentError& e) {
    throw ArgumentError(std::string("--up: ") + e.what());
  }
  return spec;
}

void run_recover(const RecoverArgs& a, const CLI::Option* fps_option, const CLI::Option* max_gap_option) {
  // A given --fps that is not a frame rate is an error, not "absent" (0, -30 and nan were ignored).
  if (fps_option->count() > 0 && !(a.fps > 0 && std::isfinite(a.fps))) {
    throw ArgumentError("--fps must be a positive number, got " + fps_option->results().front(), a.in);
  }
  MethodSpec spec = parsed_spec(a);
  ban::io::LoadOptions load;
  load.asf = a.asf;
  Motion damaged = io::read_motion(a.in, load);
  if (fps_option->count() > 0) damaged.fps = a.fps;
  if (!(damaged.fps > 0)) throw ArgumentError("no frame rate: pass --fps or add a '# fps=' comment", a.in);
  if (damaged.frames() == 0) throw DataError("the clip has no frames", a.in);
  const std::size_t total = damaged.frames() * damaged.joints();
  if (damaged.observed_count() == 0) throw DataError("every cell is missing: nothing to recover from", a.in);
  if (!a.joint_map.empty()) spec.recover.joint_map = read_joint_map(a.joint_map);
  if (!a.report.empty()) check_gap_report_path(a.report);
  MethodFill r = fill_with(damaged, spec);
  std::vector<GapOutcome> outcomes = leave_unfillable_open(damaged, r.motion, r.knows, a.fill_unseen);
  if (max_gap_option->count() > 0) outcomes = both_filled(outcomes, leave_long_gaps_open(damaged, r.motion, a.max_gap));
  if (!a.only.empty()) outcomes = both_filled(outcomes, leave_joints_open(damaged, r.motion, all_but(damaged, a.only)));
  if (!a.exclude.empty()) outcomes = both_filled(outcomes, leave_joints_open(damaged, r.motion, a.exclude));
  r.motion.source = damaged.source;   // a C3D source is rewritten (header, analog data, observed samples kept)
  io::write_motion(r.motion, a.out);  // by the extension of `out`: .csv, .trc or .c3d
  const std::size_t filled = r.motion.observed_count() - damaged.observed_count();  // missing, unless left open
  fmt::print("{}: filled {} of {} joint samples with {}{}; wrote {}\n", a.in, filled, total, r.used, detail(r, spec),
             a.out);
  if (!r.model.empty()) fmt::print("model: {}\n", r.model);
  if (!r.mapping.empty()) fmt::print("joints: {}\n", r.mapping);
  if (!r.up.empty()) fmt::print("up axis: {}\n", r.up);
  print_open(damaged, outcomes);
  if (!a.report.empty()) {
    write_gap_report(gap_report(damaged, r, outcomes), damaged, a.report);
    fmt::print("wrote the gap report {}\n", a.report);
  }
  if (!a.mask_out.empty()) {
    write_fill_mask(damaged, r.motion, a.mask_out);
    fmt::print("wrote the filled-sample mask {}\n", a.mask_out);
  }
}

void add_recover_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("recover",
                                 "Fill the missing cells of a clip (AMC, BVH, CSV, C3D or TRC) and write CSV, TRC or "
                                 "C3D (by the output extension)");
  auto a = std::make_shared<RecoverArgs>();
  cmd->add_option("DAMAGED", a->in, "clip with missing cells (CSV: empty or nan cells)")->required();
  cmd->add_option("-o,--output", a->out, "CSV, TRC or C3D to write (atomically; nothing is written on error)")
      ->required();
  cmd->add_option("--model", a->spec.recover.model_path, "model file (default: the shipped ban-cmu31.pt)");
  auto* fps_option =
      cmd->add_option("--fps", a->fps, "frame rate (default: the file's '# fps=' comment; required if absent)");
  cmd->add_option("--method", a->method,
                  "gap filler: " + fill_method_list() +
                      "; ensemble (the default) is BAN, LSTM, SR-L1, the marker fills and interpolation weighted "
                      "per gap by probe gaps of the same clip; auto gives each gap the one of them with the lowest "
                      "error on its probes")
      ->capture_default_str();
  cmd->add_option(
         "--blend-seconds", a->spec.recover.boundary_blend_seconds,
         "near a gap's edge blend in the spline: its weight is exp(-d/S) at d s from the edge (0 = the network alone)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 60.0));
  cmd->add_option("--joint-map", a->joint_map, "file of 'clip_joint model_joint' lines to rename joints");
  cmd->add_flag("--allow-unmatched-joints", a->spec.recover.allow_unmatched_joints,
                "interpolate clip joints the model does not know instead of failing");
  cmd->add_flag_callback(
      "--no-model", [a] { a->spec.use_models = false; },
      "use no installed model: ensemble and auto fill with their classical members only (LibTorch is not "
      "loaded), sr-l1 over the clip's own frames");
  cmd->add_option("--asf", a->asf, "ASF skeleton when DAMAGED is an AMC file");
  cmd->add_option("--up", a->up,
                  "the clip's up axis (+x, -x, +y, -y, +z, -z); default: as the file states it (C3D POINT:Y_SCREEN, "
                  "CSV '# up='), else +y for a known skeleton, else detected");
  auto* max_gap_option =
      cmd->add_option("--max-gap", a->max_gap, "leave gaps longer than this many seconds missing (and list them)")
          ->check(CLI::PositiveNumber);
  auto* only_option =
      cmd->add_option("--only", a->only, "fill only the gaps of these joints or markers (the others stay missing)");
  cmd->add_option("--exclude", a->exclude, "leave the gaps of these joints or markers missing")->excludes(only_option);
  cmd->add_flag("--fill-unseen", a->fill_unseen,
                "also fill joints or markers the clip never observes where no model knows them (left missing by "
                "default: a classical fill can only put them at an observed neighbour or the joints' mean)");
  cmd->add_option("--report", a->report,
                  "write one row per gap (joint, first frame, length, method, expected error) as .json or .csv");
  cmd->add_option("--mask-out", a->mask_out, "write a CSV of frame x joint flags: 1 where a sample was filled");
  cmd->callback([a, fps_option, max_gap_option] { run_recover(*a, fps_option, max_gap_option); });
}

}  // namespace ban::cli
