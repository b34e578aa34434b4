#include "ban/cmu_skeleton.hpp"

#include <map>

#include "ban/error.hpp"

namespace ban {

namespace {
// (joint, parent) in ASF order; a bone's joint is its end point.
const std::pair<const char*, const char*> kCmu[] = {
    {"root", nullptr},          {"lhipjoint", "root"},     {"lfemur", "lhipjoint"},   {"ltibia", "lfemur"},
    {"lfoot", "ltibia"},        {"ltoes", "lfoot"},        {"rhipjoint", "root"},     {"rfemur", "rhipjoint"},
    {"rtibia", "rfemur"},       {"rfoot", "rtibia"},       {"rtoes", "rfoot"},        {"lowerback", "root"},
    {"upperback", "lowerback"}, {"thorax", "upperback"},   {"lowerneck", "thorax"},   {"upperneck", "lowerneck"},
    {"head", "upperneck"},      {"lclavicle", "thorax"},   {"lhumerus", "lclavicle"}, {"lradius", "lhumerus"},
    {"lwrist", "lradius"},      {"lhand", "lwrist"},       {"lfingers", "lhand"},     {"lthumb", "lwrist"},
    {"rclavicle", "thorax"},    {"rhumerus", "rclavicle"}, {"rradius", "rhumerus"},   {"rwrist", "rradius"},
    {"rhand", "rwrist"},        {"rfingers", "rhand"},     {"rthumb", "rwrist"},
};

const std::map<std::string, std::string>& parents() {
  static const std::map<std::string, std::string> map = [] {
    std::map<std::string, std::string> m;
    for (const auto& [joint, parent] : kCmu) m[joint] = parent ? parent : "";
    return m;
  }();
  return map;
}
}  // namespace

Skeleton cmu_skeleton_for(const std::vector<std::string>& names) {
  std::map<std::string, int> index;
  std::vector<int> ps;
  for (const std::string& name : names) {
    const auto it = parents().find(name);
    if (it == parents().end()) throw SkeletonError("'" + name + "' is not a CMU joint name");
    int parent = -1;
    if (!it->second.empty()) {
      const auto p = index.find(it->second);
      if (p == index.end()) {
        throw SkeletonError("CMU joint '" + name + "' needs its parent '" + it->second + "' listed before it");
      }
      parent = p->second;
    }
    index[name] = static_cast<int>(ps.size());
    ps.push_back(parent);
  }
  return Skeleton(names, ps);
}

const Skeleton& cmu_skeleton() {
  static const Skeleton skeleton = [] {
    std::vector<std::string> names;
    for (const auto& entry : kCmu) names.emplace_back(entry.first);
    return cmu_skeleton_for(names);
  }();
  return skeleton;
}

}  // namespace ban
