#include "ban/fill/gap_report.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "ban/error.hpp"
#include "ban/util/atomic_file.hpp"
#include "../io/text.hpp"

namespace ban {

namespace {

std::string extension(const std::string& path) {
  return io::detail::lower(std::filesystem::path(path).extension().string());
}

// The ensemble's report for a gap, by (joint, first frame).
std::map<std::pair<std::size_t, std::size_t>, const EnsembleGap*> ensemble_gaps(const MethodFill& fill) {
  std::map<std::pair<std::size_t, std::size_t>, const EnsembleGap*> out;
  for (const EnsembleGap& g : fill.gaps) out[{g.joint, g.first}] = &g;
  return out;
}

void describe_weights(const EnsembleGap& g, const std::vector<std::string>& names, GapReportRow& row) {
  for (std::size_t k = 0; k < g.weights.size() && k < names.size(); ++k)
    row.weights.emplace_back(names[k], g.weights[k]);
  row.expected_rmse = g.expected();
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::string weights_text(const GapReportRow& row) {
  std::string s;
  for (std::size_t k = 0; k < row.weights.size(); ++k)
    s += fmt::format("{}{} {:.2f}", k ? ", " : "", row.weights[k].first, row.weights[k].second);
  return s;
}

std::vector<GapReportRow> gap_report(const Motion& damaged, const MethodFill& fill,
                                     const std::vector<GapOutcome>& outcomes) {
  const std::vector<Gap> gaps = find_gaps(damaged);
  if (!outcomes.empty() && outcomes.size() != gaps.size())
    throw ArgumentError("gap report: outcomes do not match the clip's gaps");
  const auto by_gap = ensemble_gaps(fill);
  std::vector<GapReportRow> rows;
  for (std::size_t i = 0; i < gaps.size(); ++i) {
    const Gap& g = gaps[i];
    GapReportRow row;
    row.joint = damaged.skeleton.name(g.joint);
    row.joint_index = g.joint;
    row.first = g.first;
    row.length = g.length;
    row.seconds = damaged.fps > 0.0 ? static_cast<double>(g.length) / damaged.fps : std::nan("");
    row.filled = outcomes.empty() || outcomes[i].filled;
    if (!row.filled) row.reason = outcomes[i].reason;
    const bool rest = std::find(fill.rest_joints.begin(), fill.rest_joints.end(), g.joint) != fill.rest_joints.end();
    if (row.filled && rest) {
      row.method = fill.rest_method;  // a joint at no model point of a mapped clip
    } else if (row.filled) {
      row.method = fill.used;
      auto it = by_gap.find({g.joint, g.first});
      if (it != by_gap.end() && it->second->frames != g.length) it = by_gap.end();  // not this gap's report
      if (it != by_gap.end() && it->second->source == "static") {
        row.method += ": static joint (linear)";
        row.expected_rmse = it->second->static_rms;
      } else if (it != by_gap.end()) {
        describe_weights(*it->second, fill.member_names, row);
        const std::size_t k = it->second->top_member();  // under auto, the member that filled it
        if (fill.picked && k < fill.member_names.size()) row.method += ": " + fill.member_names[k];
      }
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

void check_gap_report_path(const std::string& path) {
  const std::string ext = extension(path);
  if (ext != ".json" && ext != ".csv") throw ArgumentError("a gap report is .json or .csv, not '" + ext + "'", path);
}

void write_gap_report(const std::vector<GapReportRow>& rows, const Motion& damaged, const std::string& path) {
  check_gap_report_path(path);
  const std::string ext = extension(path);
  std::string text;
  if (ext == ".json") {
    nlohmann::json gaps = nlohmann::json::array();
    for (const GapReportRow& r : rows) {
      nlohmann::json j{{"joint", r.joint},     {"first_frame", r.first}, {"frames", r.length},
                       {"seconds", r.seconds}, {"filled", r.filled},     {"method", r.method}};
      j["expected_rmse"] = std::isfinite(r.expected_rmse) ? nlohmann::json(r.expected_rmse) : nlohmann::json();
      if (!r.weights.empty()) j["weights"] = weights_text(r);
      if (!r.filled) j["why_open"] = to_string(r.reason);
      gaps.push_back(std::move(j));
    }
    const nlohmann::json doc{{"clip", damaged.source},
                             {"fps", damaged.fps},
                             {"units", to_string(damaged.unit)},
                             {"frames", damaged.frames()},
                             {"gaps", gaps}};
    text = doc.dump(2) + "\n";
  } else {
    text = "joint,first_frame,frames,seconds,filled,method,expected_rmse,weights,why_open\n";
    for (const GapReportRow& r : rows) {
      text +=
          fmt::format("{},{},{},{},{},{},{},{},{}\n", csv_cell(r.joint), r.first, r.length, r.seconds, r.filled ? 1 : 0,
                      csv_cell(r.method), std::isfinite(r.expected_rmse) ? fmt::format("{}", r.expected_rmse) : "",
                      csv_cell(weights_text(r)), csv_cell(to_string(r.reason)));
    }
  }
  write_file_atomic(path, text);
}

void write_fill_mask(const Motion& damaged, const Motion& out, const std::string& path) {
  if (damaged.frames() != out.frames() || damaged.joints() != out.joints()) {
    throw DataError("fill mask: the filled clip's shape differs from the damaged clip's", path);
  }
  std::string text = "frame";
  for (const auto& n : damaged.skeleton.names()) text += "," + csv_cell(n);
  text += "\n";
  const std::size_t J = damaged.joints();
  for (std::size_t f = 0; f < damaged.frames(); ++f) {
    text += std::to_string(f);
    for (std::size_t j = 0; j < J; ++j) text += (!damaged.is_observed(f, j) && out.is_observed(f, j)) ? ",1" : ",0";
    text += "\n";
  }
  write_file_atomic(path, text);
}

}  // namespace ban
