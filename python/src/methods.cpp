#include "methods.hpp"

namespace banpy {

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (ban::FillMethod m : ban::fill_methods()) v.emplace_back(ban::to_string(m));
    return v;
  }();
  return names;
}

ban::MethodFill fill_with(const ban::Motion& damaged, const MethodOptions& options) {
  ban::MethodSpec spec;
  spec.method = ban::parse_fill_method(options.method);
  spec.recover.model_path = options.model;
  spec.recover.joint_map = options.joint_map;
  spec.recover.allow_unmatched_joints = options.allow_unmatched_joints;
  if (options.blend_seconds >= 0.0) spec.recover.boundary_blend_seconds = options.blend_seconds;
  if (!options.up.empty()) spec.up = ban::parse_up_axis(options.up);
  spec.use_models = options.use_models;
  return ban::fill_with(damaged, spec);
}

}  // namespace banpy
