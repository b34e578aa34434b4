// `ban train --data DIR --out MODEL.pt [--architecture ban|lstm|fcnn] [--preset cpu|paper]
//            [--max-steps N] [--max-minutes M] [--log LOG.jsonl] [--resume] ...
//            [--world-size W --rank R --master ADDR:PORT] [--dist-timeout S] [--data-shards S]`
// Every option is bound to a field of one ban::TrainerOptions, so the defaults shown are the
// library's (no second copy here); enums are parsed by their to_string names.
#include <fmt/core.h>

#include <map>
#include <memory>

#include "ban/train/progress.hpp"
#include "ban/train/trainer.hpp"
#include "../commands.hpp"
#include "../torch_commands.hpp"

namespace ban::cli {

namespace {

// name -> value for every value of an enum, by its to_string.
template <typename E>
std::map<std::string, E> names_of(std::initializer_list<E> values) {
  std::map<std::string, E> out;
  for (E v : values) out.emplace(to_string(v), v);
  return out;
}

template <typename E>
void add_enum(CLI::App* cmd, const std::string& flag, E& field, std::initializer_list<E> values,
              const std::string& what) {
  using ban::to_string;
  using nn::to_string;
  std::string names;
  for (E v : values) names += (names.empty() ? "" : "|") + std::string(to_string(v));
  cmd->add_option(flag, field, what + " (default: " + to_string(field) + ")")
      ->transform(CLI::CheckedTransformer(names_of(values)).description(""))
      ->option_text(names);
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto* cmd = add_torch_subcommand(app, "train");
  auto o = std::make_shared<TrainerOptions>();
  cmd->add_option("--data", o->data_dir(), "folder with manifest.tsv (or holding cmu/manifest.tsv)")->required();
  cmd->add_option("--manifest", o->manifests(),
                  "manifest file (or folder: its manifest*.tsv) to read instead of manifest.tsv, relative to the data "
                  "folder; repeatable, e.g. --manifest manifest.tsv --manifest manifest-extra.tsv");
  cmd->add_option("--out", o->out(), "model file to write (best by validation); MODEL.pt.train is the resumable state")
      ->required();
  add_enum(cmd, "--architecture", o->architecture(), {Architecture::Ban, Architecture::Lstm, Architecture::Fcnn},
           "ban, or a learned baseline: lstm (masked bidirectional LSTM), fcnn (window FCNN); see docs/baselines.md");
  add_enum(cmd, "--preset", o->preset(), {Preset::Cpu, Preset::Paper, Preset::Tiny},
           "network sizes: cpu, paper or tiny");
  cmd->add_option("--max-steps", o->max_steps(), "stop after this many steps in total (0 = no limit)");
  cmd->add_option("--max-minutes", o->max_minutes(), "stop after this many minutes of this run (0 = no limit)");
  cmd->add_option("--log", o->log_path(), "JSONL log (appended)");
  cmd->add_flag("--resume", o->resume(), "continue from MODEL.pt.train");
  cmd->add_option("--init", o->init(),
                  "fine-tune: start from this model file's weights and options (fresh optimizer and step count)");
  cmd->add_option("--seed", o->seed(), "seed for batches, masks and dropout")->capture_default_str();
  cmd->add_option("--batch", o->batch_size(), "windows per batch (per rank in a data-parallel run)")
      ->capture_default_str();
  cmd->add_option("--lr", o->learning_rate(), "Adam learning rate")->capture_default_str();
  cmd->add_option("--fps", o->fps(), "model frame rate")->capture_default_str();
  cmd->add_option("--window", o->window(), "window length T in frames")->capture_default_str();
  cmd->add_option("--stride", o->stride(), "stride between training windows")->capture_default_str();
  cmd->add_option("--hidden", o->hidden_size(),
                  "hidden units per direction (fcnn: per hidden layer; 0 = the preset's)");
  cmd->add_option("--dropout", o->dropout(), "dropout probability (default: the preset's; BAN 0.4 as in the paper)")
      ->check(CLI::Range(0.0, 0.95));
  cmd->add_option("--frames", o->frames(), "fcnn: frames per network window (0 = the preset's, 64)");
  add_enum(cmd, "--input-feeding", o->input_feeding(),
           {nn::InputFeeding::Attended, nn::InputFeeding::AttendedAndCurrent},
           "attended (the paper) or attended_and_current");
  add_enum(cmd, "--input-fill", o->input_fill(), {nn::InputFill::Linear, nn::InputFill::Zeros},
           "what the network sees at missing entries: linear or zeros (the paper)");
  cmd->add_option("--rotate", o->rotate_probability(),
                  "probability that a training window is turned by a random 3-D rotation (upside down too)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--extremity-share", o->extremity_share(),
                  "share of one-joint training gaps on knees, ankles, elbows and wrists (negative = any joint alike)")
      ->check(CLI::Range(-1.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--limb-share", o->limb_share(),
                  "share of one-joint training gaps that take a whole limb segment (the joint and every joint below "
                  "it, e.g. forearm and hand) instead")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_flag_callback(
      "--pose-prior", [o] { o->pose_prior(true); },
      "BAN: also feed the per-frame Gaussian pose prior's estimate of the missing joints (fitted on the training "
      "frames) and correct it; with --init, widens the model (new weights and the output layer at 0)");
  cmd->add_flag_callback(
      "--no-mirror", [o] { o->mirror(false); }, "no left/right mirroring augmentation");
  cmd->add_flag_callback(
      "--no-mask-input", [o] { o->mask_as_input(false); }, "do not feed the mask as input channels");
  cmd->add_flag_callback(
      "--no-residual", [o] { o->residual(false); }, "reconstruct missing entries from the network alone (the paper)");
  cmd->add_option("--val-every", o->val_every(), "steps between validations")->capture_default_str();
  cmd->add_option("--checkpoint-seconds", o->checkpoint_seconds(), "seconds between resumable checkpoints")
      ->capture_default_str();
  DistributedOptions& d = o->distributed();
  cmd->add_option("--world-size", d.world_size(),
                  "processes in a data-parallel run (default: WORLD_SIZE or SLURM_NTASKS, else 1)");
  cmd->add_option("--rank", d.rank(), "this process's rank in [0, world size) (default: RANK or SLURM_PROCID)");
  cmd->add_option("--master", d.master(), "ADDR:PORT of rank 0's store (default: MASTER_ADDR:MASTER_PORT)");
  cmd->add_option("--dist-timeout", d.timeout_seconds(),
                  "seconds a rank waits for the others before failing with the name of the one missing")
      ->capture_default_str();
  cmd->add_option("--data-shards", o->data_shards(),
                  "shards the training clips are dealt to, a multiple of the world size (default: the world size)");
  cmd->callback([o] {
    const TrainResult r = train(*o);
    if (r.rank > 0) {
      fmt::print("rank {} of {} {} at step {} (rank 0 validates and writes the model, state and log)\n", r.rank,
                 r.world_size, r.interrupted ? "interrupted" : "stopped", r.step);
      return;
    }
    std::string val;
    for (const auto& [k, v] : r.last_validation) val += fmt::format(" {}={:.2f}", k, v);
    fmt::print("{} at step {} after {}; best mean val RMSE {:.3f} cm at step {}; last val (cm):{}\n",
               r.interrupted ? "interrupted" : "stopped", r.step, format_duration(r.seconds), r.best_score, r.best_step,
               val);
    fmt::print("model: {}  resumable state: {}.train\n", o->out(), o->out());
  });
}

}  // namespace ban::cli
