// The blend next to gap edges: near an observed sample the local spline says more than the
// network does. Torch-free.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <vector>

#include "ban/motion.hpp"

namespace ban {

// For every (frame, joint): frames to the nearest observed sample of the joint in `clip`
// (0 where observed; frames + 1 where the joint is never observed). frames × joints values.
BAN_API std::vector<std::size_t> distance_to_observed(const Motion& clip);

// The spline's weight at a missing sample `distance` frames from the nearest observed one:
// exp(−distance / (fps × blend_seconds)); 0 when blend_seconds is 0 or the joint is never
// observed (distance > frames).
BAN_API double boundary_weight(std::size_t distance, std::size_t frames, double fps, double blend_seconds);

}  // namespace ban
