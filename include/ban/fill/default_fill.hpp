// The default fill `ban recover` uses: an EnsembleFiller (ban/fill/ensemble.hpp) over a BAN
// model, the masked-BiLSTM model and SR-L1 over the pose dictionary of the same model set
// (the shipped CMU-31 set by default; ban/recover/model_pick.hpp picks one by the clip), the local
// spline, one global spline per joint axis and linear interpolation, weighted per gap by their
// errors on probe gaps of the same clip. Torch-free header; the networks load when it is made.
#pragma once

#include "ban/export.hpp"

#include <memory>
#include <string>
#include <vector>

#include "ban/fill/ensemble.hpp"
#include "ban/recover.hpp"
#include "ban/recover/model_pick.hpp"

namespace ban {

struct BAN_API DefaultFillOptions {
  // The BAN member (model_path empty = the shipped models/ban-cmu31.pt, with its boundary blend).
  // Its overlap is replaced by network_overlap.
  RecoverOptions ban;
  // How much the network members' windows overlap (RecoverOptions::overlap of BAN and, with
  // lstm_member, the LSTM). 0.125, not the recoverer's 0.5: 90 windows instead of 156 on 10,000
  // frames, with the default's val sums unchanged (0.5 -> 0.25: CMU 8.58 -> 8.58 cm, Bandai Namco
  // 19.95 -> 19.94; 0.25 -> 0.125 without the LSTM: 8.51 -> 8.52, 19.89 -> 19.89;
  // docs/recovery.md, "Speed").
  double network_overlap = 0.125;
  // The masked-BiLSTM member's model file (with lstm_member); empty = the set's own
  // (models/baselines/lstm-cmu31.pt for CMU-31).
  std::string lstm_model;
  // The set's masked BiLSTM as a member beside BAN. Off since session 11: on both val splits the
  // default was better without it (CMU 8.58 -> 8.51 cm, Bandai Namco 19.94 -> 19.89), and it took
  // 0.7 s of the 2.5 s a 10,000-frame clip needed (docs/model.md, "The default fill: ideas measured").
  bool lstm_member = false;
  // SR-L1's pose dictionary (SrL1Filler::load_dictionary); empty = the shipped models/sr-l1-cmu31.json.
  std::string dictionary;
  // The ensemble's options; the default fill also pulls filled samples to the clip's own bone
  // lengths (EnsembleOptions::constrain_bones on).
  // The marker fills (ban/fill/rigid_body.hpp) as members beside the networks too: joints that
  // move rigidly with three others (the pelvis, the upper torso) are then filled from them.
  bool rigid_body = true;
  EnsembleOptions ensemble = [] {
    EnsembleOptions o;
    o.constrain_bones = true;
    return o;
  }();
  // EnsembleOptions::consensus_factor of the ensembles that use the marker priors (the classical
  // ensemble, a marker model's set; docs/markers.md). Default 3. The joint model sets keep
  // ensemble.consensus_factor (default off: on the CMU held-out subjects it moved three rows by
  // -0.11 to +0.08 cm, none better on the val split).
  double marker_consensus_factor = 3.0;
  // EnsembleOptions::own_probe_power of the same ensembles. Default 6, chosen on the 12 OpenCap
  // trials the marker priors were fitted on (subjects A, B, D, E; docs/markers.md): pooled sum
  // over the six protocols 69.1 mm at 2 (inverse squares), 66.5 at 4, 66.0 at 6. The joint model
  // sets keep 2 (4 on the CMU val split: 8.46 -> 8.48 cm).
  double marker_own_probe_power = 6.0;
  // The same ensembles' bone step: the clip's own steadiest marker pairs (rigid_marker_tree) held
  // at their median length, but only in gaps whose expected error exceeds this many times the
  // pair's spread (BoneConstraintOptions::min_error_over_spread; 0 = no bone step for markers).
  // Default 4, chosen on the fit trials (pooled sum 65.95 -> 65.47 mm; 1, 2 and 8: 65.60, 65.84,
  // 65.76); held out it lowered the OpenCap 2 s and random rows 59.2 -> 56.3 and 24.6 -> 21.8 mm
  // (docs/markers.md, "Session 15").
  double marker_bone_error_over_spread = 4.0;
};

// `options.ensemble` with the marker ensembles' consensus check (marker_consensus_factor), their
// weight exponent (marker_own_probe_power) and their bone step (marker_bone_error_over_spread:
// the marker tree's pairs, held only where a gap's expected error exceeds their spread).
BAN_API EnsembleOptions marker_ensemble_options(const DefaultFillOptions& options);

// Which priors the classical ensemble's members get: Markers, fitted on OpenCap marker trials
// (docs/markers.md), or Joints, the earlier priors that skeleton clips without a model (Bandai
// Namco) were measured with (the marker priors raised their one-joint 0.5-2 s and random errors
// by 20-80 %).
enum class ClassicalPriors { Joints, Markers };

// The classical ensemble (no model): SR-L1 and PCA over the clip's own complete frames, LRMC, the
// rigid-body and pattern fills, the local and global splines and linear interpolation, with the
// probes of `options` and the given priors.
BAN_API std::shared_ptr<EnsembleFiller> classical_ensemble(const EnsembleOptions& options,
                                                           ClassicalPriors priors = ClassicalPriors::Markers);
// The classical ensemble for `clip`: a clip without bones (a marker set) gets the marker priors
// with marker_ensemble_options(options); a skeleton clip the joint priors with options.ensemble.
BAN_API std::shared_ptr<EnsembleFiller> classical_ensemble_for(const Motion& clip, const DefaultFillOptions& options);

class BAN_API DefaultFiller : public GapFiller {
 public:
  // The model set of options.ban.model_path (empty = the shipped models/ban-cmu31.pt), with
  // options.lstm_model and options.dictionary when given. Reads the pose dictionary and the model
  // file's joints now; the networks load on first use, in the thread that fills with them, so
  // LibTorch loads while SR-L1 runs. Member priors (EnsembleMember): expected RMSE against gap
  // length, fitted on the CMU val split (used for every model set). Throws IoError /
  // CheckpointError / ParseError when a file cannot be read (a network file that reads but does
  // not load throws from fill()).
  explicit DefaultFiller(const DefaultFillOptions& options = {});
  // The members of `model` (ban/recover/model_pick.hpp): its BAN model, and its LSTM and pose
  // dictionary where the set has them (a missing LSTM is left out; without a dictionary, SR-L1,
  // PCA and LRMC over the clip's own frames join, as in the classical ensemble).
  DefaultFiller(const InstalledModel& model, const DefaultFillOptions& options);
  std::string name() const override { return "ensemble"; }
  // A clip fits the model when its joint names are the model's (in any order is not enough: the
  // same order, as `ban recover` renames with --joint-map first). A clip that does not fit (a
  // marker set, another skeleton) is filled by the classical ensemble alone: SR-L1 and PCA over
  // the clip's own complete frames, LRMC, the splines and linear, with the same probes.
  bool fits_model(const Motion& clip) const noexcept { return clip.skeleton.names() == model_skeleton_.names(); }
  // A clip whose skeleton has no bones (CSV carries joint names only) but whose joint names are
  // the model's is filled with the model's skeleton, so SR-L1's scale match and the bone
  // constraint see its bones; the result keeps the clip's own skeleton.
  Motion fill(const Motion& damaged) const override { return fill(damaged, nullptr); }
  Motion fill(const Motion& damaged, std::vector<EnsembleGap>* report,
              std::vector<double>* member_seconds = nullptr) const;
  const EnsembleFiller& ensemble() const noexcept { return *ensemble_; }
  // The classical ensemble of a skeleton clip (joint priors), and the one of `clip`.
  const EnsembleFiller& classical() const noexcept { return *classical_; }
  const EnsembleFiller& classical_for(const Motion& clip) const noexcept {
    return clip.skeleton.bones().empty() ? *classical_markers_ : *classical_;
  }
  // The networks' joints (the shipped BAN model's CMU-31 skeleton by default).
  const Skeleton& model_skeleton() const noexcept { return model_skeleton_; }

 private:
  std::shared_ptr<EnsembleFiller> ensemble_, classical_, classical_markers_;
  Skeleton model_skeleton_;
};

}  // namespace ban
