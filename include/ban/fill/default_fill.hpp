// The default fill `ban recover` uses: an EnsembleFiller (ban/fill/ensemble.hpp) over the shipped
// BAN model, the shipped masked-BiLSTM model, SR-L1 over the shipped pose dictionary, the local
// spline and linear interpolation, weighted per gap by their errors on probe gaps of the same clip.
// Torch-free header; the networks load when the filler is made.
#pragma once

#include <memory>
#include <string>

#include "ban/fill/ensemble.hpp"
#include "ban/recover.hpp"

namespace ban {

struct DefaultFillOptions {
  // The BAN member (model_path empty = the shipped models/ban-cmu31.pt, with its boundary blend).
  RecoverOptions ban;
  // The masked-BiLSTM member's model file; empty = the shipped models/baselines/lstm-cmu31.pt.
  std::string lstm_model;
  // SR-L1's pose dictionary (SrL1Filler::load_dictionary); empty = the shipped models/sr-l1-cmu31.json.
  std::string dictionary;
  EnsembleOptions ensemble;
};

// Member priors (EnsembleMember): expected RMSE against gap length, fitted on the val split. Throws IoError / CheckpointError / ParseError when a file cannot be loaded.
std::shared_ptr<EnsembleFiller> make_default_filler(const DefaultFillOptions& options = {});

}  // namespace ban
