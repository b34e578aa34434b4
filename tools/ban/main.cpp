// `ban`: convert, inspect, damage, score and recover motion-capture clips. This executable links
// only libban_core: the commands here start without LibTorch (a network method of `recover`
// loads libban_torch on demand). The commands that train, evaluate or benchmark networks live
// in the module ban-torch-commands (tools/ban/torch/), loaded only when one of them is asked for.
#include <exception>
#include <iostream>
#include <string>

#include "ban/error.hpp"
#include "ban/version.hpp"
#include "commands.hpp"
#include "huge_pages.hpp"
#include "torch_commands.hpp"

namespace {

int run(int argc, char** argv) {
  if (argc > 1) {
    if (const ban::cli::TorchCommand* heavy = ban::cli::find_torch_command(argv[1])) {
      return ban::cli::run_torch_commands(*heavy, argc, argv);
    }
  }
  CLI::App app{"libban: recover missing joints in motion-capture data", "ban"};
  app.set_version_flag("--version", ban::version());
  app.require_subcommand(1);
  ban::cli::add_info_command(app);
  ban::cli::add_convert_command(app);
  ban::cli::add_corrupt_command(app);
  ban::cli::add_score_command(app);
  ban::cli::add_recover_command(app);
  ban::cli::add_strip_command(app);
  ban::cli::add_models_command(app);
  ban::cli::list_torch_commands(app);  // for --help; run_torch_commands runs them
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ban::cli::reexec_with_huge_pages(argv);
  ban::cli::pad_heap_top();
  try {
    return run(argc, argv);
  } catch (const ban::Error& e) {
    std::cerr << "ban: " << e.what() << "\n";
    return e.kind() == ban::ErrorKind::Argument ? 2 : 1;
  } catch (const std::exception& e) {
    std::cerr << "ban: unexpected error: " << e.what() << "\n";
    return 3;
  }
}
