#include "ban/io/manifest.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <unordered_map>

#include "ban/convention.hpp"
#include "ban/error.hpp"
#include "ban/io/asf_amc.hpp"
#include "ban/io/bvh.hpp"
#include "ban/io/c3d.hpp"
#include "ban/io/csv.hpp"
#include "text.hpp"

namespace ban::io {

namespace fs = std::filesystem;
using detail::quote;

namespace {

void split_tabs(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t tab = line.find('\t', start);
    if (tab == std::string_view::npos) {
      out.push_back(line.substr(start));
      return;
    }
    out.push_back(line.substr(start, tab - start));
    start = tab + 1;
  }
}

}  // namespace

Manifest read_manifest(const std::string& dir) {
  Manifest manifest = read_manifest_file((fs::path(dir) / "manifest.tsv").string());
  manifest.root = dir;
  return manifest;
}

Manifest read_manifest_file(const std::string& path) {
  const std::string bytes = detail::read_file_bytes(path);
  detail::LineCursor cur(bytes, path);
  Manifest manifest;
  const fs::path folder = fs::path(path).parent_path();
  manifest.root = folder.empty() ? "." : folder.string();

  static const char* const kRequired[] = {"path",   "clip",  "activity", "frames",  "fps",
                                          "joints", "split", "format",   "subject", "skeleton"};
  enum Col { Path, Clip, Activity, Frames, Fps, Joints, Split, Format, Subject, SkeletonCol, kCount };
  std::size_t col[kCount];
  std::size_t unit_col = 0;  // optional column; == columns when absent
  std::size_t columns = 0;
  bool have_header = false;
  std::vector<std::string_view> cells;
  std::string_view line;
  while (cur.next(line)) {
    if (detail::trim(line).empty() || line.front() == '#') continue;
    split_tabs(line, cells);
    auto fail = [&](const std::string& m) -> void { throw ParseError(m, path, cur.line_number()); };
    if (!have_header) {
      have_header = true;
      columns = cells.size();
      for (int k = 0; k < kCount; ++k) {
        col[k] = columns;
        for (std::size_t c = 0; c < columns; ++c) {
          if (cells[c] == kRequired[k]) {
            if (col[k] != columns) fail(std::string("column '") + kRequired[k] + "' appears twice in the header");
            col[k] = c;
          }
        }
        if (col[k] == columns) fail(std::string("header has no '") + kRequired[k] + "' column");
      }
      unit_col = static_cast<std::size_t>(std::find(cells.begin(), cells.end(), "unit") - cells.begin());
      continue;
    }
    if (cells.size() != columns) {
      fail("row has " + std::to_string(cells.size()) + " fields, the header has " + std::to_string(columns));
    }
    ManifestEntry e;
    e.path = std::string(cells[col[Path]]);
    e.clip = std::string(cells[col[Clip]]);
    e.activity = std::string(cells[col[Activity]]);
    e.split = std::string(cells[col[Split]]);
    e.format = std::string(cells[col[Format]]);
    e.subject = std::string(cells[col[Subject]]);
    e.skeleton = std::string(cells[col[SkeletonCol]]);
    e.manifest = path;
    e.line = cur.line_number();
    if (unit_col < columns && !cells[unit_col].empty()) {
      try {
        e.unit = parse_unit(cells[unit_col]);
      } catch (const ArgumentError& err) {
        fail(err.message());
      }
    }
    long joints = 0;
    if (e.path.empty()) fail("empty path");
    if (!detail::parse_long(cells[col[Frames]], e.frames) || e.frames <= 0) {
      fail("frames must be a positive integer, got " + quote(cells[col[Frames]]));
    }
    if (!detail::parse_double(cells[col[Fps]], e.fps) || !(e.fps > 0.0) || !std::isfinite(e.fps)) {
      fail("fps must be a positive number, got " + quote(cells[col[Fps]]));
    }
    if (!detail::parse_long(cells[col[Joints]], joints) || joints <= 0 ||
        static_cast<std::size_t>(joints) > detail::kMaxJoints) {
      fail("joints must be an integer in 1.." + std::to_string(detail::kMaxJoints) + ", got " +
           quote(cells[col[Joints]]));
    }
    e.joints = static_cast<int>(joints);
    if (e.split != "train" && e.split != "val") fail("split must be 'train' or 'val', got " + quote(e.split));
    if (e.format != "amc" && e.format != "bvh" && e.format != "csv" && e.format != "trc" && e.format != "c3d") {
      fail("format must be amc, bvh, csv, trc or c3d, got " + quote(e.format));
    }
    if (e.format == "amc" && e.skeleton.empty()) fail("an amc entry needs a skeleton (ASF path)");
    manifest.entries.push_back(std::move(e));
  }
  if (!have_header)
    throw ParseError("empty manifest (no header line)", path, std::max<std::size_t>(cur.line_number(), 1));
  return manifest;
}

std::vector<std::string> manifest_files(const std::string& dir, const std::vector<std::string>& specs) {
  if (specs.empty()) return {(fs::path(dir) / "manifest.tsv").string()};
  std::vector<std::string> files;
  for (const std::string& spec : specs) {
    const fs::path p = fs::path(dir) / spec;  // an absolute spec replaces dir
    if (!fs::is_directory(p)) {
      files.push_back(p.string());
      continue;
    }
    std::vector<std::string> found;
    std::error_code ec;
    for (fs::directory_iterator it(p, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (it->is_regular_file(ec) && name.rfind("manifest", 0) == 0 && it->path().extension() == ".tsv") {
        found.push_back(name);
      }
    }
    if (ec) throw IoError("cannot list the folder: " + ec.message(), p.string());
    if (found.empty()) throw ArgumentError("no manifest*.tsv in '" + p.string() + "'");
    // manifest.tsv first, then the others by name.
    std::sort(found.begin(), found.end(), [](const std::string& a, const std::string& b) {
      return a == "manifest.tsv" ? b != "manifest.tsv" : (b != "manifest.tsv" && a < b);
    });
    for (const std::string& name : found) files.push_back((p / name).string());
  }
  return files;
}

Manifest read_manifests(const std::string& dir, const std::vector<std::string>& specs) {
  if (specs.empty()) return read_manifest(dir);
  Manifest all;
  all.root = dir;
  std::unordered_map<std::string, const ManifestEntry*> files;  // by absolute path
  std::vector<Manifest> parts;
  for (const std::string& file : manifest_files(dir, specs)) parts.push_back(read_manifest_file(file));
  for (Manifest& part : parts) {
    std::error_code ec;
    const bool here = fs::equivalent(part.root, dir, ec);  // false (paths made absolute) on error
    for (ManifestEntry& e : part.entries) {
      const std::string absolute = fs::absolute(fs::path(part.root) / e.path).lexically_normal().string();
      auto [it, added] = files.emplace(absolute, &e);
      if (!added) {
        throw ParseError("clip file " + quote(e.path) + " is listed twice (first at " + it->second->manifest + ":" +
                             std::to_string(it->second->line) + ")",
                         e.manifest, e.line);
      }
      if (here) continue;
      e.path = absolute;
      if (!e.skeleton.empty()) e.skeleton = fs::absolute(fs::path(part.root) / e.skeleton).lexically_normal().string();
    }
  }
  for (Manifest& part : parts) {
    for (ManifestEntry& e : part.entries) all.entries.push_back(std::move(e));
  }
  return all;
}

Motion read_motion(const std::string& path, const LoadOptions& options) {
  const fs::path p(path);
  const std::string ext = detail::lower(p.extension().string());
  Motion motion;
  if (ext == ".amc") {
    std::string asf_path = options.asf;
    if (asf_path.empty()) {
      const std::string stem = p.filename().string();
      const std::string subject = stem.substr(0, std::min(stem.find('_'), stem.rfind('.')));
      const fs::path folder = p.has_parent_path() ? p.parent_path() : fs::path(".");
      const fs::path candidates[] = {folder / (subject + ".asf"), folder / ".." / "asf" / (subject + ".asf")};
      for (const fs::path& c : candidates) {
        if (fs::is_regular_file(c)) {
          asf_path = c.lexically_normal().string();
          break;
        }
      }
      if (asf_path.empty()) {
        throw IoError("no skeleton for this AMC: looked for " + candidates[0].string() + " and " +
                          candidates[1].lexically_normal().string() + " (set LoadOptions::asf)",
                      path);
      }
    }
    const Asf asf = read_asf(asf_path);
    motion = read_amc(path, asf, Unit::File, options.fps > 0.0 ? options.fps : 120.0);
  } else if (ext == ".bvh") {
    BvhOptions bo;
    bo.include_end_sites = options.include_end_sites;
    if (options.convention_end_sites) bo.end_sites = convention_end_sites();
    bo.unit = options.bvh_unit;
    motion = read_bvh(path, bo);
  } else if (ext == ".csv") {
    motion = read_csv(path);
    if (options.fps > 0.0 && motion.fps == 0.0) motion.fps = options.fps;
  } else if (ext == ".c3d") {
    motion = read_c3d(path);
    if (options.fps > 0.0 && motion.fps == 0.0) motion.fps = options.fps;
  } else if (ext == ".trc") {
    motion = read_trc(path);
  } else {
    throw ArgumentError(
        "unknown motion file type " + quote(p.extension().string()) + " (use .amc, .bvh, .csv, .c3d or .trc)", path);
  }
  // Unit::File means "as the file has it" (a CSV may already be in cm).
  if (options.unit != Unit::File && options.unit != motion.unit) motion = convert_units(motion, options.unit);
  return motion;
}

std::string main_format(const Manifest& manifest) {
  std::string best;
  std::size_t best_count = 0;
  for (const char* format : {"amc", "bvh", "csv", "trc", "c3d"}) {
    const auto n = static_cast<std::size_t>(std::count_if(manifest.entries.begin(), manifest.entries.end(),
                                                          [&](const ManifestEntry& e) { return e.format == format; }));
    if (n > best_count) best = format, best_count = n;
  }
  return best;
}

Motion read_entry(const Manifest& manifest, const ManifestEntry& entry, Unit unit) {
  LoadOptions load;
  load.convention_end_sites = false;
  load.fps = entry.fps;
  load.bvh_unit = entry.unit;
  load.unit = unit;
  if (!entry.skeleton.empty()) load.asf = (fs::path(manifest.root) / entry.skeleton).string();
  Motion m = read_motion((fs::path(manifest.root) / entry.path).string(), load);
  if (!(m.fps > 0.0)) m.fps = entry.fps;
  return m;
}

void write_motion(const Motion& motion, const std::string& path, const WriteOptions& options) {
  const std::string ext = detail::lower(fs::path(path).extension().string());
  if (ext == ".csv") {
    write_csv(motion, path);
  } else if (ext == ".trc") {
    TrcWriteOptions to;
    to.missing = options.trc_missing;
    write_trc(motion, path, to);
  } else if (ext == ".c3d") {
    C3dWriteOptions co;
    co.rewrite_source = options.rewrite_source;
    write_c3d(motion, path, co);
  } else {
    throw ArgumentError(
        "unknown output file type " + quote(fs::path(path).extension().string()) + " (use .csv, .trc or .c3d)", path);
  }
}

std::string find_manifest_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  if (fs::exists(fs::path(dir) / "manifest.tsv")) return dir;
  if (fs::exists(fs::path(dir) / "cmu" / "manifest.tsv")) return (fs::path(dir) / "cmu").string();
  throw ArgumentError("no manifest.tsv in '" + dir + "' or '" + dir + "/cmu'");
}

std::string default_data_dir() {
  const char* env = std::getenv("BAN_DATA_DIR");
  if (env && *env) return env;
  return "../shared/data";
}

}  // namespace ban::io
