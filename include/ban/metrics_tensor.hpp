// Recovery scores over tensors (ban/metrics.hpp has the definitions): positions [..., J, 3]
// (any leading dims; every leading index is one frame), masks [..., J]. Part of libban's torch
// library.
#pragma once

#include "ban/export.hpp"

#include <ATen/ATen.h>

#include <string>

#include "ban/metrics.hpp"

namespace ban {

// Adds one clip or batch to `acc`: truth/recovered [..., J, 3]; mask [..., J] true = kept in the
// damaged input; truth_observed [..., J] (undefined = all observed). ArgumentError on a shape
// mismatch; otherwise as MetricsAccumulator::add.
BAN_API void add(MetricsAccumulator& acc, const at::Tensor& truth, const at::Tensor& recovered, const at::Tensor& mask,
                 const std::string& label = {}, const at::Tensor& truth_observed = {});

// One clip or batch, the same definitions.
BAN_API Scores score(const Skeleton& skeleton, const at::Tensor& truth, const at::Tensor& recovered,
                     const at::Tensor& mask, const at::Tensor& truth_observed = {});

}  // namespace ban
