// Helpers shared by the subcommands.
#include <algorithm>
#include <cctype>
#include <filesystem>

#include "ban/cmu_skeleton.hpp"
#include "ban/error.hpp"
#include "ban/io/asf_amc.hpp"
#include "ban/io/bvh.hpp"
#include "commands.hpp"

namespace ban::cli {

// The bones come from --skeleton, else from the CMU hierarchy when every CSV joint has a CMU
// name, else there are none (bone-length errors are then not available).
Skeleton skeleton_for_csv(const std::string& skeleton_file, const Motion& truth) {
  if (!skeleton_file.empty()) {
    std::string ext = std::filesystem::path(skeleton_file).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".asf") return io::read_asf(skeleton_file).skeleton;
    if (ext == ".bvh") return io::read_bvh(skeleton_file).skeleton;
    throw ArgumentError("--skeleton must be an .asf or .bvh file, got '" + skeleton_file + "'");
  }
  for (const std::string& name : truth.skeleton.names()) {
    if (!cmu_skeleton().find(name)) return truth.skeleton;
  }
  return cmu_skeleton();
}

}  // namespace ban::cli
