// Which way is up, and turning a clip so that +y is. The networks, SR-L1's heading and the local
// frame (ban/preprocess.hpp) are Y-up, as the CMU training data is; a Z-up clip (most C3D labs)
// is turned to Y-up before they see it and back after, exactly (the turns permute and negate
// coordinates, so observed values come back bit for bit). Torch-free.
#pragma once

#include "ban/export.hpp"

#include <string>

#include "ban/motion.hpp"

namespace ban {

struct BAN_API UpDetection {
  UpAxis axis = UpAxis::Unknown;  // always positive (+x, +y or +z) when found
  // Median over frames of each axis' extent (max - min over the frame's observed points), in
  // the clip's units; frames with fewer than 3 observed points do not count.
  double extent[3] = {0.0, 0.0, 0.0};
  std::string why;  // one line: what decided it, or why nothing did
};

// The up axis of a clip that does not state one: the axis along which the body is tallest in
// the median frame, when that extent is at least `min_ratio` times the next one (a standing or
// walking person: about 1.7 m against 0.3-0.8 m); else Unknown (lying, crawling, too few
// points). The sign cannot be told from extents: it is taken as positive.
BAN_API UpDetection detect_up_axis(const Motion& clip, double min_ratio = 1.5);

// The clip's up axis: `given` unless Unknown; else what the file states (clip.up); else +y for a
// clip whose joints follow a known skeleton convention (ban/convention.hpp: skeleton formats
// are Y-up, and a lying or crawling body would fool the detector); else detect_up_axis; else
// +y. `why` (may be null) gets one line on where it came from.
BAN_API UpAxis resolve_up_axis(const Motion& clip, UpAxis given = UpAxis::Unknown, std::string* why = nullptr);

// The clip turned by the proper rotation that takes `up` onto +y (Z-up: (x, y, z) -> (x, z, -y));
// `up` Unknown or +y returns it unchanged. The result's `up` is +y.
BAN_API Motion turn_to_y_up(const Motion& clip, UpAxis up);
// The inverse: a Y-up clip turned back so that `up` is up again; the result's `up` is `up`.
BAN_API Motion turn_from_y_up(const Motion& clip, UpAxis up);

}  // namespace ban
