#include "ban/skeleton.hpp"

#include <optional>
#include <unordered_set>

#include "ban/error.hpp"
#include "io/text.hpp"

namespace ban {

Skeleton::Skeleton(std::vector<std::string> names, std::vector<int> parents)
    : names_(std::move(names)), parents_(std::move(parents)) {
  if (names_.size() != parents_.size()) {
    throw ArgumentError("skeleton has " + std::to_string(names_.size()) + " names but " +
                        std::to_string(parents_.size()) + " parents");
  }
  std::unordered_set<std::string> seen;
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i].empty()) throw ArgumentError("skeleton joint " + std::to_string(i) + " has no name");
    if (!seen.insert(names_[i]).second) throw ArgumentError("duplicate joint name '" + names_[i] + "'");
    const int p = parents_[i];
    if (p < -1 || p >= static_cast<int>(i)) {
      throw ArgumentError("joint '" + names_[i] + "' has parent index " + std::to_string(p) +
                          "; parents must come before their children");
    }
    if (p >= 0) bones_.emplace_back(p, static_cast<int>(i));
  }
}

std::optional<std::size_t> Skeleton::find(std::string_view name) const {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return i;
  }
  return std::nullopt;
}

std::size_t Skeleton::index(std::string_view name) const {
  if (auto i = find(name)) return *i;
  throw SkeletonError("unknown joint '" + std::string(name) + "'");
}

namespace {

bool starts_with(const std::string& s, const std::string& p) { return s.compare(0, p.size(), p) == 0; }
bool ends_with(const std::string& s, const std::string& p) {
  return s.size() >= p.size() && s.compare(s.size() - p.size(), p.size(), p) == 0;
}

// `base` with one side marker swapped, most specific first; "" when it has none.
std::vector<std::string> side_swaps(const std::string& base) {
  static const std::pair<const char*, const char*> prefixes[] = {
      {"Left", "Right"}, {"Right", "Left"}, {"left_", "right_"}, {"right_", "left_"},
      {"l", "r"},        {"r", "l"},        {"L", "R"},          {"R", "L"}};
  static const std::pair<const char*, const char*> suffixes[] = {
      {"_L", "_R"}, {"_R", "_L"}, {"_l", "_r"}, {"_r", "_l"}};
  std::vector<std::string> out;
  for (const auto& [from, to] : prefixes) {
    if (base.size() > std::char_traits<char>::length(from) && starts_with(base, from)) {
      out.push_back(to + base.substr(std::char_traits<char>::length(from)));
    }
  }
  for (const auto& [from, to] : suffixes) {
    const std::size_t n = std::char_traits<char>::length(from);
    if (base.size() > n && ends_with(base, from)) out.push_back(base.substr(0, base.size() - n) + to);
  }
  return out;
}

// The joint named `name`, else the one named so but for letter case (marker sets mix them:
// OpenCap's "r_knee" and "L_knee").
std::optional<std::size_t> find_side(const Skeleton& skeleton, const std::string& name) {
  if (auto exact = skeleton.find(name)) return exact;
  for (std::size_t j = 0; j < skeleton.size(); ++j) {
    if (io::detail::iequals(skeleton.name(j), name)) return j;
  }
  return std::nullopt;
}

}  // namespace

std::vector<std::size_t> mirror_joints(const Skeleton& skeleton) {
  std::vector<std::size_t> out(skeleton.size());
  for (std::size_t j = 0; j < skeleton.size(); ++j) {
    out[j] = j;
    const std::string& name = skeleton.name(j);
    const std::size_t colon = name.rfind(':');
    const std::string prefix = colon == std::string::npos ? "" : name.substr(0, colon + 1);
    for (const std::string& swapped : side_swaps(name.substr(prefix.size()))) {
      if (const auto partner = find_side(skeleton, prefix + swapped); partner && *partner != j) {
        out[j] = *partner;
        break;
      }
    }
  }
  // Only mutual pairs count, so the map is an involution.
  for (std::size_t j = 0; j < out.size(); ++j) {
    if (out[out[j]] != j) out[j] = j;
  }
  return out;
}

}  // namespace ban
