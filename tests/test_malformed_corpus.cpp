// Every file in tests/data/malformed/ (plus a few generated at test time because they are
// large) goes through its reader and must raise the expected ban::Error kind, naming the file
// and, for text formats, the 1-based line. New files must be added to the table (checked).
//
// Issue 17 made some former cases valid; they moved to tests/data/io/ and are read (with their
// expected content) in tests/test_io_wild.cpp: {asf,amc,bvh,csv}_cr_endings -> cr_endings.*
// (CR-only line ends), bvh_non_utf8_name.bvh and csv_non_utf8_name.csv -> latin1_name.*
// (non-UTF-8 names are read as Latin-1). Cases that still fail but for another reason now say so.
#include <sys/resource.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "ban/error.hpp"
#include "ban/io/asf_amc.hpp"
#include "ban/io/bvh.hpp"
#include "ban/io/c3d.hpp"
#include "ban/io/csv.hpp"
#include "ban/io/manifest.hpp"
#include "ban/io/trc.hpp"
#include "ban/train/checkpoint_file.hpp"
#include "support/test_data.hpp"

namespace fs = std::filesystem;
using ban::ErrorKind;

namespace {

std::string malformed_dir() { return ban::test::source_dir() + "/tests/data/malformed"; }
std::string tiny_asf() { return ban::test::source_dir() + "/tests/data/io/tiny.asf"; }

// Reads `path` with the reader for its extension (AMC against tests/data/io/tiny.asf; a folder
// is a manifest folder; .ban is a model-file container; csv_unknown_joint.csv against the
// skeleton root, a, b, as in test_io_csv).
void read_any(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  if (fs::path(path).filename() == "csv_unknown_joint.csv") {
    const ban::Skeleton skeleton({"root", "a", "b"}, {-1, 0, 1});
    ban::io::read_csv(path, &skeleton);
    return;
  }
  if (fs::is_directory(path))
    ban::io::read_manifest(path);
  else if (ext == ".asf")
    ban::io::read_asf(path);
  else if (ext == ".amc")
    ban::io::read_amc(path, ban::io::read_asf(tiny_asf()));
  else if (ext == ".bvh")
    ban::io::read_bvh(path);
  else if (ext == ".csv")
    ban::io::read_csv(path);
  else if (ext == ".ban")
    ban::read_checkpoint_file(path);
  else if (ext == ".c3d")
    ban::io::read_c3d(path);
  else if (ext == ".trc")
    ban::io::read_trc(path);
  else
    FAIL("no reader for " << path);
}

struct Case {
  const char* name;
  ErrorKind kind;
  std::size_t line;      // 0: not about a line
  const char* fragment;  // part of the message
};

// clang-format off
const Case kCases[] = {
  // ASF
  {"empty.asf",                    ErrorKind::Parse, 1,  "empty or not an ASF"},
  {"asf_unknown_parent.asf",       ErrorKind::Parse, 19, "unknown bone 'ghost'"},
  {"asf_truncated_bonedata.asf",   ErrorKind::Parse, 27, "has no 'end'"},
  {"asf_truncated_hierarchy.asf",  ErrorKind::Parse, 52, ":hierarchy block has no 'end'"},
  {"asf_no_hierarchy.asf",         ErrorKind::Parse, 50, "no :hierarchy section"},
  {"asf_cycle.asf",                ErrorKind::Parse, 54, "cycle in :hierarchy"},
  {"asf_two_parents.asf",          ErrorKind::Parse, 56, "has two parents"},
  {"asf_duplicate_bone.asf",       ErrorKind::Parse, 43, "defined twice"},
  {"asf_length_huge.asf",          ErrorKind::Parse, 38, "'1e999'"},
  {"asf_direction_nan.asf",        ErrorKind::Parse, 37, "'nan'"},
  {"asf_unknown_dof.asf",          ErrorKind::Parse, 40, "unknown dof 'rw'"},
  {"asf_translation_dof.asf",      ErrorKind::Parse, 40, "not supported"},
  // Its bone name 'sp\xc3(ne' now reads as Latin-1; :hierarchy still names 'spine' (issue 17).
  {"asf_non_utf8_name.asf",        ErrorKind::Parse, 53, "unknown bone 'spine' in :hierarchy"},
  {"asf_units_zero.asf",           ErrorKind::Parse, 6,  "must be positive"},
  // AMC (against tiny.asf)
  {"empty.amc",                    ErrorKind::Parse, 1,  "empty AMC file"},
  {"amc_no_frames.amc",            ErrorKind::Parse, 3,  "no frames"},
  {"amc_truncated.amc",            ErrorKind::Parse, 10, "truncated file?"},
  {"amc_unknown_bone.amc",         ErrorKind::Parse, 6,  "unknown bone 'elbow'"},
  {"amc_wrong_dof_count.amc",      ErrorKind::Parse, 6,  "has 2 values"},
  {"amc_not_a_number.amc",         ErrorKind::Parse, 5,  "'1.5x'"},
  {"amc_missing_bone.amc",         ErrorKind::Parse, 3,  "no line for bone 'shin'"},
  {"amc_duplicate_bone.amc",       ErrorKind::Parse, 7,  "appears twice"},
  {"amc_frame_gap.amc",            ErrorKind::Parse, 8,  "frame number 3 where 2"},
  {"amc_inf.amc",                  ErrorKind::Parse, 6,  "'Inf'"},
  {"amc_huge_number.amc",          ErrorKind::Parse, 11, "'1e400'"},
  // Numbering may start at 0 (issue 17); this file's second frame is numbered 2, a gap.
  {"amc_frame_zero.amc",           ErrorKind::Parse, 9,  "frame number 2 where 1"},
  {"amc_frame_repeat.amc",         ErrorKind::Parse, 14, "frame number 136 where 137"},
  {"amc_negative_frame.amc",       ErrorKind::Parse, 4,  "before the first frame number"},
  {"amc_frame_number_huge.amc",    ErrorKind::Parse, 4,  "expected a frame number"},
  {"amc_header_after_frame.amc",   ErrorKind::Parse, 9,  "after the first frame"},
  {"amc_non_utf8_bone.amc",        ErrorKind::Parse, 10, "unknown bone 'sp\\xffine'"},  // 'spÿine' as Latin-1
  // BVH
  {"empty.bvh",                    ErrorKind::Parse, 1,  "empty BVH file"},
  {"bvh_binary_garbage.bvh",       ErrorKind::Parse, 1,  "expected HIERARCHY, got '\\x00\\x01"},
  {"bvh_missing_motion.bvh",       ErrorKind::Parse, 24, "missing MOTION"},
  {"bvh_frame_count.bvh",          ErrorKind::Parse, 29, "says 'Frames: 3'"},
  {"bvh_value_count.bvh",          ErrorKind::Parse, 29, "14 values"},
  {"bvh_unknown_channel.bvh",      ErrorKind::Parse, 9,  "unknown channel 'Wrotation'"},
  {"bvh_repeated_channel.bvh",     ErrorKind::Parse, 9,  "listed twice"},
  {"bvh_channel_count.bvh",        ErrorKind::Parse, 9,  "channel count must be 0..6"},
  {"bvh_duplicate_joint.bvh",      ErrorKind::Parse, 15, "duplicate joint name 'arm'"},
  {"bvh_not_a_number.bvh",         ErrorKind::Parse, 28, "'three'"},
  {"bvh_inf_value.bvh",            ErrorKind::Parse, 20, "'-inf'"},
  {"bvh_offset_huge.bvh",          ErrorKind::Parse, 8,  "'1e999'"},
  {"bvh_offset_nan.bvh",           ErrorKind::Parse, 8,  "'NaN'"},
  {"bvh_position_overflow.bvh",    ErrorKind::Parse, 19, "positions overflow"},
  {"bvh_unbalanced_extra.bvh",     ErrorKind::Parse, 25, "unbalanced braces"},
  {"bvh_unbalanced_missing.bvh",   ErrorKind::Parse, 24, "unbalanced braces"},
  {"bvh_end_site_child.bvh",       ErrorKind::Parse, 13, "End Site cannot have children"},
  {"bvh_truncated_offset.bvh",     ErrorKind::Parse, 8,  "unexpected end of file"},
  {"bvh_truncated_header.bvh",     ErrorKind::Parse, 17, "expected 'Frame Time:'"},
  {"bvh_truncated_frame.bvh",      ErrorKind::Parse, 20, "2 values"},
  {"bvh_frames_negative.bvh",      ErrorKind::Parse, 17, "non-negative integer, got '-1'"},
  {"bvh_frames_zero.bvh",          ErrorKind::Parse, 17, "no frames"},
  {"bvh_frames_huge.bvh",          ErrorKind::Parse, 17, "non-negative integer"},
  {"bvh_frames_over_limit.bvh",    ErrorKind::Limit, 17, "more than 10000000 frames"},
  {"bvh_frames_declared_many.bvh", ErrorKind::Parse, 19, "says 'Frames: 9000000'"},
  {"bvh_frame_time_zero.bvh",      ErrorKind::Parse, 18, "positive number"},
  {"bvh_frame_time_denormal.bvh",  ErrorKind::Parse, 18, "too small"},
  // CSV
  {"empty.csv",                    ErrorKind::Parse, 1,  "empty CSV file"},
  {"csv_comments_only.csv",        ErrorKind::Parse, 2,  "no header line"},
  {"csv_no_rows.csv",              ErrorKind::Parse, 2,  "no data rows"},
  {"csv_header_only_frame.csv",    ErrorKind::Parse, 1,  "no joint columns"},
  {"csv_first_column.csv",         ErrorKind::Parse, 2,  "must be 'frame', got 'time'"},
  {"csv_bad_axis.csv",             ErrorKind::Parse, 2,  "'b_w' is not <joint>_x"},
  {"csv_duplicate_column.csv",     ErrorKind::Parse, 1,  "duplicate column 'a_y'"},
  {"csv_ragged.csv",               ErrorKind::Parse, 5,  "6 cells"},
  {"csv_partial_joint.csv",        ErrorKind::Parse, 4,  "only 1 of its 3 values"},
  {"csv_not_a_number.csv",         ErrorKind::Parse, 3,  "'two'"},
  {"csv_inf.csv",                  ErrorKind::Parse, 3,  "infinite"},
  {"csv_huge_number.csv",          ErrorKind::Parse, 4,  "'2e999'"},
  {"csv_frame_gap.csv",            ErrorKind::Parse, 4,  "consecutive"},
  {"csv_frame_nan.csv",            ErrorKind::Parse, 4,  "frame must be an integer, got 'nan'"},
  {"csv_frame_huge.csv",           ErrorKind::Parse, 4,  "frame must be an integer"},
  {"csv_bad_fps.csv",              ErrorKind::Parse, 1,  "got '-5'"},
  {"csv_fps_nan.csv",              ErrorKind::Parse, 1,  "got 'nan'"},
  {"csv_unknown_units.csv",        ErrorKind::Parse, 1,  "unknown units 'furlong'"},
  {"csv_scale_without_file_units.csv", ErrorKind::Parse, 6, "only meaningful with units=file"},
  {"csv_unknown_joint.csv",        ErrorKind::Skeleton, 2, "joint 'elbow' is not in the skeleton"},
  // Manifest folders
  {"manifest_missing_column",      ErrorKind::Parse, 1,  "no 'skeleton' column"},
  {"manifest_ragged",              ErrorKind::Parse, 3,  "fields"},
  // C3D (binary: no line; the message names the byte offset). Made by
  // tests/data/make_marker_files.py: header block 1, parameters from byte 512, data from 1024.
  {"c3d_not_c3d.c3d",              ErrorKind::Parse, 0,  "at byte 1: not a C3D file (header key 0x00"},
  {"c3d_truncated_header.c3d",     ErrorKind::Parse, 0,  "at byte 100: the file ends inside the 512-byte C3D header"},
  {"c3d_truncated_parameters.c3d", ErrorKind::Parse, 0,  "at byte 559: the parameter section ends inside the data of the record at byte 548"},
  {"c3d_truncated_data.c3d",       ErrorKind::Parse, 0,  "at byte 1088: the file ends inside frame 3 of 4"},
  {"c3d_parameters_past_end.c3d",  ErrorKind::Parse, 0,  "at byte 101888: the parameter section starts past the end of the file"},
  {"c3d_bad_processor.c3d",        ErrorKind::Parse, 0,  "at byte 515: unknown processor type 90"},
  {"c3d_offset_negative.c3d",      ErrorKind::Parse, 0,  "at byte 541: the offset to the next parameter record is negative (-6)"},
  {"c3d_offset_overlap.c3d",       ErrorKind::Parse, 0,  "at byte 541: the offset to the next parameter record (3) points into this record"},
  {"c3d_offset_past_end.c3d",      ErrorKind::Parse, 0,  "at byte 541: the offset to the next parameter record (30000) points past the end"},
  {"c3d_used_disagrees.c3d",       ErrorKind::Parse, 0,  "at byte 545: POINT:USED says 2 points per frame, the header (byte 2) says 3"},
  {"c3d_data_start_disagrees.c3d", ErrorKind::Parse, 0,  "at byte 595: POINT:DATA_START says block 7, the header (byte 16) says block 3"},
  {"c3d_data_overlaps_parameters.c3d", ErrorKind::Parse, 0, "at byte 16: the data section (block 2) starts at or before the parameter section"},
  {"c3d_bad_data_type.c3d",        ErrorKind::Parse, 0,  "at byte 698: parameter 'ODD' has unknown data type 3"},
  {"c3d_unknown_group.c3d",        ErrorKind::Parse, 0,  "at byte 691: parameter 'STRAY' belongs to group id 9, which is not defined"},
  {"c3d_frames_reversed.c3d",      ErrorKind::Parse, 0,  "at byte 8: the last frame (5) comes before the first (10)"},
  // TRC (lines: 1 path, 2 keys, 3 values, 4 names, 5 axes, 6 blank, 7... rows)
  {"trc_not_trc.trc",              ErrorKind::Parse, 1,  "must start with 'PathFileType'"},
  {"trc_truncated_header.trc",     ErrorKind::Parse, 3,  "truncated header: no line of values"},
  {"trc_no_rate.trc",              ErrorKind::Parse, 2,  "no DataRate or CameraRate"},
  {"trc_bad_units.trc",            ErrorKind::Parse, 3,  "unknown Units 'furlong'"},
  {"trc_nummarkers.trc",           ErrorKind::Parse, 4,  "NumMarkers says 2, the name line has 3 markers"},
  {"trc_no_markers.trc",           ErrorKind::Parse, 3,  "NumMarkers must be a whole number from 1"},
  {"trc_duplicate_key.trc",        ErrorKind::Parse, 2,  "header key 'nummarkers' appears twice"},
  {"trc_name_line.trc",            ErrorKind::Parse, 4,  "must start with 'Frame#' and 'Time', got 'Frame'"},
  {"trc_numframes_more.trc",       ErrorKind::Parse, 10, "NumFrames says 3 but the file has more rows"},
  {"trc_numframes_fewer.trc",      ErrorKind::Parse, 10, "NumFrames says 6 but the file has 4 rows"},
  {"trc_ragged.trc",               ErrorKind::Parse, 9,  "row has 10 cells, expected 11"},
  {"trc_partial_marker.trc",       ErrorKind::Parse, 8,  "marker 'A' has only 2 of its 3 values"},
  {"trc_not_a_number.trc",         ErrorKind::Parse, 9,  "'1.2.3' is not a number"},
  {"trc_inf.trc",                  ErrorKind::Parse, 7,  "'-inf' is infinite"},
  {"trc_no_rows.trc",              ErrorKind::Parse, 6,  "no data rows"},
  // Model-file containers (binary: no line)
  {"ckpt_empty.ban",               ErrorKind::Checkpoint, 0, "bad magic"},
  {"ckpt_not_a_model.ban",         ErrorKind::Checkpoint, 0, "bad magic"},
  {"ckpt_bit_flip.ban",            ErrorKind::Checkpoint, 0, "checksum mismatch"},
  {"ckpt_truncated.ban",           ErrorKind::Checkpoint, 0, "checksum mismatch"},
  {"ckpt_future_version.ban",      ErrorKind::Checkpoint, 0, "version 2 is not supported"},
};
// clang-format on

// The error `path` raises; fails the test when it raises none or something else.
ban::Error error_of(const std::string& path) {
  try {
    read_any(path);
  } catch (const ban::Error& e) {
    return e;
  } catch (const std::exception& e) {
    FAIL("not a ban::Error from " << path << ": " << e.what());
  }
  FAIL("no error from " << path);
  return ban::InternalError("unreachable");
}

void require_located(const ban::Error& e, const std::string& path, ErrorKind kind, std::size_t line,
                     const std::string& fragment) {
  INFO("what(): " << e.what());
  CHECK(e.kind() == kind);
  CHECK(e.line() == line);
  // A manifest folder's errors name its manifest.tsv.
  const std::string file = fs::is_directory(path) ? (fs::path(path) / "manifest.tsv").string() : path;
  CHECK(e.file() == file);
  const std::string where = line ? file + ":" + std::to_string(line) + ": " : file + ": ";
  CHECK(std::string(e.what()).rfind(where, 0) == 0);  // what() starts with file[:line]
  CHECK(e.message().find(fragment) != std::string::npos);
}

long peak_rss_kib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

std::string write_scratch(const std::string& dir, const std::string& name, const std::string& bytes) {
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

}  // namespace

// First in the file, so the peak RSS before it is the test runner's own.
TEST_CASE("Malformed: a tiny BVH declaring 9 million frames does not allocate for them") {
  const std::string path = malformed_dir() + "/bvh_frames_declared_many.bvh";
  const long before = peak_rss_kib();
  const ban::Error e = error_of(path);
  const long grown_mib = (peak_rss_kib() - before) / 1024;
  INFO("peak RSS grew by " << grown_mib << " MiB");
  // 9e6 frames x 2 joints x 3 doubles would be 432 MiB.
  CHECK(grown_mib < 64);
  require_located(e, path, ErrorKind::Parse, 19, "truncated?");
}

TEST_CASE("Malformed: every corpus file raises its typed error naming file and line") {
  for (const Case& c : kCases) {
    const std::string path = malformed_dir() + "/" + c.name;
    INFO("case " << c.name);
    REQUIRE(fs::exists(path));
    require_located(error_of(path), path, c.kind, c.line, c.fragment);
  }
}

TEST_CASE("Malformed: the table covers every file in tests/data/malformed") {
  std::set<std::string> listed;
  for (const Case& c : kCases) listed.insert(c.name);
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(malformed_dir())) {
    const std::string name = entry.path().filename().string();
    INFO("file " << name);
    CHECK(listed.count(name) == 1);
    ++files;
  }
  CHECK(files == listed.size());
  CHECK(files >= 30);
}

TEST_CASE("Malformed: generated large and deep inputs are bounded errors") {
  const std::string dir = ban::test::scratch_dir("malformed_corpus");

  SECTION("a CSV header of a million columns is longer than the line limit") {
    std::string text = "frame";
    for (int i = 0; i < 1'000'000; ++i) text += ",j_x";
    const std::string path = write_scratch(dir, "million_columns_header.csv", text + "\n0\n");
    require_located(error_of(path), path, ErrorKind::Limit, 1, "1 MiB");
  }
  SECTION("a CSV header of 1100 joints is beyond the joint limit") {
    std::string text = "frame";
    for (int j = 0; j < 1100; ++j)
      for (const char* axis : {"_x", "_y", "_z"}) text += ",j" + std::to_string(j) + axis;
    const std::string path = write_scratch(dir, "many_joints.csv", text + "\n");
    require_located(error_of(path), path, ErrorKind::Limit, 1, "more than 1024 joints");
  }
  SECTION("a CSV row of a million cells (under 1 MiB) is a ragged row") {
    const std::string row = "0" + std::string(999'999, ',');
    const std::string path = write_scratch(dir, "million_cells_row.csv", "frame,a_x,a_y,a_z\n0,1,2,3\n" + row + "\n");
    require_located(error_of(path), path, ErrorKind::Parse, 3, "1000000 cells");
  }
  SECTION("a BVH hierarchy 300 levels deep is beyond the depth limit") {
    std::string text = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
    for (int d = 1; d < 300; ++d) text += "JOINT j" + std::to_string(d) + "\n{\nOFFSET 0 0 1\nCHANNELS 1 Xrotation\n";
    for (int d = 0; d < 300; ++d) text += "}\n";
    text += "MOTION\nFrames: 1\nFrame Time: 0.01\n" + std::string(299 * 2, ' ') + "\n";
    const std::string path = write_scratch(dir, "deep.bvh", text);
    // JOINT j256 opens level 257; it is on line 2 + 256 * 4.
    require_located(error_of(path), path, ErrorKind::Limit, 2 + 256 * 4, "deeper than 256");
  }
  SECTION("an ASF chain 300 bones deep is beyond the depth limit") {
    std::string text = ":root\n  order TX TY TZ RX RY RZ\n:bonedata\n";
    for (int b = 1; b <= 300; ++b) {
      text += "begin\nname b" + std::to_string(b) + "\ndirection 0 1 0\nlength 1\nend\n";
    }
    text += ":hierarchy\nbegin\nroot b1\n";
    for (int b = 1; b < 300; ++b) text += "b" + std::to_string(b) + " b" + std::to_string(b + 1) + "\n";
    text += "end\n";
    const std::string path = write_scratch(dir, "deep.asf", text);
    // b257 is at depth 257; its hierarchy line ("b256 b257") is line 3 + 300 * 5 + 3 + 256.
    require_located(error_of(path), path, ErrorKind::Limit, 3 + 300 * 5 + 3 + 256, "deeper than 256");
  }
  SECTION("a line longer than 1 MiB in a BVH is a LimitError at its line") {
    const std::string path =
        write_scratch(dir, "long_line.bvh", "HIERARCHY\n" + std::string(std::size_t{1} << 21, 'x') + "\n");
    require_located(error_of(path), path, ErrorKind::Limit, 2, "1 MiB");
  }
  SECTION("a truncated container at every length is a CheckpointError") {
    ban::CheckpointSections sections;
    sections.set("meta", "{\"format\":\"ban-model\"}");
    sections.set("weights", std::string(100, '\x7f'));
    const std::string good = ban::serialize_checkpoint(sections);
    for (std::size_t n = 0; n < good.size(); ++n) {
      INFO("truncated to " << n << " bytes");
      try {
        ban::parse_checkpoint(std::string_view(good).substr(0, n), "cut.ban");
        FAIL("no error");
      } catch (const ban::CheckpointError& e) {
        CHECK(e.file() == "cut.ban");
      }
    }
  }
}
