// `ban corrupt IN --protocol random|long-gap|observed [--ratio R] [--seconds S] [--joint NAME]
//  --seed N -o OUT.csv|.trc|.c3d`: damage a clip with a named, seeded protocol (ban/masking.hpp).
#include <fmt/core.h>

#include <cctype>
#include <filesystem>
#include <memory>

#include "ban/error.hpp"
#include "ban/io/csv.hpp"
#include "ban/io/manifest.hpp"
#include "ban/masking.hpp"
#include "commands.hpp"

namespace ban::cli {

namespace {

struct CorruptArgs {
  std::string file, asf, protocol = "random", joint, out;
  double ratio = 0.0, seconds = 0.0;
  unsigned long long seed = 0;
};

// The protocol of --protocol, with --ratio, --seconds and --joint applied where they belong.
MaskProtocol protocol_of(const CorruptArgs& a, const CLI::Option* ratio, const CLI::Option* seconds,
                         const CLI::Option* joint) {
  MaskProtocol protocol = parse_mask_protocol(a.protocol);
  const bool full_spec = a.protocol.find(':') != std::string::npos;
  auto refuse = [&](const char* option) {
    throw ArgumentError(fmt::format("{} does not apply to --protocol {}", option, a.protocol));
  };
  if (ratio->count()) {
    if (protocol.kind != MaskProtocol::Kind::RandomJoints || full_spec) refuse("--ratio");
    protocol = parse_mask_protocol(fmt::format("random:{}", a.ratio));
  }
  if (seconds->count()) {
    if (protocol.kind != MaskProtocol::Kind::LongGap || full_spec) refuse("--seconds");
    if (!(a.seconds > 0.0)) throw ArgumentError("--seconds must be positive");
    protocol.seconds = a.seconds;
  }
  if (joint->count()) {
    if (protocol.kind != MaskProtocol::Kind::LongGap || (full_spec && !protocol.joint.empty())) refuse("--joint");
    protocol.joint = a.joint;
  }
  return protocol;
}

void run_corrupt(const CorruptArgs& a, const MaskProtocol& protocol) {
  io::LoadOptions options;
  options.asf = a.asf;
  // CSV keeps the units its header states (read_motion would convert them to options.unit).
  std::string ext = std::filesystem::path(a.file).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const Motion motion = ext == ".csv" ? io::read_csv(a.file) : io::read_motion(a.file, options);
  const Mask mask = make_mask(protocol, motion, static_cast<uint64_t>(a.seed));
  const Motion damaged = apply_mask(motion, mask);
  io::write_motion(damaged, a.out);  // by the extension; a C3D from a C3D is a rewrite of it
  const std::size_t total = motion.frames() * motion.joints();
  fmt::print("wrote {}: protocol {}, seed {}; {} of {} joint samples missing ({} removed now)\n", a.out,
             to_string(protocol), a.seed, total - damaged.observed_count(), total,
             motion.observed_count() - damaged.observed_count());
}

}  // namespace

void add_corrupt_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("corrupt",
                         "Remove joints from a clip with a seeded damage protocol; missing samples become empty "
                         "CSV cells, missing TRC cells or C3D residuals of -1");
  auto a = std::make_shared<CorruptArgs>();
  cmd->add_option("FILE", a->file, "clip to damage (CSV, AMC, BVH, C3D or TRC)")->required();
  cmd->add_option(
         "--protocol", a->protocol,
         "random | long-gap | observed, or a full spec such as random:0.2, long-gap:1.5:lhumerus, extremity:1, "
         "long-random:0.4 or limb:1 (a limb segment: every joint of a forearm and hand, a shin and foot, ...)")
      ->capture_default_str();
  auto* ratio = cmd->add_option("--ratio", a->ratio, "random: fraction of joints that lose gaps (default 0.4)");
  auto* seconds = cmd->add_option("--seconds", a->seconds, "long-gap: gap length in seconds (default 1.0)");
  auto* joint = cmd->add_option("--joint", a->joint, "long-gap: the joint to remove (default: a random one)");
  cmd->add_option("--seed", a->seed, "random seed (the same seed gives the same damage)")->required();
  cmd->add_option("--asf", a->asf, "ASF skeleton for an AMC clip (default: <subject>.asf near the file)");
  cmd->add_option("-o,--output", a->out, "CSV, TRC or C3D to write (by the extension)")->required();
  cmd->callback([a, ratio, seconds, joint] { run_corrupt(*a, protocol_of(*a, ratio, seconds, joint)); });
}

}  // namespace ban::cli
