// BVH (Biovision hierarchy) files with forward kinematics: any hierarchy, any channel order,
// 3- or 6-channel joints.
#pragma once

#include "ban/export.hpp"

#include <functional>
#include <istream>
#include <string>
#include <vector>

#include "ban/error.hpp"
#include "ban/motion.hpp"

namespace ban::io {

struct BAN_API BvhOptions {
  bool include_end_sites = false;  // End Sites become joints named "<parent>_end"
  // End Sites kept as joints when include_end_sites is false: those named here ("<parent>_end")
  // whose OFFSET is not zero (a zero offset puts the End Site at its parent's point). read_motion
  // passes the End Sites of the shipped naming conventions (ban::convention_end_sites(): the CMU
  // BVH's toe, head, finger and thumb tips).
  std::vector<std::string> end_sites;
  // BVH files do not state their unit; when set, positions are labelled with it.
  Unit unit = Unit::File;
  // More frame lines than `Frames:` declares (exporters write one too many, or junk follows):
  // false reads the declared frames, ignores the rest and reports one warning naming the line
  // where the extra lines start; true makes that a ParseError at that line. Fewer frame lines
  // than declared are always a ParseError.
  bool strict_frame_count = false;
  // Receives each warning as an Error carrying file, line and message (it is not thrown).
  // Empty: the warning is printed to stderr as "warning: <file>:<line>: <message>".
  std::function<void(const Error&)> warning;
};

// Throws ParseError (file and line) on malformed input, IoError if the file cannot be read.
// Lines may end in LF, CRLF or CR (mixed); see docs/formats.md.
BAN_API Motion read_bvh(const std::string& path, const BvhOptions& options = {});
BAN_API Motion parse_bvh(std::istream& in, const std::string& source_name, const BvhOptions& options = {});

}  // namespace ban::io
