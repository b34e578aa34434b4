#include "ban/fill/default_fill.hpp"

#include <filesystem>
#include <fstream>
#include <mutex>

#include "ban/error.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/fill/lrmc.hpp"
#include "ban/fill/pca.hpp"
#include "ban/fill/rigid_body.hpp"
#include "ban/fill/sr_l1.hpp"

namespace ban {

namespace {

// A network member that loads its model on first use (once, whichever thread comes first), so
// the ensemble's other members need not wait for LibTorch.
class LazyRecoverer final : public GapFiller {
 public:
  // IoError now when the model file cannot be opened; whether it loads is found on first use.
  explicit LazyRecoverer(RecoverOptions options) : options_(std::move(options)) {
    if (!std::ifstream(options_.model_path, std::ios::binary))
      throw IoError("cannot open the model file", options_.model_path);
  }
  std::string name() const override { return "ban"; }
  Motion fill(const Motion& damaged) const override {
    std::call_once(once_, [&] { recoverer_ = std::make_shared<Recoverer>(options_); });
    return recoverer_->fill(damaged);
  }

 private:
  RecoverOptions options_;
  mutable std::once_flag once_;
  mutable std::shared_ptr<Recoverer> recoverer_;
};

// The installed set whose BAN model is `path` (each model file is read once), else the file's
// own set.
InstalledModel set_of_file(const std::string& path, const std::vector<InstalledModel>& installed) {
  std::error_code ec;
  for (const InstalledModel& m : installed)
    if (std::filesystem::equivalent(m.ban, path, ec)) return m;
  return describe_model_file(path);
}

InstalledModel model_set(const DefaultFillOptions& o) {
  const std::vector<InstalledModel> installed = installed_models();
  InstalledModel m =
      set_of_file(o.ban.model_path.empty() ? Recoverer::default_model_path() : o.ban.model_path, installed);
  // Members the file's folder lacks come from the installed set with the same joints (a BAN
  // model trained elsewhere still gets the shipped LSTM and dictionary of its skeleton); explicit
  // files win.
  for (const InstalledModel& same : installed) {
    if (same.skeleton.names() != m.skeleton.names()) continue;
    if (m.lstm.empty()) m.lstm = same.lstm;
    if (m.dictionary.empty()) m.dictionary = same.dictionary;
    break;
  }
  if (!o.lstm_model.empty()) m.lstm = o.lstm_model;
  if (!o.dictionary.empty()) m.dictionary = o.dictionary;
  return m;
}

// Expected RMSE (metres) against gap seconds, a + b s + c s², of a member.
struct Prior {
  double a, b, c;
};

// Two sets of priors for the classical members. Joints: the rigid-body, pattern and
// interpolation priors fitted to the pooled RMSE of one-joint and extremity gaps of 0.5-2 s on the
// CMU val split (docs/model.md, "The default fill"), used beside a network with a pose dictionary,
// and with rough guesses for SR-L1, PCA and LRMC over the clip's own frames, for skeleton clips
// no model fits. Markers: fitted by scripts/fit_priors.py to the pooled
// RMSE of one-marker gaps of 0.1-2 s on three trials of each OpenCap subject not held out (A, B,
// D, E; docs/markers.md), used for clips without bones and beside a marker model.
struct Priors {
  Prior sr_l1, pca, lrmc, rigid_body, pattern, spline, linear;
};
constexpr Priors kJointPriors{{0.03, 0.01, 0},  {0.04, 0.04, 0},     {0.04, 0.04, 0},    {0.01, 0.01, 0},
                              {0.015, 0.03, 0}, {0.018, 0.136, 0.0}, {0.021, 0.128, 0.0}};
constexpr Priors kMarkerPriors{{0.0039, 0.022, 0},      {0.0048, 0.054, 0.005}, {0.0001, 0, 0.0525},
                               {0.0001, 0.014, 0.0075}, {0.0001, 0.034, 0},     {0.0001, 0, 0.0925},
                               {0.0001, 0.026, 0.05}};

void add(std::vector<EnsembleMember>& members, std::shared_ptr<const GapFiller> filler, const Prior& p,
         const char* name) {
  members.emplace_back(std::move(filler), p.a, p.b, name);
  members.back().prior_metres_per_second_squared = p.c;
}

// The rigid-body and pattern fills as partial members: a gap (or the frames of one) without
// donors is left to the other members, not given the linear fill under these fills' priors.
void add_donor_fills(std::vector<EnsembleMember>& members, const Priors& priors) {
  RigidBodyOptions rigid;
  rigid.linear_fallback = false;
  add(members, std::make_shared<RigidBodyFiller>(rigid), priors.rigid_body, "rigid-body");
  members.back().partial = true;
  PatternOptions pattern;
  pattern.linear_fallback = false;
  add(members, std::make_shared<PatternFiller>(pattern), priors.pattern, "pattern");
  members.back().partial = true;
}

// The fills whose dictionary or low-rank model is the clip's own observed frames (SR-L1 named
// `sr_l1_name`: "sr-l1-clip" beside the SR-L1 of a shipped dictionary).
void add_self_fills(std::vector<EnsembleMember>& members, const Priors& priors, const char* sr_l1_name = "sr-l1") {
  add(members, std::make_shared<SrL1Filler>(), priors.sr_l1, sr_l1_name);
  add(members, std::make_shared<PcaFiller>(), priors.pca, "pca");
  add(members, std::make_shared<LrmcFiller>(), priors.lrmc, "lrmc");
}

void add_interpolation(std::vector<EnsembleMember>& members, const Priors& priors) {
  add(members, std::make_shared<SplineFiller>(), priors.spline, "spline");
  add(members, std::make_shared<SplineFiller>(SplineOptions{0}), priors.spline, "spline-global");
  add(members, std::make_shared<LinearFiller>(), priors.linear, "linear");
}

}  // namespace

EnsembleOptions marker_ensemble_options(const DefaultFillOptions& options) {
  EnsembleOptions o = options.ensemble;
  o.consensus_factor = options.marker_consensus_factor;
  o.own_probe_power = options.marker_own_probe_power;
  // A marker set's "bones" are its steadiest marker pairs (ban/marker_tree.hpp), whose lengths
  // still vary by up to 15 mm: held at their median everywhere they moved 0.1 s fills of the
  // held-out OpenCap trials from 0.3 to 3.3 mm, so they are held only in gaps expected to err by
  // more than marker_bone_error_over_spread times the pair's spread (docs/markers.md).
  o.constrain_bones = options.marker_bone_error_over_spread > 0.0;
  o.bones_from_marker_tree = true;
  o.bones.min_error_over_spread = options.marker_bone_error_over_spread;
  o.bones.max_relative_spread = 0.2;  // the tree already keeps pairs within 15 mm (MarkerTreeOptions)
  return o;
}

std::shared_ptr<EnsembleFiller> classical_ensemble(const EnsembleOptions& options, ClassicalPriors which) {
  const Priors& priors = which == ClassicalPriors::Markers ? kMarkerPriors : kJointPriors;
  std::vector<EnsembleMember> classical;
  add_self_fills(classical, priors);
  add_donor_fills(classical, priors);
  add_interpolation(classical, priors);
  return std::make_shared<EnsembleFiller>(std::move(classical), options, "classical");
}

std::shared_ptr<EnsembleFiller> classical_ensemble_for(const Motion& clip, const DefaultFillOptions& options) {
  if (clip.skeleton.bones().empty())
    return classical_ensemble(marker_ensemble_options(options), ClassicalPriors::Markers);
  return classical_ensemble(options.ensemble, ClassicalPriors::Joints);
}

DefaultFiller::DefaultFiller(const DefaultFillOptions& options) : DefaultFiller(model_set(options), options) {}

DefaultFiller::DefaultFiller(const InstalledModel& model, const DefaultFillOptions& options)
    : model_skeleton_(model.skeleton) {
  if (!(options.network_overlap >= 0.0 && options.network_overlap < 1.0))
    throw ArgumentError("default fill: the network members' window overlap must be in [0, 1)");
  // Priors: RMSE = a + b * gap seconds, least-squares fits to the pooled RMSE of each method on
  // one-joint and extremity gaps of 0.5-2 s on the val split (docs/model.md, "The default fill").
  // cost: relative fill times (docs/recovery.md, "Speed"), so the slowest start first.
  std::vector<EnsembleMember> members;
  // A set without a pose dictionary is a marker model's (docs/markers.md).
  const Priors& priors = model.dictionary.empty() ? kMarkerPriors : kJointPriors;
  RecoverOptions ban = options.ban;
  ban.model_path = model.ban;
  ban.overlap = options.network_overlap;
  members.emplace_back(std::make_shared<LazyRecoverer>(ban), model.card.ban_prior_metres,
                       model.card.ban_prior_metres_per_second, "ban");
  members.back().cost = 2.0;
  if (options.lstm_member && !model.lstm.empty()) {
    RecoverOptions lstm = ban;
    lstm.model_path = model.lstm;
    members.emplace_back(std::make_shared<LazyRecoverer>(lstm), 0.036, 0.012, "lstm");
    members.back().cost = 1.0;
  }
  if (!model.dictionary.empty()) {
    SrL1Options sr;
    sr.match_scale = true;
    // Members fill side by side on the cores; SR-L1 on more threads would only take turns with them.
    if (options.ensemble.threads != 1) sr.threads = 1;
    members.emplace_back(std::make_shared<SrL1Filler>(SrL1Filler::load_dictionary(model.dictionary, sr)), 0.028, 0.004,
                         "sr-l1");
    members.back().cost = 4.0;
    if (model.card.clip_fills) add_self_fills(members, priors, "sr-l1-clip");  // chosen on the set's val split
  } else {
    add_self_fills(members, priors);  // no training poses shipped (a marker model): the clip's own
  }
  if (options.rigid_body) add_donor_fills(members, priors);
  add_interpolation(members, priors);
  const bool markers = &priors == &kMarkerPriors;
  ensemble_ = std::make_shared<EnsembleFiller>(
      std::move(members), markers ? marker_ensemble_options(options) : options.ensemble, "ensemble");
  classical_ = classical_ensemble(options.ensemble, ClassicalPriors::Joints);
  classical_markers_ = classical_ensemble(marker_ensemble_options(options), ClassicalPriors::Markers);
}

Motion DefaultFiller::fill(const Motion& damaged, std::vector<EnsembleGap>* report,
                           std::vector<double>* member_seconds) const {
  if (!fits_model(damaged)) return classical_for(damaged).fill(damaged, report, member_seconds);
  if (!damaged.skeleton.bones().empty()) return ensemble_->fill(damaged, report, member_seconds);
  Motion adopted = damaged;
  adopted.skeleton = model_skeleton_;
  Motion out = ensemble_->fill(adopted, report, member_seconds);
  out.skeleton = damaged.skeleton;
  return out;
}

}  // namespace ban
