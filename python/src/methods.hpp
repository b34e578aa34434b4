// The gap-filling methods `ban recover --method` offers, through the library's ban::fill_with
// (ban/fill/method.hpp), with the ensemble's report as (member, weight) pairs. Pure C++ (no
// Python calls): it runs with the GIL released.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "ban/motion.hpp"

namespace banpy {

struct MethodOptions {
  std::string method = "ensemble";               // one of method_names()
  std::string model;                             // ban / lstm / fcnn: model file; empty = the shipped one
  std::map<std::string, std::string> joint_map;  // renames the clip's joints (every method)
  bool allow_unmatched_joints = false;           // ban / lstm / fcnn only
  double blend_seconds = -1.0;                   // < 0: RecoverOptions' default
  std::string up;                                // "+z", "y", ...; empty = as the clip states it (MethodSpec::up)
};

// How the ensemble weighted one gap: its members' names and weights.
struct GapWeights {
  std::size_t joint = 0, first = 0, frames = 0;
  std::vector<std::pair<std::string, double>> weights;  // empty for a static joint's gap
  bool static_joint = false;  // interpolated as a joint that never moves (EnsembleGap::source "static")
};

struct MethodFill {
  ban::Motion motion;                    // every sample filled
  std::string used;                      // the method as `ban recover` reports it
  std::vector<GapWeights> weights;       // ensemble only (the clip's joints at a model point)
  std::string mapping;                   // ban::MethodFill::mapping: the naming convention, or why not
  std::vector<std::size_t> rest_joints;  // ban::MethodFill::rest_joints: filled by rest_method
  std::string rest_method;
};

// The method names, in the CLI's order.
const std::vector<std::string>& method_names();

// Fills every gap of `damaged` (a valid Motion with at least one observed sample) with
// options.method. ArgumentError for an unknown method or an option the method does not take;
// whatever the fillers throw (IoError / CheckpointError for model files, SkeletonError, ...).
MethodFill fill_with(const ban::Motion& damaged, const MethodOptions& options);

}  // namespace banpy
