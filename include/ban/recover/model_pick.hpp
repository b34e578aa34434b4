// The right model for a clip, picked by itself: every installed model set (a BAN model file
// `ban-<tag>.pt`, with the default fill's other members beside it when present:
// `baselines/lstm-<tag>.pt` and `sr-l1-<tag>.json`), and the one whose skeleton a clip fits.
// Torch-free: the joints come from the model file's meta section, no network is loaded.
#pragma once

#include "ban/export.hpp"

#include <optional>
#include <string>
#include <vector>

#include "ban/motion.hpp"
#include "ban/skeleton.hpp"

namespace ban {

// A model file's card, MODEL.card.json beside MODEL.pt: what `ban models` shows and what a set's
// default fill takes from it. Empty strings and false where the card (or the field) is absent.
struct BAN_API ModelCard {
  std::string file;  // the card's path, or empty when the model has none
  std::string name, data, licence, held_out;
  // The default fill's members for this set also include SR-L1, PCA and LRMC over the clip's own
  // frames (DefaultFiller), chosen on the set's own validation split: on for the Bandai Namco set
  // (val sum 27.9 -> 20.3 cm), off for CMU-31 (its val sum 8.58 -> 8.9-9.5).
  bool clip_fills = false;
  // The BAN member's prior in the set's default fill (EnsembleMember: expected RMSE in metres =
  // ban_prior_metres + ban_prior_metres_per_second * gap seconds), fitted on the set's own
  // validation split; card field "ban_prior": [metres, metres per second]. Absent: 0.034 and
  // 0.023, the CMU-31 BAN's before the pose prior (session 10).
  double ban_prior_metres = 0.034, ban_prior_metres_per_second = 0.023;
};

// The card of model file `model_path` (its extension replaced by .card.json); an empty card when
// there is none. ParseError naming the card when it is not a JSON object, a text field is not a
// string, "clip_fills" is not true or false, or "ban_prior" is not two finite numbers >= 0 (the
// first > 0).
BAN_API ModelCard read_model_card(const std::string& model_path);

struct BAN_API InstalledModel {
  std::string tag;         // "cmu31" for ban-cmu31.pt
  std::string ban;         // the BAN model file
  std::string lstm;        // baselines/lstm-<tag>.pt, or empty when not installed
  std::string dictionary;  // sr-l1-<tag>.json, or empty when not installed
  Skeleton skeleton;       // the model's joints and parents, in its order
  double fps = 0.0;
  ModelCard card;  // the model file's card, <file stem>.card.json (read_model_card)
};

// The model set of one BAN model file `ban-<tag>.pt` (its members looked up beside it as above;
// a file of another name has tag "" and no members beside it), with its card (MODEL.card.json,
// read whatever the file's name: before session 20 a file not named ban-<tag>.pt lost its card).
// CheckpointError / IoError naming the file when it cannot be read; ParseError from
// read_model_card.
BAN_API InstalledModel describe_model_file(const std::string& path);
// The tag of a model file's name: "cmu31" for ".../ban-cmu31.pt", "" for any other name.
BAN_API std::string model_tag(const std::string& path);

// The model sets in `dirs` (each a models folder, searched in order; a tag found twice keeps the
// first); no dirs = the shipped folder (share/ban/models next to libban_core) and its markers/
// subfolder (the marker models), then every folder of $BAN_MODEL_PATH (':'-separated). A missing
// folder is skipped; an unreadable model file is a CheckpointError or IoError naming it.
BAN_API std::vector<InstalledModel> installed_models(const std::vector<std::string>& dirs = {});

struct BAN_API ModelPick {
  std::optional<InstalledModel> model;  // none: no installed model fits the clip
  bool by_convention = false;           // picked through the naming convention (ban/convention.hpp)
  std::string message;                  // which model and why, or why none fits
};

// The first model whose joints are the clip's (same names, same order); else the first the clip
// maps onto through its naming convention with bone lengths that fit (map_onto_model); else none,
// with the closest model and what did not match.
BAN_API ModelPick pick_model(const Motion& clip, const std::vector<InstalledModel>& models);

}  // namespace ban
