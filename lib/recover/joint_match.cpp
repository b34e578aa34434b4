#include "ban/recover/joint_match.hpp"

#include "ban/error.hpp"

namespace ban {

namespace {

std::string joined(const std::vector<std::string>& items) {
  std::string list;
  for (const auto& item : items) list += (list.empty() ? "" : ", ") + item;
  return list;
}

}  // namespace

JointMatch match_joints(const Skeleton& clip, const Skeleton& model, const std::map<std::string, std::string>& rename,
                        const std::string& source) {
  JointMatch m;
  m.model_of.assign(clip.size(), -1);
  m.clip_of.assign(model.size(), -1);
  for (std::size_t j = 0; j < clip.size(); ++j) {
    std::string n = clip.name(j);
    if (auto it = rename.find(n); it != rename.end()) n = it->second;
    if (auto k = model.find(n)) {
      if (m.clip_of[*k] >= 0) throw SkeletonError("two clip joints map to model joint '" + n + "'", source);
      m.model_of[j] = static_cast<int>(*k);
      m.clip_of[*k] = static_cast<int>(j);
    } else {
      m.unknown.push_back(clip.name(j));
    }
  }
  for (std::size_t k = 0; k < model.size(); ++k)
    if (m.clip_of[k] < 0) m.absent.push_back(model.name(k));
  return m;
}

std::string mismatch_message(const JointMatch& match) {
  std::string what = "the clip's joints do not match the model's";
  if (!match.unknown.empty()) what += "; unknown to the model: " + joined(match.unknown);
  if (!match.absent.empty()) what += "; missing from the clip: " + joined(match.absent);
  return what + " (rename with a joint map, or allow unmatched joints to interpolate them)";
}

}  // namespace ban
