#include "ban/fill/default_fill.hpp"

#include "ban/fill/interpolate.hpp"
#include "ban/fill/lrmc.hpp"
#include "ban/fill/pca.hpp"
#include "ban/fill/sr_l1.hpp"

namespace ban {

DefaultFiller::DefaultFiller(const DefaultFillOptions& options) {
  // Priors: RMSE = a + b * gap seconds, least-squares fits to the pooled RMSE of each method on
  // one-joint and extremity gaps of 0.5-2 s on the val split (docs/model.md, "The default fill").
  std::vector<EnsembleMember> members;
  auto ban = std::make_shared<Recoverer>(options.ban);
  model_skeleton_ = ban->skeleton();
  members.emplace_back(ban, 0.034, 0.023, "ban");
  RecoverOptions lstm = options.ban;
  lstm.model_path =
      options.lstm_model.empty() ? Recoverer::shipped_model_path("baselines/lstm-cmu31.pt") : options.lstm_model;
  members.emplace_back(std::make_shared<Recoverer>(lstm), 0.036, 0.012, "lstm");
  SrL1Options sr;
  sr.match_scale = true;
  const std::string dictionary =
      options.dictionary.empty() ? Recoverer::shipped_model_path("sr-l1-cmu31.json") : options.dictionary;
  members.emplace_back(std::make_shared<SrL1Filler>(SrL1Filler::load_dictionary(dictionary, sr)), 0.028, 0.004,
                       "sr-l1");
  members.emplace_back(std::make_shared<SplineFiller>(), 0.018, 0.136, "spline");
  members.emplace_back(std::make_shared<SplineFiller>(SplineOptions{0}), 0.018, 0.136, "spline-global");
  members.emplace_back(std::make_shared<LinearFiller>(), 0.021, 0.128, "linear");
  ensemble_ = std::make_shared<EnsembleFiller>(std::move(members), options.ensemble, "ensemble");
  // Without a model for the clip: the fillers that need none. Priors are rough guesses (no
  // marker validation data was used); the probes decide wherever they can be placed.
  std::vector<EnsembleMember> classical;
  classical.emplace_back(std::make_shared<SrL1Filler>(), 0.03, 0.01, "sr-l1");
  classical.emplace_back(std::make_shared<PcaFiller>(), 0.04, 0.04, "pca");
  classical.emplace_back(std::make_shared<LrmcFiller>(), 0.04, 0.04, "lrmc");
  classical.emplace_back(std::make_shared<SplineFiller>(), 0.018, 0.136, "spline");
  classical.emplace_back(std::make_shared<SplineFiller>(SplineOptions{0}), 0.018, 0.136, "spline-global");
  classical.emplace_back(std::make_shared<LinearFiller>(), 0.021, 0.128, "linear");
  classical_ = std::make_shared<EnsembleFiller>(std::move(classical), options.ensemble, "classical");
}

Motion DefaultFiller::fill(const Motion& damaged, std::vector<EnsembleGap>* report,
                           std::vector<double>* member_seconds) const {
  if (!fits_model(damaged)) return classical_->fill(damaged, report, member_seconds);
  if (!damaged.skeleton.bones().empty()) return ensemble_->fill(damaged, report, member_seconds);
  Motion adopted = damaged;
  adopted.skeleton = model_skeleton_;
  Motion out = ensemble_->fill(adopted, report, member_seconds);
  out.skeleton = damaged.skeleton;
  return out;
}

}  // namespace ban
