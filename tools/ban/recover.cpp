// `ban recover DAMAGED.csv -o RECOVERED.csv [--model MODEL.pt] [--fps N]
//              [--method ensemble|ban|lstm|fcnn|sr-l1|lrmc|pca|spline|linear] [--joint-map FILE]
//              [--allow-unmatched-joints]`
#include <fmt/core.h>

#include <cmath>
#include <memory>

#include "ban/cmu_skeleton.hpp"
#include "ban/error.hpp"
#include "ban/fill/default_fill.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/fill/lrmc.hpp"
#include "ban/fill/pca.hpp"
#include "ban/fill/sr_l1.hpp"
#include "ban/io/manifest.hpp"
#include "ban/io/csv.hpp"
#include "ban/recover.hpp"
#include "commands.hpp"

namespace ban::cli {

namespace {

const char* const kMethods = "ensemble, ban, lstm, fcnn, sr-l1, lrmc, pca, spline or linear";

bool known_method(const std::string& m) {
  for (const char* k : {"ensemble", "ban", "lstm", "fcnn", "sr-l1", "lrmc", "pca", "spline", "linear"})
    if (m == k) return true;
  return false;
}

// The clip with its joints renamed by the map (the model's names), same parents.
Motion renamed(const Motion& m, const std::map<std::string, std::string>& map) {
  if (map.empty()) return m;
  std::vector<std::string> names = m.skeleton.names();
  for (auto& n : names)
    if (auto it = map.find(n); it != map.end()) n = it->second;
  Motion out = m;
  out.skeleton = Skeleton(names, m.skeleton.parents());
  return out;
}

// Mean weight of each member over the gaps, as "ban 0.31, sr-l1 0.52, ...".
std::string weight_summary(const EnsembleFiller& filler, const std::vector<EnsembleGap>& gaps) {
  std::vector<double> mean(filler.members().size(), 0.0);
  std::size_t probed = 0;
  for (const auto& g : gaps) {
    for (std::size_t k = 0; k < mean.size(); ++k) mean[k] += g.weights[k] / static_cast<double>(gaps.size());
    probed += g.source == "probes";
  }
  std::string s;
  for (std::size_t k = 0; k < mean.size(); ++k) s += fmt::format("{}{} {:.2f}", k ? ", " : "", filler.members()[k].name, mean[k]);
  return fmt::format("{} gaps, {} weighted by their own probes; mean weights: {}", gaps.size(), probed, s);
}

struct Filled {
  Motion motion;
  std::string used;    // the method's name as reported
  std::string detail;  // " (...)" for the report line, or empty
};

Filled fill_network(const std::string& method, const Motion& damaged, RecoverOptions options) {
  if (method != "ban" && options.model_path.empty()) {
    options.model_path = Recoverer::shipped_model_path("baselines/" + method + "-cmu31.pt");
  }
  const Recoverer recoverer(options);
  Recovery r = recoverer.recover(damaged);
  std::string detail = fmt::format(" ({} windows, {:.2f} s, {:.0f} frames/s)", r.stats.windows, r.stats.seconds,
                                   static_cast<double>(r.stats.frames) / std::max(r.stats.seconds, 1e-9));
  if (!r.stats.interpolated_joints.empty()) {
    std::string names;
    for (const auto& n : r.stats.interpolated_joints) names += (names.empty() ? "" : ", ") + n;
    detail += "; interpolated (unknown to the model): " + names;
  }
  return {std::move(r.motion), recoverer.name(), detail};  // name: the model file's architecture
}

Filled fill_default(const Motion& damaged, const RecoverOptions& options) {
  DefaultFillOptions o;
  o.ban = options;
  o.ban.joint_map.clear();  // the clip is renamed once, for every member
  const DefaultFiller filler(o);
  std::vector<EnsembleGap> gaps;
  const Motion named = renamed(damaged, options.joint_map);
  Filled out{filler.fill(named, &gaps), "ensemble", {}};
  out.motion.skeleton = damaged.skeleton;
  if (filler.fits_model(named)) {
    out.detail = " (" + weight_summary(filler.ensemble(), gaps) + ")";
  } else {
    out.used = "the classical ensemble";
    out.detail = " (the clip's joints are not the model's, so no network: " + weight_summary(filler.classical(), gaps) + ")";
  }
  return out;
}

// A clip without bones (CSV) under CMU names gets the CMU hierarchy, so SR-L1 can match its scale.
Motion with_bones(Motion m) {
  if (!m.skeleton.bones().empty()) return m;
  try {
    m.skeleton = cmu_skeleton_for(m.skeleton.names());
  } catch (const SkeletonError&) {
  }
  return m;
}

Filled fill_classical(const std::string& method, const Motion& damaged, const RecoverOptions& options) {
  Filled out{{}, method, {}};
  if (method == "sr-l1") {
    SrL1Options sr;
    sr.match_scale = true;
    out.motion = SrL1Filler::load_dictionary(Recoverer::shipped_model_path("sr-l1-cmu31.json"), sr)
                     .fill(with_bones(renamed(damaged, options.joint_map)));
    out.motion.skeleton = damaged.skeleton;
  } else if (method == "lrmc") {
    out.motion = LrmcFiller().fill(damaged);
  } else if (method == "pca") {
    out.motion = PcaFiller().fill(damaged);
  } else if (method == "linear") {
    out.motion = LinearFiller().fill(damaged);
  } else {
    out.motion = SplineFiller().fill(damaged);
  }
  return out;
}

}  // namespace

void add_recover_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("recover", "Fill the missing cells of a clip (CSV, BVH or AMC) and write a CSV");
  static std::string in, out, method = "ensemble", model, joint_map, asf;
  static double fps = 0.0;
  static double blend = RecoverOptions{}.boundary_blend_seconds;
  static bool allow_unmatched = false;
  cmd->add_option("DAMAGED", in, "clip with missing cells (CSV: empty or nan cells)")->required();
  cmd->add_option("-o,--output", out, "CSV to write (written atomically; nothing is written on error)")->required();
  cmd->add_option("--model", model, "model file (default: the shipped ban-cmu31.pt)");
  auto* fps_option = cmd->add_option("--fps", fps, "frame rate (default: the file's '# fps=' comment; required if absent)");
  cmd->add_option("--method", method,
                  "gap filler: ensemble (the default: BAN, LSTM, SR-L1 and interpolation weighted per gap by probe "
                  "gaps of the same clip), ban, lstm, fcnn, sr-l1, lrmc, pca, spline or linear")
      ->capture_default_str();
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
    if (!known_method(method)) throw ArgumentError("unknown --method '" + method + "' (use " + kMethods + ")");
    if (allow_unmatched && method == "ensemble") {
      throw ArgumentError("--allow-unmatched-joints works with the network methods only (ban, lstm, fcnn)");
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
    RecoverOptions options;
    options.model_path = model;
    options.allow_unmatched_joints = allow_unmatched;
    options.boundary_blend_seconds = blend;
    if (!joint_map.empty()) options.joint_map = read_joint_map(joint_map);
    Filled r = method == "ban" || method == "lstm" || method == "fcnn" ? fill_network(method, damaged, options)
               : method == "ensemble"                               ? fill_default(damaged, options)
                                                                    : fill_classical(method, damaged, options);
    Motion& filled = r.motion;
    const std::string& used = r.used;
    const std::string& detail = r.detail;
    filled.source = damaged.source;  // a C3D source is rewritten (header, analog data, observed samples kept)
    io::write_motion(filled, out);   // by the extension of `out`: .csv, .trc or .c3d
    fmt::print("{}: filled {} of {} joint samples with {}{}; wrote {}\n", in, missing, total, used, detail, out);
  });
}

}  // namespace ban::cli
