// What the network sees at missing entries. The paper feeds 0 there (X_cor = X ⊙ M). Feeding a
// per-channel linear interpolation between the nearest observed frames instead gives the
// network the boundary information that makes splines hard to beat on short gaps; the network
// then only has to learn the correction. Both are options of ban::BanModel (input_fill).
#pragma once

#include "ban/export.hpp"
#include "ban/nn/kinds.hpp"

#include <torch/types.h>

#include <string>

namespace ban::nn {

// InputFill (with to_string / parse_input_fill) is in ban/nn/kinds.hpp.

// x, mask: [B, T, D] (mask non-zero = observed). Returns x where observed; at missing entries,
// per (b, d) the linear interpolation in t between the nearest observed frames, the nearest
// observed value before the first / after the last, and 0 in a channel with nothing observed.
// Not differentiable with respect to mask; computed without recording autograd history.
BAN_API torch::Tensor linear_fill(const torch::Tensor& x, const torch::Tensor& mask);

// Applies `fill` (zeros: x with missing entries set to 0).
BAN_API torch::Tensor fill_input(const torch::Tensor& x, const torch::Tensor& mask, InputFill fill);

}  // namespace ban::nn
