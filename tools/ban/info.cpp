// `ban info FILE [--asf SKELETON.asf]`: what a clip holds: frames, rate, units, the share
// missing, the gap lengths, the model set `ban recover` would pick, and its markers or joints.
#include <fmt/core.h>

#include <array>
#include <filesystem>
#include <memory>

#include "ban/convention.hpp"
#include "ban/error.hpp"
#include "ban/fill/gap_policy.hpp"
#include "ban/io/c3d.hpp"
#include "ban/io/manifest.hpp"
#include "ban/recover/model_pick.hpp"
#include "commands.hpp"

namespace ban::cli {

namespace {

struct InfoArgs {
  std::string file;
  io::LoadOptions load;
};

double percent(std::size_t part, std::size_t whole) {
  return whole ? 100.0 * static_cast<double>(part) / static_cast<double>(whole) : 0.0;
}

void print_summary(const std::string& file, const Motion& m) {
  const std::size_t total = m.frames() * m.joints(), seen = m.observed_count();
  fmt::print("file:      {}\n", file);
  fmt::print("frames:    {}\n", m.frames());
  fmt::print("fps:       {:g}\n", m.fps);
  fmt::print("duration:  {:.3f} s\n", m.frames() > 0 ? static_cast<double>(m.frames() - 1) / m.fps : 0.0);
  fmt::print("units:     {}{}\n", to_string(m.unit),
             m.unit == Unit::File && m.file_unit_metres > 0 ? fmt::format(" (1 unit = {:.6g} m)", m.file_unit_metres)
                                                            : std::string());
  fmt::print("up axis:   {}\n", m.up == UpAxis::Unknown ? std::string("not stated") : to_string(m.up));
  fmt::print("observed:  {} of {} joint samples ({:.1f} %)\n", seen, total, percent(seen, total));
  fmt::print("missing:   {} joint samples ({:.2f} %)\n", total - seen, percent(total - seen, total));
}

// "a, b, c, ... (4 more)": the first `n` of `names`.
std::string first_names(const std::vector<std::string>& names, std::size_t n) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < n; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > n) out += fmt::format(", ... ({} more)", names.size() - n);
  return out;
}

// "gaps:      12 (lengths: up to 0.1 s 3, 0.1-0.5 s 6, ...)": every gap of every joint by length.
void print_gap_lengths(const Motion& m) {
  const std::vector<Gap> gaps = find_gaps(m);
  constexpr std::array<double, 4> edges{0.1, 0.5, 1.0, 2.0};
  constexpr std::array<const char*, 5> labels{"up to 0.1 s", "0.1-0.5 s", "0.5-1 s", "1-2 s", "over 2 s"};
  std::array<std::size_t, 5> count{};
  std::size_t longest = 0;
  for (const Gap& g : gaps) {
    const double seconds = static_cast<double>(g.length) / m.fps;
    std::size_t bin = 0;
    while (bin < edges.size() && seconds > edges[bin]) ++bin;
    ++count[bin];
    longest = std::max(longest, g.length);
  }
  std::string bins;
  for (std::size_t b = 0; b < count.size(); ++b) bins += fmt::format("{}{} {}", b ? ", " : "", labels[b], count[b]);
  if (gaps.empty()) {
    fmt::print("gaps:      none\n");
    return;
  }
  fmt::print("gaps:      {} (lengths: {}; longest {} frames, {:.2f} s)\n", gaps.size(), bins, longest,
             static_cast<double>(longest) / m.fps);
  std::vector<std::string> unseen;
  for (const Gap& g : gaps)
    if (g.length == m.frames()) unseen.push_back(m.skeleton.name(g.joint));
  if (unseen.empty()) return;
  fmt::print(
      "unseen:    {} never observed ({}); `ban recover` leaves them missing unless a model that knows them "
      "fills them\n",
      unseen.size(), first_names(unseen, 8));
}

void print_markers(const Motion& m) {
  fmt::print("markers:   {}\n", m.joints());
  for (std::size_t j = 0; j < m.joints(); ++j) {
    std::size_t seen = 0;
    for (std::size_t f = 0; f < m.frames(); ++f) seen += m.is_observed(f, j);
    fmt::print("  {:3d} {:<24} missing {:.1f} %\n", j, m.skeleton.name(j), percent(m.frames() - seen, m.frames()));
  }
}

void print_joints(const Motion& m) {
  fmt::print("joints:    {}\n", m.joints());
  const std::vector<ConventionMatch> ranked = rank_conventions(m.skeleton.names());
  if (!ranked.empty()) fmt::print("naming:    {}\n", describe(ranked.front()));
  for (std::size_t j = 0; j < m.joints(); ++j) {
    const int p = m.skeleton.parent(j);
    fmt::print("  {:3d} {:<16} parent {}\n", j, m.skeleton.name(j),
               p < 0 ? std::string("-") : m.skeleton.name(static_cast<std::size_t>(p)));
  }
}

// The installed model set `ban recover` would pick for the clip, and why (or why none fits).
void print_model_pick(const Motion& m) {
  try {
    fmt::print("model:     {}\n", pick_model(without_quantities(m), installed_models()).message);
  } catch (const Error& e) {
    fmt::print("model:     the installed models cannot be listed: {}\n", e.what());
  }
}

void run_info(const InfoArgs& a) {
  const Motion m = io::read_motion(a.file, a.load);
  print_summary(a.file, m);
  if (m.fps > 0) print_gap_lengths(m);
  std::string ext = std::filesystem::path(a.file).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".c3d") {
    const io::c3d::File c = io::c3d::File::read(a.file);
    fmt::print("c3d:       {}, {} storage, first frame {}, {} analog values per frame, manufacturer '{}'\n",
               io::c3d::to_string(c.parameters.processor), c.data.layout.is_float ? "float" : "integer", c.first_frame,
               c.data.layout.analog, c.manufacturer);
  }
  if (!m.quantities.empty()) {
    fmt::print(
        "not positions: {} points hold angles, forces, moments or powers (POINT:ANGLES, ...: {}); `ban "
        "recover` leaves them as they are\n",
        m.quantities.size(), first_names(m.quantities, 6));
  }
  print_model_pick(m);
  if (ext == ".c3d" || ext == ".trc")
    print_markers(m);
  else
    print_joints(m);
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Describe a clip (AMC, BVH, CSV, C3D or TRC)");
  auto a = std::make_shared<InfoArgs>();
  cmd->add_option("FILE", a->file, "clip to read")->required();
  cmd->add_option("--asf", a->load.asf, "ASF skeleton for an AMC clip (default: <subject>.asf near the file)");
  cmd->callback([a] { run_info(*a); });
}

}  // namespace ban::cli
