// `ban info FILE`: what a clip holds.
#include <fmt/core.h>

#include <filesystem>

#include "ban/convention.hpp"
#include "ban/io/c3d.hpp"
#include "ban/io/manifest.hpp"
#include "commands.hpp"

namespace ban::cli {

void add_info_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Describe a clip (AMC, BVH, CSV, C3D or TRC)");
  static std::string file, asf;
  cmd->add_option("FILE", file, "clip to read")->required();
  cmd->add_option("--asf", asf, "ASF skeleton for an AMC clip (default: <subject>.asf near the file)");
  cmd->callback([] {
    ban::io::LoadOptions options;
    options.asf = asf;
    const ban::Motion m = ban::io::read_motion(file, options);
    const std::size_t total = m.frames() * m.joints();
    const std::size_t seen = m.observed_count();
    fmt::print("file:      {}\n", file);
    fmt::print("frames:    {}\n", m.frames());
    fmt::print("fps:       {:g}\n", m.fps);
    fmt::print("duration:  {:.3f} s\n", m.frames() > 0 ? static_cast<double>(m.frames() - 1) / m.fps : 0.0);
    fmt::print("units:     {}{}\n", ban::to_string(m.unit),
               m.unit == ban::Unit::File && m.file_unit_metres > 0
                   ? fmt::format(" (1 unit = {:.6g} m)", m.file_unit_metres)
                   : std::string());
    fmt::print("observed:  {} of {} joint samples ({:.1f} %)\n", seen, total,
               total ? 100.0 * static_cast<double>(seen) / static_cast<double>(total) : 0.0);
    fmt::print("missing:   {} joint samples ({:.2f} %)\n", total - seen,
               total ? 100.0 * static_cast<double>(total - seen) / static_cast<double>(total) : 0.0);
    const std::string ext = std::filesystem::path(file).extension().string();
    const bool markers = ext == ".c3d" || ext == ".C3D" || ext == ".trc" || ext == ".TRC";
    if (ext == ".c3d" || ext == ".C3D") {
      const ban::io::c3d::File c = ban::io::c3d::File::read(file);
      fmt::print("c3d:       {}, {} storage, first frame {}, {} analog values per frame, manufacturer '{}'\n",
                 ban::io::c3d::to_string(c.parameters.processor), c.data.layout.is_float ? "float" : "integer",
                 c.first_frame, c.data.layout.analog, c.manufacturer);
    }
    if (markers) {
      fmt::print("markers:   {}\n", m.joints());
      for (std::size_t j = 0; j < m.joints(); ++j) {
        std::size_t seen_j = 0;
        for (std::size_t f = 0; f < m.frames(); ++f) seen_j += m.is_observed(f, j);
        fmt::print(
            "  {:3d} {:<24} missing {:.1f} %\n", j, m.skeleton.name(j),
            m.frames() ? 100.0 * static_cast<double>(m.frames() - seen_j) / static_cast<double>(m.frames()) : 0.0);
      }
      return;
    }
    fmt::print("joints:    {}\n", m.joints());
    const std::vector<ConventionMatch> ranked = rank_conventions(m.skeleton.names());
    if (!ranked.empty()) fmt::print("naming:    {}\n", describe(ranked.front()));
    for (std::size_t j = 0; j < m.joints(); ++j) {
      const int p = m.skeleton.parent(j);
      fmt::print("  {:3d} {:<16} parent {}\n", j, m.skeleton.name(j),
                 p < 0 ? std::string("-") : m.skeleton.name(static_cast<std::size_t>(p)));
    }
  });
}

}  // namespace ban::cli
