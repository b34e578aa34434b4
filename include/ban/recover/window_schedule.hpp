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

// The starts (of `starts`, in order) whose window [s, s + window) holds a frame with needed[f]
// set. The recoverer runs only those: a frame's cross-faded estimate is over every window that
// holds it, so the frames it reads come out the same and the windows over fully observed stretches
// are skipped.
BAN_API std::vector<std::size_t> windows_holding(const std::vector<std::size_t>& starts, std::size_t window,
                                                 const std::vector<bool>& needed);

}  // namespace ban
