// The module ban-torch-commands: the `ban` commands that need LibTorch. The torch-free `ban`
// executable loads it and calls ban_torch_commands_main with its own argc/argv; ban::Error
// exceptions propagate back to the executable's main, which reports them.
#include "../commands.hpp"
#include "../torch_commands.hpp"

#include "ban/version.hpp"

extern "C" __attribute__((visibility("default"))) int ban_torch_commands_main(int argc, char** argv) {
  CLI::App app{"libban: recover missing joints in motion-capture data", "ban"};
  app.set_version_flag("--version", ban::version());
  app.require_subcommand(1);
  ban::cli::add_doctor_command(app);
  ban::cli::add_bench_command(app);
  ban::cli::add_bench_recover_command(app);
  ban::cli::add_train_command(app);
  ban::cli::add_eval_command(app);
  ban::cli::add_dictionary_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return 0;
}
