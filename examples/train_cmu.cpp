// Trains BAN's CPU preset on the CMU train split through the public API, in the same way as
// `ban train`. Usage: train_cmu [DATA_DIR] [OUT.pt] [MINUTES]
//   DATA_DIR defaults to $BAN_DATA_DIR or ../shared/data; OUT to ban-cmu31.pt; MINUTES to 60.
// Run it again with the same arguments to resume where it stopped (Ctrl-C saves and exits).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "ban/error.hpp"
#include "ban/io/manifest.hpp"
#include "ban/train/trainer.hpp"

int main(int argc, char** argv) {
  const std::string data = argc > 1 ? argv[1] : ban::io::default_data_dir();
  const std::string out = argc > 2 ? argv[2] : "ban-cmu31.pt";
  const double minutes = argc > 3 ? std::atof(argv[3]) : 60.0;

  ban::TrainerOptions options;
  options.data_dir(data)
      .out(out)
      .preset(ban::Preset::Cpu)  // hidden 128, input feeding: see docs/model.md
      .max_minutes(minutes)
      .log_path(out + ".log.jsonl")
      .resume(std::filesystem::exists(out + ".train"));
  try {
    const ban::TrainResult r = ban::train(options);
    std::printf("%s at step %lld; best mean validation RMSE %.2f cm (step %lld)\n",
                r.interrupted ? "interrupted" : "done", static_cast<long long>(r.step), r.best_score,
                static_cast<long long>(r.best_step));
  } catch (const ban::Error& e) {
    std::fprintf(stderr, "train_cmu: %s\n", e.what());
    return 1;
  }
  return 0;
}
