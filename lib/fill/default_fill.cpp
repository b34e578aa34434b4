#include "ban/fill/default_fill.hpp"

#include "ban/fill/interpolate.hpp"
#include "ban/fill/sr_l1.hpp"

namespace ban {

std::shared_ptr<EnsembleFiller> make_default_filler(const DefaultFillOptions& options) {
  std::vector<EnsembleMember> members;
  members.push_back({std::make_shared<Recoverer>(options.ban), 1.0, "ban"});
  RecoverOptions lstm = options.ban;
  lstm.model_path = options.lstm_model.empty() ? Recoverer::shipped_model_path("baselines/lstm-cmu31.pt") : options.lstm_model;
  members.push_back({std::make_shared<Recoverer>(lstm), 1.0, "lstm"});
  SrL1Options sr;
  sr.match_scale = true;
  const std::string dictionary =
      options.dictionary.empty() ? Recoverer::shipped_model_path("sr-l1-cmu31.json") : options.dictionary;
  members.push_back({std::make_shared<SrL1Filler>(SrL1Filler::load_dictionary(dictionary, sr)), 1.0, "sr-l1"});
  members.push_back({std::make_shared<SplineFiller>(), 0.2, "spline"});
  members.push_back({std::make_shared<SplineFiller>(SplineOptions{0}), 0.1, "spline-global"});
  members.push_back({std::make_shared<LinearFiller>(), 0.2, "linear"});
  return std::make_shared<EnsembleFiller>(std::move(members), options.ensemble, "ensemble");
}

}  // namespace ban
