// `ban corrupt IN --protocol random|long-gap|observed [--ratio R] [--seconds S] [--joint NAME]
//  --seed N -o OUT.csv`: damage a clip with a named, seeded protocol (ban/masking.hpp).
#include <fmt/core.h>

#include <cctype>
#include <filesystem>

#include "ban/error.hpp"
#include "ban/io/csv.hpp"
#include "ban/io/manifest.hpp"
#include "ban/masking.hpp"
#include "commands.hpp"

namespace ban::cli {

void add_corrupt_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "corrupt", "Remove joints from a clip with a seeded damage protocol; missing cells become empty CSV cells");
  static std::string file, asf, protocol_text = "random", joint, out;
  static double ratio = 0.0, seconds = 0.0;
  static unsigned long long seed = 0;
  cmd->add_option("FILE", file, "clip to damage (CSV, AMC or BVH)")->required();
  cmd->add_option("--protocol", protocol_text,
                  "random | long-gap | observed, or a full spec such as random:0.2 or long-gap:1.5:lhumerus")
      ->capture_default_str();
  auto* ratio_opt = cmd->add_option("--ratio", ratio, "random: fraction of joints that lose gaps (default 0.4)");
  auto* seconds_opt = cmd->add_option("--seconds", seconds, "long-gap: gap length in seconds (default 1.0)");
  auto* joint_opt = cmd->add_option("--joint", joint, "long-gap: the joint to remove (default: a random one)");
  cmd->add_option("--seed", seed, "random seed (the same seed gives the same damage)")->required();
  cmd->add_option("--asf", asf, "ASF skeleton for an AMC clip (default: <subject>.asf near the file)");
  cmd->add_option("-o,--output", out, "CSV to write")->required();
  cmd->callback([ratio_opt, seconds_opt, joint_opt] {
    MaskProtocol protocol = parse_mask_protocol(protocol_text);
    const bool full_spec = protocol_text.find(':') != std::string::npos;
    auto refuse = [&](const char* option) {
      throw ArgumentError(fmt::format("{} does not apply to --protocol {}", option, protocol_text));
    };
    if (ratio_opt->count()) {
      if (protocol.kind != MaskProtocol::Kind::RandomJoints || full_spec) refuse("--ratio");
      protocol = parse_mask_protocol(fmt::format("random:{}", ratio));
    }
    if (seconds_opt->count()) {
      if (protocol.kind != MaskProtocol::Kind::LongGap || full_spec) refuse("--seconds");
      if (!(seconds > 0.0)) throw ArgumentError("--seconds must be positive");
      protocol.seconds = seconds;
    }
    if (joint_opt->count()) {
      if (protocol.kind != MaskProtocol::Kind::LongGap || (full_spec && !protocol.joint.empty())) refuse("--joint");
      protocol.joint = joint;
    }
    io::LoadOptions options;
    options.asf = asf;
    // CSV keeps the units its header states (read_motion would convert them to options.unit).
    std::string ext = std::filesystem::path(file).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const Motion motion = ext == ".csv" ? io::read_csv(file) : io::read_motion(file, options);
    const Mask mask = make_mask(protocol, motion, static_cast<uint64_t>(seed));
    const Motion damaged = apply_mask(motion, mask);
    io::write_csv(damaged, out);
    const std::size_t total = motion.frames() * motion.joints();
    fmt::print("wrote {}: protocol {}, seed {}; {} of {} joint samples missing ({} removed now)\n", out,
               to_string(protocol), seed, total - damaged.observed_count(), total,
               motion.observed_count() - damaged.observed_count());
  });
}

}  // namespace ban::cli
