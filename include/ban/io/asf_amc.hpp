// Acclaim ASF (skeleton) and AMC (motion) files, with forward kinematics as CMU defines it.
#pragma once

#include "ban/export.hpp"

#include <array>
#include <istream>
#include <string>
#include <vector>

#include "ban/motion.hpp"
#include "ban/skeleton.hpp"

namespace ban::io {

// One ASF bone segment. Angles are in degrees as written; `axis` is the bone's local frame
// (the ASF "C" matrix) as Euler angles applied in `axis_order`.
struct BAN_API AsfBone {
  std::string name;
  std::array<double, 3> direction{0, 0, 0};  // unit vector in the global frame
  double length = 0.0;                       // in file units
  std::array<double, 3> axis{0, 0, 0};
  std::string axis_order = "XYZ";
  std::vector<std::string> dofs;  // subset of rx ry rz (lower case), in file order;
                                  // tx ty tz l are refused (docs/formats.md)
  std::string parent;             // from :hierarchy
};

struct BAN_API Asf {
  std::string name;
  std::string source;
  double length_unit = 1.0;  // ":units length" (CMU 0.45: one file unit = 1/0.45 inch)
  bool degrees = true;       // ":units angle"
  // Root: channel order (e.g. TX TY TZ RX RY RZ), axis order, position, orientation.
  std::vector<std::string> root_order;
  std::string root_axis_order = "XYZ";
  std::array<double, 3> root_position{0, 0, 0};
  std::array<double, 3> root_orientation{0, 0, 0};
  std::vector<AsfBone> bones;  // in topological order (parents first)
  // Joints: "root" plus one joint per bone (the bone's end point), parents first.
  Skeleton skeleton;

  // Metres per file unit: (1 / length_unit) inch.
  double file_unit_metres() const { return 0.0254 / length_unit; }
};

// Throws ParseError (file and line) on malformed input, LimitError beyond the documented limits,
// IoError if the file cannot be read. Contract: docs/formats.md.
BAN_API Asf read_asf(const std::string& path);
BAN_API Asf parse_asf(std::istream& in, const std::string& source_name);

// Reads an AMC clip for `asf` and runs forward kinematics; returns joint positions in `unit`
// (Unit::File keeps the file's units). AMC carries no frame rate: `fps` is set as given.
BAN_API Motion read_amc(const std::string& path, const Asf& asf, Unit unit = Unit::File, double fps = 120.0);
BAN_API Motion parse_amc(std::istream& in, const std::string& source_name, const Asf& asf, Unit unit = Unit::File,
                         double fps = 120.0);

}  // namespace ban::io
