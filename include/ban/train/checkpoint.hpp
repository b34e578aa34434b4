// A libban model file: one checkpoint container (ban/train/checkpoint_file.hpp) holding
//   "meta"      JSON: library version, architecture, model options, skeleton, fps, window,
//               preprocessing options, normaliser statistics, training metadata;
//   "weights"   the module's parameters and buffers (a torch archive);
//   "optimizer" and "trainer" (resumable training checkpoints only): Adam state and progress.
// Loading checks every part and refuses a truncated, corrupt, foreign or mismatched file with
// CheckpointError (or SkeletonError when the file is for another skeleton).
#pragma once

#include "ban/export.hpp"

#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "ban/nn/baselines.hpp"
#include "ban/nn/model.hpp"
#include "ban/nn/network.hpp"
#include "ban/preprocess.hpp"
#include "ban/skeleton.hpp"

namespace ban {

// Everything about a trained model except its weights.
struct BAN_API ModelInfo {
  // Which network the weights are for. Files written before the field existed hold BAN.
  Architecture architecture = Architecture::Ban;
  // BAN's options. For every architecture, options.input_size() is the features per frame and
  // options.window() the training window T (the recoverer cuts clips into windows of T).
  BanModelOptions options{93, 64};
  MaskedLSTMOptions lstm{93};  // architecture lstm
  WindowFCNNOptions fcnn{93};  // architecture fcnn
  Skeleton skeleton;
  double fps = 30.0;  // the model's frame rate (clips are resampled to it)
  PreprocessOptions preprocess;
  Normaliser normaliser;
  std::string library_version;       // filled in by save_checkpoint
  std::string training_json = "{}";  // free-form JSON object: data, steps, wall time, val RMSE
};

// Progress of a training run, for --resume.
struct BAN_API TrainingState {
  int64_t step = 0;
  double seconds = 0.0;  // training wall time so far
  double best_score = std::numeric_limits<double>::infinity();
  int64_t best_step = -1;
  std::string optimizer;           // serialized optimizer state (a torch archive)
  std::string config_json = "{}";  // the trainer options the run started with
};

// Writes atomically (temp file + rename). `state` adds the optimizer and trainer sections.
// The network's architecture must be info.architecture (ArgumentError otherwise).
BAN_API void save_checkpoint(const std::string& path, const ModelInfo& info, const Network& network,
                             const TrainingState* state = nullptr);
BAN_API void save_checkpoint(const std::string& path, const ModelInfo& info, BanModel& model,
                             const TrainingState* state = nullptr);

// A freshly initialised network of info.architecture with info's options.
BAN_API Network make_network(const ModelInfo& info);

struct BAN_API LoadedModel {
  ModelInfo info;
  Network network;          // any architecture, in eval() mode
  BanModel model{nullptr};  // the same module when the architecture is BAN, else null
  std::optional<TrainingState> state;
};

// When `expected` is given, the file's skeleton must have the same joint names in the same
// order (SkeletonError listing the differences otherwise).
BAN_API LoadedModel load_checkpoint(const std::string& path, const Skeleton* expected = nullptr);
// The same from bytes already in memory (`source` names them in errors).
BAN_API LoadedModel load_checkpoint_bytes(const std::string& bytes, const std::string& source,
                                          const Skeleton* expected = nullptr);

// BanModelOptions <-> JSON text (used by the checkpoint; exposed for tools).
BAN_API std::string model_options_to_json(const BanModelOptions& options);
BAN_API BanModelOptions model_options_from_json(const std::string& text, const std::string& source = {});

}  // namespace ban
