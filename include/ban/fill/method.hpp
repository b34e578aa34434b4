// Every gap-filling method libban offers, by a typed name: what `ban recover --method`, the
// Python module's `ban.recover(method=...)` and pipelines call. Torch-free (a network method
// loads the network backend when it runs).
//
//   ban::MethodSpec spec;                                  // the default: the ensemble
//   spec.method = ban::parse_fill_method("sr-l1");
//   ban::MethodFill r = ban::fill_with(damaged, spec);     // r.motion: every sample filled
#pragma once

#include "ban/export.hpp"

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ban/fill/ensemble.hpp"
#include "ban/motion.hpp"
#include "ban/recover.hpp"
#include "ban/up_axis.hpp"

namespace ban {

// Ensemble: the default fill, each gap a weighted mean of its members (ban/fill/default_fill.hpp).
// Auto: the same members, but each gap gets the one member with the lowest expected error at
// that joint and length, measured on probe gaps of the clip itself (EnsembleOptions::pick_best).
enum class FillMethod { Ensemble, Ban, Lstm, Fcnn, SrL1, Lrmc, Pca, RigidBody, Pattern, Spline, Linear, Auto };

// "ensemble", "ban", "lstm", "fcnn", "sr-l1", "lrmc", "pca", "rigid-body", "pattern", "spline",
// "linear", "auto".
BAN_API const char* to_string(FillMethod method) noexcept;
// The name above; ArgumentError listing the names for anything else.
BAN_API FillMethod parse_fill_method(std::string_view name);
// Every method, in the order above.
BAN_API const std::vector<FillMethod>& fill_methods();
// "ensemble, ban, ..., spline or linear", for messages and help texts.
BAN_API std::string fill_method_list();
// ban, lstm and fcnn: one network model file (RecoverOptions).
BAN_API bool is_network(FillMethod method) noexcept;

struct BAN_API MethodSpec {
  FillMethod method = FillMethod::Ensemble;
  // The network: model_path (empty = the network of the method in the installed model set that
  // fits the clip, pick_model: ban-<tag>.pt, baselines/lstm-<tag>.pt or baselines/fcnn-<tag>.pt,
  // an IoError naming the file when the set lacks it; the CMU-31 files when no set fits), boundary
  // blend, allow_unmatched_joints (network methods only). SR-L1 takes the pose dictionary of the
  // installed set with the clip's joints, else the clip's own frames. The ensemble takes model_path and the blend for
  // its BAN member. joint_map renames the clip's joints to the model's for every method (the result keeps the clip's
  // names).
  RecoverOptions recover;
  // The clip's up axis; Unknown = resolve_up_axis (ban/up_axis.hpp): the file's statement, else
  // +y for known skeletons, else detected. The networks, the ensemble and SR-L1 get the clip
  // turned to Y-up and back (exactly: observed values are untouched); other methods do not
  // depend on it.
  UpAxis up = UpAxis::Unknown;
  // false: no installed model set is used (`ban recover --no-model`): the ensemble and auto fill
  // with their classical members only, as for a clip no model fits, and LibTorch never loads;
  // SR-L1 takes the clip's own complete frames as its dictionary. ArgumentError with a network
  // method or a model file.
  bool use_models = true;
};

struct BAN_API MethodFill {
  Motion motion;                          // every sample filled; the clip's own skeleton
  std::string used;                       // the method as reported ("the classical ensemble" for
                                          // a clip the ensemble's model does not fit)
  std::vector<EnsembleGap> gaps;          // ensemble and auto: how each gap was weighted (the clip's joints)
  std::vector<std::string> member_names;  // ensemble and auto: the members gaps[i].weights refer to
  bool picked = false;                    // auto: each gap is one member's fill (weights 1 and 0)
  std::optional<RecoveryStats> network;   // network methods: windows, time, interpolated joints
  // A clip whose joints are not the model's: how its naming convention was recognised and
  // mapped onto the model (ban/convention.hpp) and which joints the model filled and which a
  // classical fill did; or why it could not be mapped. Empty when the names are the model's.
  std::string mapping;
  // Filled through that map: `gaps` then hold the gaps of the joints at a model point (their
  // joint indices the clip's), and the joints at no model point (rest_joints, the clip's indices)
  // were filled by rest_method ("the classical ensemble", "auto (classical)" or "spline").
  bool mapped = false;
  std::vector<std::size_t> rest_joints;
  std::string rest_method;
  // Ensemble without a model file given: the model set picked for the clip and why, or why none
  // fits (then `used` is the classical ensemble and no network ran).
  std::string model;
  // Methods that need Y-up (networks, ensemble, auto, sr-l1): the up axis used and where it came
  // from ("+z (stated by the file)"); empty for the others.
  std::string up;
  // Per clip joint: whether the fill drew on data beyond the clip for it (a network; SR-L1's
  // pose dictionary of an installed set): only then is a joint the clip never observes estimated
  // rather than invented. Front ends leave the others' never-observed joints missing
  // (leave_unseen_joints_open, ban/fill/gap_policy.hpp). Empty (all false) for the classical fills.
  std::vector<bool> knows;
};

// Fills every gap of `damaged` with spec.method. A clip whose joints are not the model's (and no
// joint_map given) is mapped onto it when its naming convention is recognised and its bone
// lengths fit (map_onto_model): the model fills the joints at the model's points, the others get
// the classical ensemble (method ensemble) or the spline (network methods and sr-l1). ArgumentError for an option the
// method does not take (a model file or allow_unmatched_joints for a classical method); otherwise whatever the fillers
// throw (IoError / CheckpointError for model files, SkeletonError, DataError).
BAN_API MethodFill fill_with(const Motion& damaged, const MethodSpec& spec);

// `motion` with its joints renamed through `map` (clip name -> new name), same parents.
BAN_API Motion rename_joints(const Motion& motion, const std::map<std::string, std::string>& map);

}  // namespace ban
