// The torch view of ban::Mask (ban/masking.hpp): [F, J] kBool tensors, true = kept. Part of
// libban's torch library.
#pragma once

#include "ban/export.hpp"

#include <ATen/ATen.h>

#include "ban/masking.hpp"

namespace ban {

// [frames, joints] kBool copy of `mask`.
BAN_API at::Tensor to_tensor(const Mask& mask);
// A Mask from a [F, J] tensor (bool or 0/1 of any type, any device). ArgumentError for any
// other shape.
BAN_API Mask mask_from_tensor(const at::Tensor& mask);
// apply_mask with a tensor mask: mask_from_tensor, then apply_mask.
BAN_API Motion apply_mask(const Motion& motion, const at::Tensor& mask);

}  // namespace ban
