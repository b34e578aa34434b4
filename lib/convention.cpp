#include "ban/convention.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "ban/error.hpp"
#include "ban/recover.hpp"
#include "io/text.hpp"

namespace ban {

namespace {

namespace fs = std::filesystem;

constexpr double kRecognisedShare = 0.9;  // of a convention's joints, for recognition
constexpr double kBoneTolerance = 0.4;    // relative length error of an agreeing bone
constexpr double kAgreeingShare = 0.75;   // of the checked bones
constexpr std::size_t kMinBones = 8;

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, '\t')) out.push_back(cell);
  return out;
}

// Lines of a text file without line ends; '#' lines are returned too (the caller reads headers).
std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open file", path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

std::string header_value(const std::string& line, const std::string& key) {
  const std::string prefix = "# " + key + ":";
  if (line.rfind(prefix, 0) != 0) return {};
  std::string v = line.substr(prefix.size());
  v.erase(0, v.find_first_not_of(' '));
  return v;
}

struct BoneTable {
  std::map<std::string, std::pair<std::string, double>> share;  // end joint -> (parent, share)
  double total_metres = 0.0;
};

const BoneTable& cmu31_bones() {
  static std::once_flag once;
  static BoneTable table;
  std::call_once(once, [] {
    const std::string path = Recoverer::shipped_model_path("conventions/cmu31-bones.tsv");
    const std::vector<std::string> lines = read_lines(path);
    for (std::size_t n = 0; n < lines.size(); ++n) {
      const std::string& line = lines[n];
      if (const std::string t = header_value(line, "total_metres"); !t.empty())
        table.total_metres = std::atof(t.c_str());
      if (line.empty() || line[0] == '#') continue;
      const auto cells = split_tabs(line);
      char* end = nullptr;
      const double share = cells.size() == 3 ? std::strtod(cells[2].c_str(), &end) : 0.0;
      if (cells.size() != 3 || end == cells[2].c_str() || !(share > 0.0))
        throw ParseError("expected 'joint parent share'", path, n + 1);
      table.share[cells[0]] = {cells[1], share};
    }
    if (!(table.total_metres > 0.0)) throw ParseError("no '# total_metres:' line", path);
  });
  return table;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The median length of the segment between clip joints a and b over frames observing both.
double median_length(const Motion& clip, std::size_t a, std::size_t b) {
  std::vector<double> lengths;
  for (std::size_t f = 0; f < clip.frames(); ++f) {
    if (!clip.is_observed(f, a) || !clip.is_observed(f, b)) continue;
    double s = 0.0;
    for (int k = 0; k < 3; ++k) s += std::pow(clip.at(f, a, k) - clip.at(f, b, k), 2);
    lengths.push_back(std::sqrt(s));
  }
  return median(std::move(lengths));
}

BoneCheck check_bones(const Motion& clip, const Skeleton& model, const ModelMap& map) {
  const BoneTable& table = cmu31_bones();
  std::vector<std::pair<std::string, double>> measured;  // end joint, clip length / share
  std::vector<double> ratios;
  for (const auto& [parent, child] : model.bones()) {
    const auto p = static_cast<std::size_t>(parent), c = static_cast<std::size_t>(child);
    if (!map.same[p] || !map.same[c]) continue;
    auto it = table.share.find(model.name(c));
    if (it == table.share.end() || it->second.first != model.name(p)) continue;
    const double length =
        median_length(clip, static_cast<std::size_t>(map.source[c]), static_cast<std::size_t>(map.source[p]));
    if (!std::isfinite(length)) continue;
    measured.emplace_back(model.name(c), length / it->second.second);
    ratios.push_back(length / it->second.second);
  }
  BoneCheck check;
  check.checked = measured.size();
  const double total = median(ratios);  // the clip's sum of bones, in its units
  if (!(total > 0.0)) return check;
  check.metres_per_unit = table.total_metres / total;
  for (const auto& [joint, ratio] : measured) {
    if (std::abs(ratio / total - 1.0) > kBoneTolerance) check.disagreeing.push_back(joint);
  }
  return check;
}

std::string joined(const std::vector<std::string>& v, std::size_t at_most = 8) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < at_most; ++i) s += (i ? ", " : "") + v[i];
  if (v.size() > at_most) s += ", ... (" + std::to_string(v.size()) + " in all)";
  return s;
}

}  // namespace

std::string base_name(const std::string& joint) {
  const auto colon = joint.rfind(':');
  return colon == std::string::npos ? joint : joint.substr(colon + 1);
}

namespace {

// Whether `name` is the left one of the mirrored pair (name, partner).
bool left_side(const std::string& name, const std::string& partner) {
  const std::string a = io::detail::lower(base_name(name)), b = io::detail::lower(base_name(partner));
  if (a.empty() || b.empty()) return false;
  if (a[0] == 'l' && b[0] == 'r') return true;
  return a.size() > 1 && b.size() > 1 && a.compare(a.size() - 2, 2, "_l") == 0 && b.compare(b.size() - 2, 2, "_r") == 0;
}

}  // namespace

std::optional<std::pair<std::string, std::string>> mirrored_pair_named(const Skeleton& skeleton,
                                                                       const std::vector<std::size_t>& mirror,
                                                                       const std::vector<std::string>& keys) {
  if (mirror.size() != skeleton.size()) {
    throw ArgumentError("mirror has " + std::to_string(mirror.size()) + " joints, the skeleton " +
                        std::to_string(skeleton.size()));
  }
  for (const std::string& key : keys) {
    for (std::size_t j = 0; j < skeleton.size(); ++j) {
      if (mirror[j] == j || !left_side(skeleton.name(j), skeleton.name(mirror[j]))) continue;
      if (io::detail::lower(base_name(skeleton.name(j))).find(key) == std::string::npos) continue;
      return std::make_pair(skeleton.name(j), skeleton.name(mirror[j]));
    }
  }
  return std::nullopt;
}

NamingConvention read_convention(const std::string& path) {
  NamingConvention c;
  c.path = path;
  c.name = fs::path(path).stem().string();
  const std::vector<std::string> lines = read_lines(path);
  std::set<std::string> required;
  std::vector<std::string> order;  // the joints in file order, each once
  std::set<std::pair<std::string, std::string>> rows;
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const std::string& line = lines[n];
    if (const std::string v = header_value(line, "convention"); !v.empty()) c.name = v;
    if (const std::string v = header_value(line, "description"); !v.empty()) c.description = v;
    if (line.empty() || line[0] == '#') continue;
    const auto cells = split_tabs(line);
    if (cells.size() < 3 || cells.size() > 4 || cells[0].empty() || cells[1].empty())
      throw ParseError("expected 'joint<TAB>cmu31<TAB>same|near|-[<TAB>optional]'", path, n + 1);
    const bool is_optional = cells.size() == 4;
    if (is_optional && cells[3] != "optional")
      throw ParseError("fourth column must be 'optional' or absent, got '" + cells[3] + "'", path, n + 1);
    if (!is_optional) required.insert(cells[0]);
    if (std::find(order.begin(), order.end(), cells[0]) == order.end()) order.push_back(cells[0]);
    if (cells[1] == "-") {
      if (cells[2] != "-") throw ParseError("a joint with no CMU-31 point takes '-' in the third column", path, n + 1);
      continue;
    }
    if (cells[2] != "same" && cells[2] != "near")
      throw ParseError("third column must be 'same' or 'near', got '" + cells[2] + "'", path, n + 1);
    if (!rows.insert({cells[0], cells[1]}).second)
      throw ParseError("the row " + cells[0] + " -> " + cells[1] + " is given twice", path, n + 1);
    c.to_cmu31.push_back({cells[0], cells[1], cells[2] == "same"});
  }
  for (const std::string& j : order) (required.count(j) ? c.joints : c.optional).push_back(j);
  if (c.joints.empty()) throw ParseError("no joints", path);
  return c;
}

std::vector<std::string> convention_end_sites() {
  std::set<std::string> names;
  try {
    for (const NamingConvention& c : shipped_conventions())
      for (const std::string& j : c.optional)
        if (j.size() > 4 && j.compare(j.size() - 4, 4, "_end") == 0) names.insert(j);
  } catch (const IoError&) {
    return {};  // no conventions installed: no End Site is named
  }
  return {names.begin(), names.end()};
}

const std::vector<NamingConvention>& shipped_conventions() {
  static std::once_flag once;
  static std::vector<NamingConvention> all;
  std::call_once(once, [] {
    const fs::path dir = Recoverer::shipped_model_path("conventions");
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".tsv" && e.path().filename() != "cmu31-bones.tsv") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) all.push_back(read_convention(f.string()));
  });
  return all;
}

bool ConventionMatch::recognised() const {
  return convention && !found.empty() &&
         static_cast<double>(found.size()) >= kRecognisedShare * static_cast<double>(convention->joints.size());
}

std::vector<ConventionMatch> rank_conventions(const std::vector<std::string>& names) {
  std::set<std::string> clip;
  for (const auto& n : names) clip.insert(base_name(n));
  std::vector<ConventionMatch> out;
  for (const NamingConvention& c : shipped_conventions()) {
    ConventionMatch m;
    m.convention = &c;
    std::set<std::string> own(c.joints.begin(), c.joints.end());
    own.insert(c.optional.begin(), c.optional.end());
    for (const auto& j : c.joints) (clip.count(j) ? m.found : m.missing).push_back(j);
    for (const auto& n : names)
      if (!own.count(base_name(n))) m.extra.push_back(base_name(n));
    out.push_back(std::move(m));
  }
  std::stable_sort(out.begin(), out.end(), [](const ConventionMatch& a, const ConventionMatch& b) {
    const double sa = static_cast<double>(a.found.size()) / static_cast<double>(a.convention->joints.size());
    const double sb = static_cast<double>(b.found.size()) / static_cast<double>(b.convention->joints.size());
    if (sa != sb) return sa > sb;
    return a.extra.size() < b.extra.size();
  });
  return out;
}

std::string describe(const ConventionMatch& m) {
  if (!m.convention) return "no naming convention is shipped";
  const std::string counts =
      std::to_string(m.found.size()) + " of " + std::to_string(m.convention->joints.size()) + " joints";
  if (m.recognised()) return "recognised as " + m.convention->name + " (" + counts + ")";
  std::string s = "no known naming convention: the closest is " + m.convention->name + " (" + counts + ")";
  if (!m.missing.empty()) s += "; the clip lacks " + joined(m.missing);
  if (!m.extra.empty()) s += "; not in it: " + joined(m.extra);
  return s;
}

bool BoneCheck::passed() const {
  return checked >= kMinBones &&
         static_cast<double>(checked - disagreeing.size()) >= kAgreeingShare * static_cast<double>(checked);
}

std::string BoneCheck::summary() const {
  if (checked == 0 && disagreeing.empty()) return "no bone check (the same joint names)";
  std::string s = std::to_string(checked - disagreeing.size()) + " of " + std::to_string(checked) +
                  " bones agree with the CMU skeleton's lengths";
  if (!disagreeing.empty()) s += " (off by more than 40 %: " + joined(disagreeing) + ")";
  return s;
}

std::optional<ModelMap> map_by_names(const Skeleton& clip, const Skeleton& model) {
  if (clip.size() != model.size()) return std::nullopt;
  ModelMap map;
  map.recognised = "the model's joint names in another order";
  map.source.assign(model.size(), -1);
  map.same.assign(model.size(), true);
  for (std::size_t m = 0; m < model.size(); ++m) {
    const auto c = clip.find(model.name(m));
    if (!c) return std::nullopt;
    map.source[m] = static_cast<int>(*c);
  }
  return map;  // names are unique, so every clip joint is used once
}

std::optional<ModelMap> map_onto_model(const Motion& clip, const Skeleton& model, std::string* why) {
  auto fail = [&](const std::string& reason) {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (auto by_names = map_by_names(clip.skeleton, model)) return by_names;
  const std::vector<ConventionMatch> ranked = rank_conventions(clip.skeleton.names());
  if (ranked.empty() || !ranked.front().recognised())
    return fail(ranked.empty() ? "no naming convention is shipped" : describe(ranked.front()));
  const ConventionMatch& best = ranked.front();
  std::map<std::string, std::size_t> clip_index;
  for (std::size_t j = 0; j < clip.joints(); ++j) clip_index.emplace(base_name(clip.skeleton.name(j)), j);
  ModelMap map;
  map.convention = best.convention;
  map.source.assign(model.size(), -1);
  map.same.assign(model.size(), false);
  std::vector<bool> written(clip.joints(), false);
  for (const ConventionJoint& cj : best.convention->to_cmu31) {  // the first row the clip has wins
    const auto m = model.find(cj.cmu31);
    const auto c = clip_index.find(cj.joint);
    if (!m || c == clip_index.end() || map.source[*m] >= 0) continue;
    map.source[*m] = static_cast<int>(c->second);
    map.same[*m] = cj.same;
    if (cj.same) written[c->second] = true;
  }
  std::vector<std::string> without;
  for (std::size_t m = 0; m < model.size(); ++m)
    if (map.source[m] < 0) without.push_back(model.name(m));
  const std::string as = describe(best);
  map.recognised = as;
  if (!without.empty()) return fail(as + ", but it gives no point for the model's " + joined(without));
  for (std::size_t j = 0; j < clip.joints(); ++j)
    if (!written[j]) map.unmapped.push_back(clip.skeleton.name(j));
  map.bones = check_bones(clip, model, map);
  if (!map.bones.passed())
    return fail(as + ", but its positions do not fit the model's skeleton: " + map.bones.summary());
  return map;
}

Motion to_model_order(const Motion& clip, const Skeleton& model, const ModelMap& map) {
  const std::size_t F = clip.frames(), J = model.size();
  Motion out = Motion::make(model, F, clip.fps, false);
  out.unit = clip.unit;
  out.file_unit_metres = clip.file_unit_metres;
  if (clip.unit == Unit::File && !(clip.file_unit_metres > 0.0)) out.file_unit_metres = map.bones.metres_per_unit;
  out.source = clip.source;
  for (std::size_t f = 0; f < F; ++f) {
    for (std::size_t m = 0; m < J; ++m) {
      const auto c = static_cast<std::size_t>(map.source[m]);
      if (!clip.is_observed(f, c)) continue;
      out.observed[f * J + m] = 1;
      for (int a = 0; a < 3; ++a) out.at(f, m, a) = clip.at(f, c, a);
    }
  }
  return out;
}

Motion from_model_order(const Motion& clip, const Motion& filled, const ModelMap& map, Motion rest) {
  for (std::size_t m = 0; m < map.source.size(); ++m) {
    if (!map.same[m]) continue;
    const auto c = static_cast<std::size_t>(map.source[m]);
    for (std::size_t f = 0; f < clip.frames(); ++f) {
      if (clip.is_observed(f, c)) continue;
      for (int a = 0; a < 3; ++a) rest.at(f, c, a) = filled.at(f, m, a);
      rest.observed[f * clip.joints() + c] = 1;
    }
  }
  return rest;
}

}  // namespace ban
