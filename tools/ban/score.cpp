// `ban score TRUTH RECOVERED --mask DAMAGED [--skeleton FILE.asf|FILE.bvh] [--json]`: recovery
// errors over the cells that DAMAGED lacks and TRUTH has (ban/metrics.hpp), in TRUTH's units.
#include <fmt/core.h>

#include <memory>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "ban/cmu_skeleton.hpp"
#include "ban/error.hpp"
#include "ban/io/asf_amc.hpp"
#include "ban/io/bvh.hpp"
#include "ban/io/csv.hpp"
#include "ban/io/manifest.hpp"
#include "ban/metrics.hpp"
#include "commands.hpp"

namespace ban::cli {

namespace {

const std::string& csv_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".csv") throw ArgumentError("score reads CSV files (convert others with `ban convert`): '" + path + "'");
  return path;
}

Motion read_as(const std::string& path, const Skeleton& skeleton, const Motion* truth) {
  Motion m = io::read_csv(csv_path(path), &skeleton);
  if (truth && m.unit != truth->unit) m = convert_units(m, truth->unit);
  return m;
}

std::string number(double v) { return std::isnan(v) ? std::string("n/a") : fmt::format("{:.6g}", v); }

}  // namespace

// The command's inputs (held by the command, not in statics).
struct ScoreArgs {
  std::string truth_file, recovered_file, mask_file, skeleton_file;
  bool json = false;
};

void add_score_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("score", "Score a recovered clip against the truth over the cells the damaged clip lacks");
  auto a = std::make_shared<ScoreArgs>();
  cmd->add_option("TRUTH", a->truth_file, "complete clip (CSV)")->required();
  cmd->add_option("RECOVERED", a->recovered_file, "recovered clip (CSV)")->required();
  cmd->add_option("--mask", a->mask_file, "the damaged clip given to the recoverer (CSV); its empty cells are scored")
      ->required();
  cmd->add_option("--skeleton", a->skeleton_file,
                  "ASF or BVH file giving the bones (default: the CMU hierarchy for CMU joint names)");
  cmd->add_flag("--json", a->json, "print one JSON object instead of text");
  cmd->callback([a] {
    const Motion plain = io::read_csv(csv_path(a->truth_file));  // any joint names
    const Skeleton skeleton = skeleton_for_csv(a->skeleton_file, plain);
    const Motion truth = read_as(a->truth_file, skeleton, nullptr);
    const Motion recovered = read_as(a->recovered_file, skeleton, &truth);
    const Motion damaged = read_as(a->mask_file, skeleton, &truth);
    const Scores s = score(truth, recovered, damaged);
    if (s.entries == 0) {
      throw DataError("nothing to score: '" + a->mask_file + "' has no missing cell where '" + a->truth_file +
                      "' is observed");
    }
    const std::string unit = truth.unit == Unit::File ? std::string("file units") : to_string(truth.unit);
    if (a->json) {
      nlohmann::json j;
      auto put = [&](const char* key, double v) { j[key] = std::isnan(v) ? nlohmann::json() : nlohmann::json(v); };
      put("rmse", s.rmse);
      put("mean_position_error", s.mean_position_error);
      put("bone_length_error", s.bone_length_error);
      put("bone_error", s.bone_error);
      j["entries"] = s.entries;
      j["frames"] = s.frames;
      j["units"] = to_string(truth.unit);
      fmt::print("{}\n", j.dump());
      return;
    }
    fmt::print("scored:              {} missing joint samples in {} frames\n", s.entries, s.frames);
    fmt::print("rmse:                {} {} (per coordinate)\n", number(s.rmse), unit);
    fmt::print("mean position error: {} {} (per joint, Euclidean)\n", number(s.mean_position_error), unit);
    if (skeleton.bones().empty()) {
      fmt::print("bone-length error:   n/a (no bones: pass --skeleton FILE.asf|FILE.bvh)\n");
    } else {
      fmt::print("bone-length error:   {} {} (|sum of bone lengths| per frame)\n", number(s.bone_length_error), unit);
      fmt::print("per-bone error:      {} {} (bones touching a missing joint)\n", number(s.bone_error), unit);
    }
  });
}

}  // namespace ban::cli
