// Subcommands of the `ban` command. Each add_*_command registers a CLI11 subcommand whose
// callback does the work; errors propagate as ban::Error and main() turns them into one line.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "ban/motion.hpp"

namespace ban::cli {

// A CSV carries no hierarchy: the bones come from `skeleton_file` (.asf or .bvh), else from the
// CMU hierarchy when every joint of `motion` has a CMU name, else there are none.
Skeleton skeleton_for_csv(const std::string& skeleton_file, const Motion& motion);

void add_info_command(CLI::App& app);
void add_models_command(CLI::App& app);
void add_convert_command(CLI::App& app);
void add_doctor_command(CLI::App& app);
void add_corrupt_command(CLI::App& app);
void add_score_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_bench_recover_command(CLI::App& app);
void add_recover_command(CLI::App& app);
void add_train_command(CLI::App& app);
void add_strip_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_dictionary_command(CLI::App& app);

}  // namespace ban::cli
