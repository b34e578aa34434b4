// Pictures a person can look at, as SVG text (torch-free, no dependencies): strips of skeleton
// poses like the paper's Fig. 3, and line plots of RMSE against missing time or ratio.
// Hand-written because Debian has no small C++ SVG writer; PNG copies come from rsvg-convert.
#pragma once

#include "ban/export.hpp"

#include <string>
#include <vector>

#include "ban/motion.hpp"

namespace ban::plot {

struct BAN_API StripRow {
  std::string label;  // e.g. "ground truth", "damaged", "BAN"
  Motion motion;      // entries not observed are not drawn
  // Per (frame, joint) flag: 1 = draw in the "recovered" colour (same layout as Motion::observed;
  // empty = none).
  std::vector<std::uint8_t> highlight;
};

struct BAN_API StripOptions {
  std::vector<std::size_t> frames;  // frames to draw; empty = `count` evenly spaced frames
  std::size_t count = 8;
  double cell = 120.0;  // pixels per pose
  std::string title;
};

// One row per StripRow, one pose per chosen frame, front view (x right, y up), each pose
// centred on its root's horizontal position. Bones touching a highlighted joint and the joint
// itself are drawn in green, the rest in blue.
BAN_API std::string skeleton_strip(const std::vector<StripRow>& rows, const StripOptions& options = {});

struct BAN_API Series {
  std::string label;
  std::vector<double> x, y;  // NaN y values are skipped
};

struct BAN_API PlotOptions {
  std::string title, x_label, y_label;
  double width = 640, height = 400;
};

BAN_API std::string line_plot(const std::vector<Series>& series, const PlotOptions& options = {});

// Writes `svg` atomically; when rsvg-convert is on PATH also writes the PNG next to it and
// returns its path (else empty).
BAN_API std::string write_svg(const std::string& path, const std::string& svg, bool png = true);

}  // namespace ban::plot
