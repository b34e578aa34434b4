#include "methods.hpp"

#include "ban/cmu_skeleton.hpp"
#include "ban/error.hpp"
#include "ban/fill/default_fill.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/fill/lrmc.hpp"
#include "ban/fill/pca.hpp"
#include "ban/fill/sr_l1.hpp"
#include "ban/recover.hpp"

namespace banpy {

namespace {

bool is_network(const std::string& m) { return m == "ban" || m == "lstm" || m == "fcnn"; }

std::string method_list() {
  std::string s;
  for (const auto& m : method_names()) s += (s.empty() ? "" : ", ") + m;
  return s;
}

void check_options(const MethodOptions& o) {
  bool known = false;
  for (const auto& m : method_names()) known = known || m == o.method;
  if (!known) throw ban::ArgumentError("unknown method '" + o.method + "' (use " + method_list() + ")");
  if (is_network(o.method)) return;
  if (!o.joint_map.empty()) {
    throw ban::ArgumentError("joint_map works with the network methods only (ban, lstm, fcnn); for '" + o.method +
                             "' give the Motion the model's joint names");
  }
  if (o.allow_unmatched_joints) {
    throw ban::ArgumentError("allow_unmatched_joints works with the network methods only (ban, lstm, fcnn)");
  }
  if (!o.model.empty() && o.method != "ensemble") {
    throw ban::ArgumentError("method '" + o.method + "' takes no model file");
  }
}

ban::RecoverOptions recover_options(const MethodOptions& o) {
  ban::RecoverOptions r;
  r.model_path = o.model;
  r.joint_map = o.joint_map;
  r.allow_unmatched_joints = o.allow_unmatched_joints;
  if (o.blend_seconds >= 0.0) r.boundary_blend_seconds = o.blend_seconds;
  return r;
}

MethodFill fill_network(const ban::Motion& damaged, const MethodOptions& o) {
  ban::RecoverOptions r = recover_options(o);
  if (o.method != "ban" && r.model_path.empty()) {
    r.model_path = ban::Recoverer::shipped_model_path("baselines/" + o.method + "-cmu31.pt");
  }
  const ban::Recoverer recoverer(r);
  return {recoverer.fill(damaged), recoverer.name(), {}};
}

MethodFill fill_ensemble(const ban::Motion& damaged, const MethodOptions& o) {
  ban::DefaultFillOptions d;
  d.ban = recover_options(o);
  const ban::DefaultFiller filler(d);
  std::vector<ban::EnsembleGap> gaps;
  MethodFill out{filler.fill(damaged, &gaps), "ensemble", {}};
  const ban::EnsembleFiller& used = filler.fits_model(damaged) ? filler.ensemble() : filler.classical();
  if (!filler.fits_model(damaged)) out.used = "the classical ensemble";
  for (const ban::EnsembleGap& g : gaps) {
    GapWeights w{g.joint, g.first, g.frames, {}};
    for (std::size_t k = 0; k < used.members().size() && k < g.weights.size(); ++k) {
      const auto& member = used.members()[k];
      w.weights.emplace_back(member.name.empty() ? member.filler->name() : member.name, g.weights[k]);
    }
    out.weights.push_back(std::move(w));
  }
  return out;
}

// A clip without bones (CSV, C3D, TRC) under CMU names gets the CMU hierarchy, so SR-L1 can match
// its scale (as `ban recover` does).
ban::Motion with_cmu_bones(ban::Motion m) {
  if (!m.skeleton.bones().empty()) return m;
  try {
    m.skeleton = ban::cmu_skeleton_for(m.skeleton.names());
  } catch (const ban::SkeletonError&) {
  }
  return m;
}

MethodFill fill_classical(const ban::Motion& damaged, const std::string& method) {
  MethodFill out{{}, method, {}};
  if (method == "sr-l1") {
    ban::SrL1Options sr;
    sr.match_scale = true;
    out.motion = ban::SrL1Filler::load_dictionary(ban::Recoverer::shipped_model_path("sr-l1-cmu31.json"), sr)
                     .fill(with_cmu_bones(damaged));
    out.motion.skeleton = damaged.skeleton;
  } else if (method == "lrmc") {
    out.motion = ban::LrmcFiller().fill(damaged);
  } else if (method == "pca") {
    out.motion = ban::PcaFiller().fill(damaged);
  } else if (method == "linear") {
    out.motion = ban::LinearFiller().fill(damaged);
  } else {
    out.motion = ban::SplineFiller().fill(damaged);
  }
  return out;
}

}  // namespace

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names{"ensemble", "ban", "lstm", "fcnn", "sr-l1",
                                              "lrmc", "pca", "spline", "linear"};
  return names;
}

MethodFill fill_with(const ban::Motion& damaged, const MethodOptions& options) {
  check_options(options);
  if (is_network(options.method)) return fill_network(damaged, options);
  if (options.method == "ensemble") return fill_ensemble(damaged, options);
  return fill_classical(damaged, options.method);
}

}  // namespace banpy
