// The CMU mocap database's 31-joint skeleton as libban's ASF reader builds it: "root" plus one
// joint per ASF bone (the bone's end point), in ASF order, with the CMU hierarchy. Used where a
// file carries no hierarchy (CSV) but uses the CMU joint names.
#pragma once

#include "ban/export.hpp"

#include "ban/skeleton.hpp"

namespace ban {

BAN_API const Skeleton& cmu_skeleton();

// A skeleton with `names` in the given order and the CMU parents, when every name is a CMU
// joint and every joint's CMU parent chain is present (a subset of CMU joints whose parents
// come first). Throws SkeletonError naming the first joint that is not a CMU joint.
BAN_API Skeleton cmu_skeleton_for(const std::vector<std::string>& names);

}  // namespace ban
