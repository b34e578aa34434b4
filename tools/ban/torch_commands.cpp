#include "torch_commands.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <filesystem>
#include <string>
#include <vector>

#include "ban/error.hpp"

#ifndef BAN_TOOL_MODULE_RELATIVE
#error "BAN_TOOL_MODULE_RELATIVE (the module's folder relative to the executable's) must be defined by the build"
#endif

namespace ban::cli {

namespace {

namespace fs = std::filesystem;

const TorchCommand kCommands[] = {
    {"doctor", "Report the BLAS library, thread policy and data folder"},
    {"bench", "Time BAN training/inference steps against a fused torch LSTM of the same size"},
    {"bench-recover", "Time recovery of a long damaged clip (frames/s, peak memory)"},
    {"train", "Train a BAN model (or a learned baseline) on a mocap manifest (resumable)"},
    {"eval", "Compare gap fillers on identical damage (Tables 1, 2 and Fig. 4 analogues)"},
    {"dictionary", "Build SR-L1's pose dictionary from a manifest's train split and save it"},
};

fs::path executable_dir() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : self.parent_path();
}

std::string module_path(std::vector<std::string>& tried) {
  if (const char* env = std::getenv("BAN_TOOL_MODULE"); env && *env) return env;
  const fs::path dir = executable_dir();
  for (const fs::path& candidate : {dir / BAN_TOOL_MODULE_RELATIVE / "ban-torch-commands.so",
                                    dir / ".." / "lib" / "ban" / "ban-torch-commands.so"}) {
    const fs::path p = candidate.lexically_normal();
    if (fs::exists(p)) return p.string();
    tried.push_back(p.string());
  }
  return {};
}

}  // namespace

const TorchCommand* find_torch_command(const char* name) {
  for (const TorchCommand& c : kCommands)
    if (std::strcmp(c.name, name) == 0) return &c;
  return nullptr;
}

CLI::App* add_torch_subcommand(CLI::App& app, const char* name) {
  const TorchCommand* c = find_torch_command(name);
  if (!c) throw std::logic_error(std::string("no torch command '") + name + "' in the table");
  return app.add_subcommand(c->name, c->description);
}

void list_torch_commands(CLI::App& app) {
  for (const TorchCommand& c : kCommands) app.add_subcommand(c.name, c.description)->allow_extras()->prefix_command();
}

int run_torch_commands(const TorchCommand& command, int argc, char** argv) {
  std::vector<std::string> tried;
  const std::string path = module_path(tried);
  if (path.empty()) {
    std::string list;
    for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t;
    throw IoError(std::string("'ban ") + command.name +
                  "' needs the module ban-torch-commands (LibTorch), not found (looked at " + list +
                  "); set BAN_TOOL_MODULE to its path");
  }
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    throw IoError(
        std::string("cannot load the module for 'ban ") + command.name + "': " + (why ? why : "unknown error"), path);
  }
  using Entry = int (*)(int, char**);
  auto entry = reinterpret_cast<Entry>(dlsym(handle, "ban_torch_commands_main"));
  if (!entry) throw IoError("the file is not libban's torch command module (no ban_torch_commands_main)", path);
  return entry(argc, argv);
}

}  // namespace ban::cli
