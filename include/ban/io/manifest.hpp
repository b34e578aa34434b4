// The data manifest (manifest.tsv) and the reader that loads any supported clip file.
#pragma once

#include "ban/export.hpp"

#include <string>
#include <vector>

#include "ban/io/trc.hpp"
#include "ban/motion.hpp"

namespace ban::io {

struct BAN_API ManifestEntry {
  std::string path;  // relative to the manifest's folder (or absolute)
  std::string clip;
  std::string activity;
  long frames = 0;
  double fps = 0.0;
  int joints = 0;
  std::string split;   // "train" or "val"
  std::string format;  // "amc", "bvh", "csv", "trc" or "c3d"
  std::string subject;
  std::string skeleton;  // ASF path relative to the manifest's folder (amc only)
  // Optional column 'unit' (mm, cm, m, in; empty or 'file' = unknown): the length unit of a file
  // that does not state one itself (BVH). Ignored for formats that state theirs.
  Unit unit = Unit::File;
  std::string manifest;  // the manifest file and line that list this entry (for messages)
  std::size_t line = 0;
};

struct BAN_API Manifest {
  std::string root;  // folder holding manifest.tsv
  std::vector<ManifestEntry> entries;
};

// `dir` when it holds manifest.tsv, else `dir`/cmu when that does (so BAN_DATA_DIR itself can
// be passed); ArgumentError otherwise.
BAN_API std::string find_manifest_dir(const std::string& dir);

// Reads `<dir>/manifest.tsv` (tab-separated, header row names the columns).
BAN_API Manifest read_manifest(const std::string& dir);
// Reads one manifest file of any name (e.g. manifest-extra.tsv); Manifest::root is its folder.
BAN_API Manifest read_manifest_file(const std::string& path);

// The manifest files that `specs` name; a relative spec is relative to `dir`. A file is itself
// (IoError later if it cannot be read); a folder gives its manifest.tsv (when present) and then
// its other manifest*.tsv in name order, ArgumentError when it holds none. No specs:
// `<dir>/manifest.tsv` alone.
BAN_API std::vector<std::string> manifest_files(const std::string& dir, const std::vector<std::string>& specs);

// The manifests of manifest_files(dir, specs) as one, entries in file order, with root = `dir`:
// the path and skeleton of an entry from a manifest in another folder are made absolute. A clip
// file listed twice (across files too, e.g. one manifest given twice: it would be trained or
// scored twice, or in both splits) is a ParseError at its second listing. No specs: the same as
// read_manifest(dir).
BAN_API Manifest read_manifests(const std::string& dir, const std::vector<std::string>& specs);

struct BAN_API LoadOptions {
  std::string asf;                 // skeleton for .amc; empty = look for <subject>.asf near the file
  Unit unit = Unit::File;          // output unit; File keeps the file's own unit (converting needs its size)
  double fps = 0.0;                // AMC (no frame rate): 0 = 120; CSV: fills in a missing '# fps='
  Unit bvh_unit = Unit::File;      // the unit a .bvh file's numbers are in (BVH does not say); File = unknown
  bool include_end_sites = false;  // every BVH End Site becomes a joint "<parent>_end"
  // BVH: keep the End Sites a shipped naming convention names (ban::convention_end_sites(): the
  // CMU BVH's toe, head, finger and thumb tips) where their OFFSET is not zero, so that a model
  // gets those points (docs/formats.md). read_entry turns it off: a manifest's clips share a layout.
  bool convention_end_sites = true;
};

// Dispatches on the extension: .amc, .bvh, .csv, .c3d, .trc (ArgumentError otherwise). .amc without
// options.asf uses <subject>.asf from the file's folder or <folder>/../asf/ (subject = file
// name up to the first '_'); IoError when none exists.
BAN_API Motion read_motion(const std::string& path, const LoadOptions& options = {});

// The format most entries have (ties: amc, bvh, csv, trc, then c3d); "" for an empty manifest. Loaders
// that need one skeleton layout use it as their default filter.
BAN_API std::string main_format(const Manifest& manifest);

// Reads one manifest entry: its path and skeleton resolved against manifest.root, its fps for
// formats without one (AMC) and its unit for formats that do not state theirs (BVH); converted to
// `unit` (File = as read). Errors as read_motion.
BAN_API Motion read_entry(const Manifest& manifest, const ManifestEntry& entry, Unit unit = Unit::File);

struct BAN_API WriteOptions {
  // .c3d: rewrite motion.source when it is a C3D file with the same points and frames (keeping
  // its header, parameters, analog data and observed samples byte for byte); else a new file.
  bool rewrite_source = true;
  // .trc: how missing samples are written (TrcMissing::Refuse for NaN-free OpenSim input).
  TrcMissing trc_missing = TrcMissing::Blank;
};

// Dispatches on the extension of `path`: .csv (write_csv), .trc (write_trc), .c3d (write_c3d);
// ArgumentError otherwise. Writes atomically; nothing is written on error.
BAN_API void write_motion(const Motion& motion, const std::string& path, const WriteOptions& options = {});

// BAN_DATA_DIR if set, else "../shared/data".
BAN_API std::string default_data_dir();

}  // namespace ban::io
