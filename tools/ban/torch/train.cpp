// `ban train --data DIR --out MODEL.pt [--architecture ban|lstm|fcnn] [--preset cpu|paper]
//            [--max-steps N] [--max-minutes M] [--log LOG.jsonl] [--resume]`
#include <fmt/core.h>

#include "ban/train/progress.hpp"
#include "ban/train/trainer.hpp"
#include "../commands.hpp"

namespace ban::cli {

void add_train_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "Train a BAN model (or a learned baseline) on a mocap manifest (resumable)");
  static TrainerOptions o;
  static std::string init, data, out, architecture = "ban", preset = "cpu", log, feeding = "attended_and_current",
                                      fill = "linear";
  static int64_t max_steps = 0, batch = 32, window = 128, stride = 16, hidden = 0, frames = 0, val_every = 250;
  static double max_minutes = 0, fps = 30, lr = 1e-3, checkpoint_seconds = 120, dropout = -1, rotate = 0,
                extremity = -1;
  static uint64_t seed = 1;
  static bool resume = false, no_mirror = false, no_mask_input = false, no_residual = false;
  cmd->add_option("--data", data, "folder with manifest.tsv (or holding cmu/manifest.tsv)")->required();
  static std::vector<std::string> manifests;
  cmd->add_option(
      "--manifest", manifests,
      "manifest file (or folder: its manifest*.tsv) to read instead of manifest.tsv, "
      "relative to the data folder; repeatable, e.g. --manifest manifest.tsv --manifest manifest-extra.tsv");
  cmd->add_option("--out", out, "model file to write (best by validation); MODEL.pt.train is the resumable state")
      ->required();
  cmd->add_option(
         "--architecture", architecture,
         "ban, or a learned baseline: lstm (masked bidirectional LSTM), fcnn (window FCNN); see docs/baselines.md")
      ->capture_default_str();
  cmd->add_option("--preset", preset, "cpu or paper")->capture_default_str();
  cmd->add_option("--max-steps", max_steps, "stop after this many steps in total (0 = no limit)");
  cmd->add_option("--max-minutes", max_minutes, "stop after this many minutes of this run (0 = no limit)");
  cmd->add_option("--log", log, "JSONL log (appended)");
  cmd->add_flag("--resume", resume, "continue from MODEL.pt.train");
  cmd->add_option("--init", init,
                  "fine-tune: start from this model file's weights and options (fresh optimizer and step count)");
  cmd->add_option("--seed", seed, "seed for batches, masks and dropout")->capture_default_str();
  cmd->add_option("--batch", batch, "windows per batch")->capture_default_str();
  cmd->add_option("--lr", lr, "Adam learning rate")->capture_default_str();
  cmd->add_option("--fps", fps, "model frame rate")->capture_default_str();
  cmd->add_option("--window", window, "window length T in frames")->capture_default_str();
  cmd->add_option("--stride", stride, "stride between training windows")->capture_default_str();
  cmd->add_option("--hidden", hidden, "hidden units per direction (fcnn: per hidden layer; 0 = the preset's)");
  cmd->add_option("--dropout", dropout, "dropout probability (default: the preset's; BAN 0.4 as in the paper)")
      ->check(CLI::Range(0.0, 0.95));
  cmd->add_option("--frames", frames, "fcnn: frames per network window (0 = the preset's, 64)");
  cmd->add_option("--input-feeding", feeding, "attended (paper) or attended_and_current")->capture_default_str();
  cmd->add_option("--input-fill", fill, "what the network sees at missing entries: linear or zeros (paper)")
      ->capture_default_str();
  cmd->add_option("--rotate", rotate,
                  "probability that a training window is turned by a random 3-D rotation (upside down too)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--extremity-share", extremity,
                  "share of one-joint training gaps on knees, ankles, elbows and wrists (negative = any joint alike)")
      ->check(CLI::Range(-1.0, 1.0))
      ->capture_default_str();
  cmd->add_flag("--no-mirror", no_mirror, "no left/right mirroring augmentation");
  cmd->add_flag("--no-mask-input", no_mask_input, "do not feed the mask as input channels");
  cmd->add_flag("--no-residual", no_residual, "reconstruct missing entries from the network alone (the paper)");
  cmd->add_option("--val-every", val_every, "steps between validations")->capture_default_str();
  cmd->add_option("--checkpoint-seconds", checkpoint_seconds, "seconds between resumable checkpoints")
      ->capture_default_str();
  cmd->callback([] {
    o.data_dir(data)
        .out(out)
        .architecture(architecture)
        .preset(preset)
        .max_steps(max_steps)
        .max_minutes(max_minutes)
        .log_path(log)
        .resume(resume)
        .init(init)
        .seed(seed)
        .batch_size(batch)
        .learning_rate(lr)
        .fps(fps)
        .window(window)
        .stride(stride)
        .hidden_size(hidden)
        .dropout(dropout)
        .frames(frames)
        .input_feeding(feeding)
        .input_fill(fill)
        .mirror(!no_mirror)
        .rotate_probability(rotate)
        .extremity_share(extremity)
        .mask_as_input(!no_mask_input)
        .residual(!no_residual)
        .val_every(val_every)
        .checkpoint_seconds(checkpoint_seconds);
    o.manifests(manifests);
    const TrainResult r = train(o);
    std::string val;
    for (const auto& [k, v] : r.last_validation) val += fmt::format(" {}={:.2f}", k, v);
    fmt::print("{} at step {} after {}; best mean val RMSE {:.3f} cm at step {}; last val (cm):{}\n",
               r.interrupted ? "interrupted" : "stopped", r.step, format_duration(r.seconds), r.best_score, r.best_step,
               val);
    fmt::print("model: {}  resumable state: {}.train\n", out, out);
  });
}

}  // namespace ban::cli
