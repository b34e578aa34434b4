// Where the recoverer's network windows start. Torch-free.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <vector>

namespace ban {

// Start frames of windows of `window` frames over a clip of `frames` frames, overlapping by
// `overlap` (a fraction in [0, 1)): hop = max(1, round(window × (1 − overlap))), starts 0, hop,
// 2·hop, … while a window ends before the clip does, then one window ending at the last frame.
// A clip no longer than one window gets the single start 0. ArgumentError for overlap outside
// [0, 1) or a zero window.
BAN_API std::vector<std::size_t> window_starts(std::size_t frames, std::size_t window, double overlap);

}  // namespace ban
