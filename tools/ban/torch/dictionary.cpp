// `ban dictionary --data DIR --out FILE.json`: SR-L1's pose dictionary from the train split of a
// manifest (as `ban eval` builds it), saved to ship beside a model (models/sr-l1-cmu31.json).
#include <fmt/core.h>

#include <memory>

#include "ban/error.hpp"
#include "ban/eval.hpp"
#include "ban/fill/sr_l1.hpp"
#include "../commands.hpp"
#include "../torch_commands.hpp"

namespace ban::cli {

namespace {

struct DictionaryArgs {
  std::string data, out;
  SrL1Options options;  // --atoms is its max_atoms
};

}  // namespace

void add_dictionary_command(CLI::App& app) {
  auto* cmd = add_torch_subcommand(app, "dictionary");
  auto a = std::make_shared<DictionaryArgs>();
  cmd->add_option("--data", a->data, "folder with manifest.tsv (or holding cmu/manifest.tsv)")->required();
  cmd->add_option("--out", a->out, "JSON file to write (atomically)")->required();
  cmd->add_option("--atoms", a->options.max_atoms, "poses kept (evenly spaced over the training frames)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  cmd->callback([a] {
    const SrL1Filler filler = sr_l1_from_manifest(a->data, a->options);
    filler.save_dictionary(a->out, "cm");
    fmt::print("wrote {} poses of {} joints (cm) to {}\n", filler.atoms(), filler.joint_names().size(), a->out);
  });
}

}  // namespace ban::cli
