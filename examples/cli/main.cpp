// `ban`: convert, inspect, damage, score and (with a model) recover motion-capture clips.
#include <exception>
#include <iostream>

#include "ban/error.hpp"
#include "ban/version.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"libban: recover missing joints in motion-capture data", "ban"};
  app.set_version_flag("--version", ban::version());
  app.require_subcommand(1);
  ban::cli::add_info_command(app);
  ban::cli::add_convert_command(app);
  ban::cli::add_doctor_command(app);
  ban::cli::add_corrupt_command(app);
  ban::cli::add_score_command(app);
  ban::cli::add_bench_command(app);
  ban::cli::add_bench_recover_command(app);
  ban::cli::add_recover_command(app);
  ban::cli::add_train_command(app);
  ban::cli::add_strip_command(app);
  ban::cli::add_eval_command(app);
  ban::cli::add_dictionary_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const ban::Error& e) {
    std::cerr << "ban: " << e.what() << "\n";
    return e.kind() == ban::ErrorKind::Argument ? 2 : 1;
  } catch (const std::exception& e) {
    std::cerr << "ban: unexpected error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
