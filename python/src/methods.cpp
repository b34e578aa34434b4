#include "methods.hpp"

#include "ban/fill/method.hpp"

namespace banpy {

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (ban::FillMethod m : ban::fill_methods()) v.emplace_back(ban::to_string(m));
    return v;
  }();
  return names;
}

MethodFill fill_with(const ban::Motion& damaged, const MethodOptions& options) {
  ban::MethodSpec spec;
  spec.method = ban::parse_fill_method(options.method);
  spec.recover.model_path = options.model;
  spec.recover.joint_map = options.joint_map;
  spec.recover.allow_unmatched_joints = options.allow_unmatched_joints;
  if (options.blend_seconds >= 0.0) spec.recover.boundary_blend_seconds = options.blend_seconds;
  if (!options.up.empty()) spec.up = ban::parse_up_axis(options.up);
  ban::MethodFill r = ban::fill_with(damaged, spec);
  MethodFill out{std::move(r.motion), std::move(r.used), {}, std::move(r.mapping), r.rest_joints, r.rest_method};
  for (const ban::EnsembleGap& g : r.gaps) {
    GapWeights w{g.joint, g.first, g.frames, {}, g.source == "static"};
    for (std::size_t k = 0; k < r.member_names.size() && k < g.weights.size() && !w.static_joint; ++k) {
      w.weights.emplace_back(r.member_names[k], g.weights[k]);
    }
    out.weights.push_back(std::move(w));
  }
  return out;
}

}  // namespace banpy
