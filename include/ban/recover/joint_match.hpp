// Joint matching: which joint of a clip is which joint of a model, by name (after an optional
// rename map). Torch-free.
#pragma once

#include "ban/export.hpp"

#include <map>
#include <string>
#include <vector>

#include "ban/skeleton.hpp"

namespace ban {

struct BAN_API JointMatch {
  std::vector<int> model_of;         // clip joint -> model joint, -1 = unknown to the model
  std::vector<int> clip_of;          // model joint -> clip joint, -1 = absent from the clip
  std::vector<std::string> unknown;  // clip joints the model does not know (clip names)
  std::vector<std::string> absent;   // model joints the clip lacks (model names)
  bool exact() const { return unknown.empty() && absent.empty(); }
};

// Matches `clip` joints to `model` joints by name, renaming clip joints through `rename` first
// (clip name -> model name). SkeletonError (naming `source`) when two clip joints land on one
// model joint.
BAN_API JointMatch match_joints(const Skeleton& clip, const Skeleton& model,
                                const std::map<std::string, std::string>& rename, const std::string& source = {});

// The SkeletonError message for a match that is not exact: what is unknown, what is absent and
// what to do about it.
BAN_API std::string mismatch_message(const JointMatch& match);

}  // namespace ban
