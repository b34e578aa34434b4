// `ban dictionary --data DIR --out FILE.json`: SR-L1's pose dictionary from the train split of a
// manifest (as `ban eval` builds it), saved to ship beside a model (models/sr-l1-cmu31.json).
#include <fmt/core.h>

#include "ban/error.hpp"
#include "ban/eval.hpp"
#include "ban/fill/sr_l1.hpp"
#include "../commands.hpp"
#include "../torch_commands.hpp"

namespace ban::cli {

void add_dictionary_command(CLI::App& app) {
  auto* cmd = add_torch_subcommand(app, "dictionary");
  static std::string data, out;
  static std::size_t atoms = SrL1Options{}.max_atoms;
  cmd->add_option("--data", data, "folder with manifest.tsv (or holding cmu/manifest.tsv)")->required();
  cmd->add_option("--out", out, "JSON file to write (atomically)")->required();
  cmd->add_option("--atoms", atoms, "poses kept (evenly spaced over the training frames)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  cmd->callback([] {
    SrL1Options o;
    o.max_atoms = atoms;
    const SrL1Filler filler = sr_l1_from_manifest(data, o);
    filler.save_dictionary(out, "cm");
    fmt::print("wrote {} poses of {} joints (cm) to {}\n", filler.atoms(), filler.joint_names().size(), out);
  });
}

}  // namespace ban::cli
