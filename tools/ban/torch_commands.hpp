// The `ban` commands that need LibTorch (train, eval, bench, bench-recover, doctor, dictionary)
// are built into the module ban-torch-commands, which the torch-free `ban` executable loads
// only when one of them is asked for, so every other command starts without LibTorch.
#pragma once

#include <CLI/CLI.hpp>

namespace ban::cli {

struct TorchCommand {
  const char* name;
  const char* description;  // shown by `ban --help`
};

// The command named `name`, or nullptr when it is not one of the module's.
const TorchCommand* find_torch_command(const char* name);
// Adds the module's command `name` to `app` with its description from the one table both the
// executable (for --help) and the module use. std::logic_error for a name not in the table.
CLI::App* add_torch_subcommand(CLI::App& app, const char* name);
// Lists the module's commands in `app` (for --help) without loading the module.
void list_torch_commands(CLI::App& app);
// Loads the module (next to the executable: ../<libdir>/ban/, or $BAN_TOOL_MODULE) and runs
// `ban <command> ...` in it; returns the exit code. IoError naming the path when it cannot load.
int run_torch_commands(const TorchCommand& command, int argc, char** argv);

}  // namespace ban::cli
