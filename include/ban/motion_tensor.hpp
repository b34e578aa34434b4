// The torch-level view of a ban::Motion: positions as a [F, J, 3] kFloat64 tensor and the
// observed mask as a [F, J] kBool tensor (true = observed), and back.
#pragma once

#include "ban/export.hpp"

#include <ATen/ATen.h>

#include "ban/motion.hpp"

namespace ban {

// [F, J, 3] kFloat64 copy of motion.positions (unobserved entries stay NaN).
BAN_API at::Tensor positions_tensor(const Motion& motion);
// [F, J] kBool copy of motion.observed.
BAN_API at::Tensor observed_tensor(const Motion& motion);

// A Motion from tensors: `positions` [F, J, 3] (any floating type, any device) and `observed`
// [F, J] (bool or 0/1 integer). Entries that are not observed are stored as NaN, as the Motion
// contract says. fps, unit, file_unit_metres and source are taken from `like` (its positions
// are ignored); the skeleton too, and it must have J joints. Throws ArgumentError on shape
// mismatch and DataError (via Motion::validate) when an observed value is not finite.
BAN_API Motion motion_from_tensors(const Motion& like, const at::Tensor& positions, const at::Tensor& observed);
BAN_API Motion motion_from_tensors(Skeleton skeleton, double fps, const at::Tensor& positions,
                                   const at::Tensor& observed);

}  // namespace ban
