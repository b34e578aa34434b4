// `ban strip TRUTH.csv DAMAGED.csv [--row LABEL=RECOVERED.csv]... -o STRIP.svg [--count N]`:
// skeleton poses side by side like the paper's Fig. 3 (truth, damaged, each recovery, with
// recovered joints in green); a PNG copy is written too when rsvg-convert is available.
#include <fmt/core.h>

#include <memory>

#include <algorithm>

#include "ban/error.hpp"
#include "ban/io/csv.hpp"
#include "ban/plot/svg.hpp"
#include "commands.hpp"

namespace ban::cli {

// The command's inputs (held by the command, not in statics).
struct StripArgs {
  std::string truth_file, damaged_file, out, skeleton_file, title;
  std::vector<std::string> rows;
  std::size_t count = plot::StripOptions{}.count;
};

void add_strip_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("strip", "Draw skeleton poses of truth, damaged and recovered clips as an SVG strip");
  auto a = std::make_shared<StripArgs>();
  cmd->add_option("TRUTH", a->truth_file, "ground-truth CSV")->required();
  cmd->add_option("DAMAGED", a->damaged_file, "damaged CSV (its missing cells are what was recovered)")->required();
  cmd->add_option("--row", a->rows, "LABEL=FILE.csv, one per recovered clip (repeatable)");
  cmd->add_option("-o,--output", a->out, "SVG to write")->required();
  cmd->add_option("--count", a->count, "poses per row")->capture_default_str();
  cmd->add_option("--skeleton", a->skeleton_file, "hierarchy (.asf/.bvh) when the joints are not CMU's");
  cmd->add_option("--title", a->title, "title above the strip");
  cmd->callback([a] {
    const Motion plain = io::read_csv(a->truth_file);
    const Skeleton skeleton = skeleton_for_csv(a->skeleton_file, plain);
    auto load = [&](const std::string& path) {
      Motion m = io::read_csv(path, &skeleton);
      if (m.frames() != plain.frames())
        throw DataError("has " + std::to_string(m.frames()) + " frames, the truth " + std::to_string(plain.frames()),
                        path);
      return m;
    };
    const Motion truth = load(a->truth_file);
    const Motion damaged = load(a->damaged_file);
    std::vector<std::uint8_t> missing(damaged.observed.size());
    for (std::size_t i = 0; i < missing.size(); ++i) missing[i] = damaged.observed[i] ? 0 : 1;
    std::vector<plot::StripRow> strip{{"ground truth", truth, {}}, {"damaged", damaged, {}}};
    for (const std::string& r : a->rows) {
      const auto eq = r.find('=');
      if (eq == std::string::npos || eq == 0) throw ArgumentError("--row must be LABEL=FILE.csv, got '" + r + "'");
      strip.push_back({r.substr(0, eq), load(r.substr(eq + 1)), missing});
    }
    // Show the stretch that was damaged (with a little context), where the differences are.
    plot::StripOptions options;
    options.count = a->count;
    options.title = a->title;
    const std::size_t F = truth.frames(), J = truth.joints();
    std::size_t first = F, last = 0;
    for (std::size_t i = 0; i < missing.size(); ++i) {
      if (!missing[i]) continue;
      first = std::min(first, i / J);
      last = std::max(last, i / J);
    }
    if (first < F && a->count > 0) {
      const std::size_t margin = (last - first) / 8 + 1;
      const std::size_t lo = first > margin ? first - margin : 0, hi = std::min(F - 1, last + margin);
      const std::size_t count = a->count;
      for (std::size_t k = 0; k < count; ++k)
        options.frames.push_back(lo + (count == 1 ? 0 : k * (hi - lo) / (count - 1)));
    }
    const std::string png = plot::write_svg(a->out, plot::skeleton_strip(strip, options));
    fmt::print("wrote {}{}\n", a->out, png.empty() ? std::string() : " and " + png);
  });
}

}  // namespace ban::cli
