#include "ban/fill/method.hpp"

#include <algorithm>
#include <filesystem>

#include "ban/recover/model_pick.hpp"

#include "ban/convention.hpp"
#include "ban/error.hpp"
#include "ban/fill/default_fill.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/fill/lrmc.hpp"
#include "ban/fill/pca.hpp"
#include "ban/fill/rigid_body.hpp"
#include "ban/fill/sr_l1.hpp"

namespace ban {

namespace {

struct Named {
  FillMethod method;
  const char* name;
};
constexpr Named kNames[] = {{FillMethod::Ensemble, "ensemble"}, {FillMethod::Ban, "ban"},
                            {FillMethod::Lstm, "lstm"},         {FillMethod::Fcnn, "fcnn"},
                            {FillMethod::SrL1, "sr-l1"},        {FillMethod::Lrmc, "lrmc"},
                            {FillMethod::Pca, "pca"},           {FillMethod::RigidBody, "rigid-body"},
                            {FillMethod::Pattern, "pattern"},   {FillMethod::Spline, "spline"},
                            {FillMethod::Linear, "linear"},     {FillMethod::Auto, "auto"}};

void check_spec(const MethodSpec& spec) {
  const bool network = is_network(spec.method),
             ensemble = spec.method == FillMethod::Ensemble || spec.method == FillMethod::Auto;
  if (spec.recover.allow_unmatched_joints && !network) {
    throw ArgumentError(
        std::string("allow_unmatched_joints works with the network methods only (ban, lstm, fcnn), not ") +
        to_string(spec.method));
  }
  if (!spec.recover.model_path.empty() && !network && !ensemble) {
    throw ArgumentError(std::string("method '") + to_string(spec.method) + "' takes no model file");
  }
  if (!spec.use_models && (network || !spec.recover.model_path.empty())) {
    throw ArgumentError(std::string("no model (--no-model, use_models = false) does not go with ") +
                        (network ? std::string("the network method ") + to_string(spec.method) : "a model file"));
  }
}

// The map of a clip onto the model when its names are not the model's and it can be mapped
// (no joint_map, no allow_unmatched_joints: then the caller said how to match); `note` says
// how it was recognised, or why not.
std::optional<ModelMap> mappable(const Motion& clip, const Skeleton& model, const MethodSpec& spec, std::string& note) {
  if (clip.skeleton.names() == model.names() || !spec.recover.joint_map.empty() ||
      spec.recover.allow_unmatched_joints) {
    return std::nullopt;
  }
  std::string why;
  std::optional<ModelMap> map = map_onto_model(clip, model, &why);
  note = map ? map->recognised + "; " + map->bones.summary() : why;
  return map;
}

// The clip's joints at no model point (filled by `method`, not the model) into `out`.
void note_rest(const Motion& clip, const ModelMap& map, const std::string& method, MethodFill& out) {
  out.mapped = true;
  out.rest_method = method;
  for (const std::string& name : map.unmapped)
    if (auto j = clip.skeleton.find(name)) out.rest_joints.push_back(*j);
}

// The ensemble's report of the model-order clip as gaps of the clip: the gaps of model joints at
// a `same` point, under the clip joint that point is (to_model_order copies its mask, so the
// gaps are the same frames); the `near` joints' gaps are the model's alone and are left out.
std::vector<EnsembleGap> to_clip_joints(std::vector<EnsembleGap> model_gaps, const ModelMap& map) {
  std::vector<EnsembleGap> out;
  for (EnsembleGap& g : model_gaps) {
    if (!map.same[g.joint]) continue;
    g.joint = static_cast<std::size_t>(map.source[g.joint]);
    out.push_back(std::move(g));
  }
  return out;
}

std::string mapped_note(const ModelMap& map, const std::string& rest) {
  std::size_t through = 0;
  for (bool s : map.same) through += s ? 1 : 0;
  std::string s = "; " + std::to_string(through) + " joints through the model";
  if (!map.unmapped.empty()) {
    s += ", " + std::to_string(map.unmapped.size()) + " (at no model joint's point) by " + rest + ":";
    for (const auto& n : map.unmapped) s += " " + n;
  }
  return s;
}

// Every joint of `clip` known to the fill but those of `rest` (clip indices) and of `names`.
std::vector<bool> known_but(const Motion& clip, const std::vector<std::size_t>& rest,
                            const std::vector<std::string>& names = {}) {
  std::vector<bool> knows(clip.joints(), true);
  for (std::size_t j : rest) knows[j] = false;
  for (const std::string& n : names)
    if (auto j = clip.skeleton.find(n)) knows[*j] = false;
  return knows;
}

// The network file of `method` in model set `m`: its BAN model, its LSTM, or
// baselines/fcnn-<tag>.pt beside its BAN model. IoError naming the file the set lacks.
std::string network_file(const InstalledModel& m, FillMethod method) {
  if (method == FillMethod::Ban) return m.ban;
  if (method == FillMethod::Lstm && !m.lstm.empty()) return m.lstm;
  const std::string name = std::string(to_string(method)) + "-" + m.tag + ".pt";
  const std::string file = (std::filesystem::path(m.ban).parent_path() / "baselines" / name).string();
  if (method == FillMethod::Fcnn && std::filesystem::exists(file)) return file;
  throw IoError("the model set " + m.tag + " picked for the clip has no " + to_string(method) + " network", file);
}

MethodFill fill_network(const Motion& damaged, const MethodSpec& spec) {
  RecoverOptions options = spec.recover;
  MethodFill out;
  if (options.model_path.empty()) {  // the set that fits the clip (--model overrides), else CMU-31's
    const ModelPick pick = pick_model(rename_joints(damaged, spec.recover.joint_map), installed_models());
    if (pick.model) {
      options.model_path = network_file(*pick.model, spec.method);
      out.model = pick.message;
    } else if (spec.method != FillMethod::Ban) {
      options.model_path =
          Recoverer::shipped_model_path(std::string("baselines/") + to_string(spec.method) + "-cmu31.pt");
    }
  }
  const Recoverer recoverer(options);
  out.used = recoverer.name();  // the model file's architecture
  if (auto map = mappable(damaged, recoverer.skeleton(), spec, out.mapping)) {
    Recovery r = recoverer.recover(to_model_order(damaged, recoverer.skeleton(), *map));
    out.motion = from_model_order(damaged, r.motion, *map, SplineFiller().fill(damaged));
    out.network = std::move(r.stats);
    out.mapping += mapped_note(*map, "the spline");
    note_rest(damaged, *map, "spline", out);
    out.knows = known_but(damaged, out.rest_joints);
    return out;
  }
  Recovery r = recoverer.recover(damaged);
  out.motion = std::move(r.motion);
  out.network = std::move(r.stats);
  out.knows = known_but(damaged, {}, out.network->interpolated_joints);
  return out;
}

// The names the ensemble's weights refer to, in member order.
std::vector<std::string> member_names(const EnsembleFiller& ensemble) {
  std::vector<std::string> names;
  for (const auto& member : ensemble.members())
    names.push_back(member.name.empty() ? member.filler->name() : member.name);
  return names;
}

// "ensemble" / "the classical ensemble", or "auto" / "auto (classical)" when gaps pick one member.
std::string ensemble_name(bool with_model, const EnsembleOptions& options) {
  if (options.pick_best) return with_model ? "auto" : "auto (classical)";
  return with_model ? "ensemble" : "the classical ensemble";
}

// No installed model fits: the classical ensemble, and LibTorch never loads.
MethodFill fill_classical_ensemble(const Motion& named, const Motion& damaged, const DefaultFillOptions& o,
                                   MethodFill out) {
  const std::shared_ptr<EnsembleFiller> classical = classical_ensemble_for(named, o);
  const EnsembleOptions& options = o.ensemble;
  out.motion = classical->fill(named, &out.gaps);
  out.motion.skeleton = damaged.skeleton;
  out.used = ensemble_name(false, options);
  out.member_names = member_names(*classical);
  out.picked = options.pick_best;
  return out;
}

// The default fill's members; auto: each gap picks one of them instead of averaging.
MethodFill fill_ensemble(const Motion& damaged, const MethodSpec& spec) {
  DefaultFillOptions o;
  o.ensemble.pick_best = spec.method == FillMethod::Auto;
  o.ban = spec.recover;
  o.ban.joint_map.clear();  // the clip is renamed once, for every member
  const Motion named = rename_joints(damaged, spec.recover.joint_map);
  MethodFill out;
  std::optional<InstalledModel> model;
  if (!spec.use_models) {
    out.model = "no model: the classical members only (asked for)";
    return fill_classical_ensemble(named, damaged, o, std::move(out));
  }
  if (spec.recover.model_path.empty()) {  // --model overrides the pick
    ModelPick pick = pick_model(named, installed_models());
    out.model = pick.message;
    if (!pick.model) return fill_classical_ensemble(named, damaged, o, std::move(out));
    model = std::move(pick.model);
  }
  const DefaultFiller filler = model ? DefaultFiller(*model, o) : DefaultFiller(o);
  if (auto map = mappable(named, filler.model_skeleton(), spec, out.mapping)) {
    const Motion model_order = to_model_order(damaged, filler.model_skeleton(), *map);
    const Motion rest = map->unmapped.empty() ? damaged : filler.classical().fill(damaged);
    std::vector<EnsembleGap> model_gaps;
    out.motion = from_model_order(damaged, filler.fill(model_order, &model_gaps), *map, rest);
    out.gaps = to_clip_joints(std::move(model_gaps), *map);
    out.used = ensemble_name(true, o.ensemble);
    out.member_names = member_names(filler.ensemble());
    out.picked = o.ensemble.pick_best;
    out.mapping += mapped_note(*map, "the classical ensemble");
    note_rest(damaged, *map, ensemble_name(false, o.ensemble), out);
    out.knows = known_but(damaged, out.rest_joints);
    return out;
  }
  out.motion = filler.fill(named, &out.gaps);
  out.motion.skeleton = damaged.skeleton;
  const bool fits = filler.fits_model(named);
  if (fits) out.knows = known_but(damaged, {});
  out.used = ensemble_name(fits, o.ensemble);
  out.member_names = member_names(fits ? filler.ensemble() : filler.classical_for(named));
  out.picked = o.ensemble.pick_best;
  return out;
}

// The installed model set with a pose dictionary whose joints are the clip's (same names, same
// order), if any.
std::optional<InstalledModel> dictionary_set(const Motion& clip) {
  for (const InstalledModel& m : installed_models())
    if (!m.dictionary.empty() && m.skeleton.names() == clip.skeleton.names()) return m;
  return std::nullopt;
}

// SR-L1 over the pose dictionary of the installed set with the clip's joints (a clip without
// bones takes the set's, so the scale can be matched); any other clip (a marker set, another
// skeleton) gets its own complete frames as the dictionary.
// `from_set` tells which.
Motion fill_sr_l1(const Motion& damaged, const MethodSpec& spec, bool& from_set) {
  Motion named = rename_joints(damaged, spec.recover.joint_map);
  const std::optional<InstalledModel> set = spec.use_models ? dictionary_set(named) : std::nullopt;
  from_set = set.has_value();
  if (!set) return SrL1Filler().fill(damaged);
  if (named.skeleton.bones().empty()) named.skeleton = set->skeleton;
  SrL1Options sr;
  sr.match_scale = true;
  Motion out = SrL1Filler::load_dictionary(set->dictionary, sr).fill(named);
  out.skeleton = damaged.skeleton;
  return out;
}

Motion fill_classical(const Motion& damaged, const MethodSpec& spec) {
  switch (spec.method) {
    case FillMethod::Lrmc:
      return LrmcFiller().fill(damaged);
    case FillMethod::Pca:
      return PcaFiller().fill(damaged);
    case FillMethod::RigidBody:
      return RigidBodyFiller().fill(damaged);
    case FillMethod::Pattern:
      return PatternFiller().fill(damaged);
    case FillMethod::Linear:
      return LinearFiller().fill(damaged);
    default:
      return SplineFiller().fill(damaged);
  }
}

}  // namespace

const char* to_string(FillMethod method) noexcept {
  for (const Named& n : kNames)
    if (n.method == method) return n.name;
  return "ensemble";
}

FillMethod parse_fill_method(std::string_view name) {
  for (const Named& n : kNames)
    if (name == n.name) return n.method;
  throw ArgumentError("unknown method '" + std::string(name) + "' (use " + fill_method_list() + ")");
}

const std::vector<FillMethod>& fill_methods() {
  static const std::vector<FillMethod> all = [] {
    std::vector<FillMethod> v;
    for (const Named& n : kNames) v.push_back(n.method);
    return v;
  }();
  return all;
}

std::string fill_method_list() {
  std::string s;
  const std::size_t n = std::size(kNames);
  for (std::size_t i = 0; i < n; ++i) s += std::string(i == 0 ? "" : (i + 1 == n ? " or " : ", ")) + kNames[i].name;
  return s;
}

bool is_network(FillMethod method) noexcept {
  return method == FillMethod::Ban || method == FillMethod::Lstm || method == FillMethod::Fcnn;
}

namespace {

// The methods whose result depends on which way is up (trained on Y-up data, or turning poses
// about y).
bool needs_y_up(FillMethod method) {
  return is_network(method) || method == FillMethod::Ensemble || method == FillMethod::Auto ||
         method == FillMethod::SrL1;
}

MethodFill fill_as_is(const Motion& damaged, const MethodSpec& spec) {
  if (is_network(spec.method)) return fill_network(damaged, spec);
  if (spec.method == FillMethod::Ensemble || spec.method == FillMethod::Auto) return fill_ensemble(damaged, spec);
  MethodFill out;
  bool from_set = false;
  out.motion = spec.method == FillMethod::SrL1 ? fill_sr_l1(damaged, spec, from_set) : fill_classical(damaged, spec);
  if (from_set) out.knows = known_but(damaged, {});
  out.used = to_string(spec.method);
  return out;
}

}  // namespace

namespace {

// Every point of the clip is a position (no Motion::quantities left).
MethodFill fill_positions(const Motion& damaged, const MethodSpec& spec) {
  if (!needs_y_up(spec.method)) return fill_as_is(damaged, spec);
  std::string why;
  const UpAxis up = resolve_up_axis(damaged, spec.up, &why);
  if (up == UpAxis::PosY) {
    MethodFill out = fill_as_is(damaged, spec);
    out.up = why;
    return out;
  }
  MethodFill out = fill_as_is(turn_to_y_up(damaged, up), spec);
  out.motion = turn_from_y_up(out.motion, up);
  out.motion.up = damaged.up;
  out.up = why;
  return out;
}

// A fill of without_quantities(damaged) in damaged's terms: the kept joints as filled, the others
// (quantities) as damaged has them, gaps and joint lists renumbered.
MethodFill with_quantities(const Motion& damaged, const std::vector<std::size_t>& keep, MethodFill r) {
  Motion full = damaged;
  const std::size_t F = damaged.frames(), J = damaged.joints(), K = keep.size();
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t k = 0; k < K; ++k) {
      full.observed[f * J + keep[k]] = r.motion.observed[f * K + k];
      for (int a = 0; a < 3; ++a) full.at(f, keep[k], a) = r.motion.at(f, k, a);
    }
  r.motion = std::move(full);
  for (EnsembleGap& g : r.gaps) g.joint = keep[g.joint];
  for (std::size_t& j : r.rest_joints) j = keep[j];
  if (!r.knows.empty()) {
    std::vector<bool> knows(J, false);
    for (std::size_t k = 0; k < K; ++k) knows[keep[k]] = r.knows[k];
    r.knows = std::move(knows);
  }
  return r;
}

}  // namespace

MethodFill fill_with(const Motion& damaged, const MethodSpec& spec) {
  check_spec(spec);
  if (damaged.quantities.empty()) return fill_positions(damaged, spec);
  std::vector<std::size_t> keep;
  const Motion positions = without_quantities(damaged, &keep);
  if (keep.size() == damaged.joints()) return fill_positions(damaged, spec);
  if (keep.empty()) {
    throw DataError(
        "every point of the clip holds another quantity than a position (POINT:ANGLES, FORCES, ...): "
        "nothing to fill",
        damaged.source);
  }
  return with_quantities(damaged, keep, fill_positions(positions, spec));
}

Motion rename_joints(const Motion& motion, const std::map<std::string, std::string>& map) {
  if (map.empty()) return motion;
  std::vector<std::string> names = motion.skeleton.names();
  for (auto& n : names)
    if (auto it = map.find(n); it != map.end()) n = it->second;
  Motion out = motion;
  out.skeleton = Skeleton(names, motion.skeleton.parents());
  return out;
}

}  // namespace ban
