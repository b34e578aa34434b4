// The structure of a marker set. A skeleton file (ASF, BVH) gives its joints bones; a marker file
// (C3D, TRC, CSV without parents) gives none, yet the scale normaliser, the bone-length term of
// the training loss and SR-L1 need pairs of points whose distance stays put. This picks them from
// the data: each marker's parent is the marker listed before it whose distance to it varies
// least over the frames where both are observed (standard deviation in metres, pooled over every
// clip given; not relative to the distance, which would favour far pairs such as toe and
// pelvis), so markers on one body segment end up linked; a
// marker with no steady earlier partner is a root (MarkerTreeOptions). The joint order is the
// file's (a parent always comes before its child), so the result is a forest. Torch-free.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <vector>

#include "ban/motion.hpp"
#include "ban/skeleton.hpp"

namespace ban {

struct BAN_API MarkerTreeOptions {
  // Frames (pooled over the clips) both markers of a pair must be observed in for the pair to
  // count. Default 10.
  std::size_t min_frames = 10;
  // ... and the share of the child marker's observed frames they must cover, so that a marker
  // seen in a few frames (where every distance to it looks steady) is not everyone's parent.
  // Default 0.5.
  double min_share = 0.5;
  // The largest standard deviation (metres) of a bone's length: a marker whose every earlier
  // partner varies more (the first marker of each body segment, when the set lists segments in
  // turn) becomes a root of its own rather than get a bone that is not one. Default 0.015 (skin
  // markers on one segment move 2-10 mm against each other).
  double max_spread = 0.015;
};

// The tree over `clips` (at least one; all with the joint names of the first, else
// SkeletonError naming the clip). Marker 0 is the first root. Positions may be in any frame (only
// distances are used) and in any unit the clip states (clips in different units pool correctly;
// a clip of unknown unit counts as metres).
BAN_API Skeleton rigid_marker_tree(const std::vector<const Motion*>& clips, const MarkerTreeOptions& options = {});

// The standard deviation (metres) of the distance between markers a and b over `clips` (frames
// where both are observed); NaN with fewer than options.min_frames such frames (min_share and
// max_spread are rigid_marker_tree's).
BAN_API double distance_spread(const std::vector<const Motion*>& clips, std::size_t a, std::size_t b,
                               const MarkerTreeOptions& options = {});

}  // namespace ban
