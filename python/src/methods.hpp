// The gap-filling methods `ban recover --method` offers, through the library's ban::fill_with
// (ban/fill/method.hpp), options by name as Python passes them. Pure C++ (no Python calls): it
// runs with the GIL released.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "ban/fill/method.hpp"
#include "ban/motion.hpp"

namespace banpy {

struct MethodOptions {
  std::string method = "ensemble";               // one of method_names()
  std::string model;                             // ban / lstm / fcnn: model file; empty = the shipped one
  std::map<std::string, std::string> joint_map;  // renames the clip's joints (every method)
  bool allow_unmatched_joints = false;           // ban / lstm / fcnn only
  double blend_seconds = -1.0;                   // < 0: RecoverOptions' default
  std::string up;                                // "+z", "y", ...; empty = as the clip states it (MethodSpec::up)
  bool use_models = true;                        // false: no installed model (MethodSpec::use_models)
};

// The method names, in the CLI's order.
const std::vector<std::string>& method_names();

// Fills every gap of `damaged` (a valid Motion with at least one observed sample) with
// options.method. ArgumentError for an unknown method or an option the method does not take;
// whatever the fillers throw (IoError / CheckpointError for model files, SkeletonError, ...).
ban::MethodFill fill_with(const ban::Motion& damaged, const MethodOptions& options);

}  // namespace banpy
