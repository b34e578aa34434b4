// The interface every gap filler implements (BAN, interpolation, the baselines), so a pipeline
// or plugin can depend on it and inject a fake in its own tests. Torch-free.
#pragma once

#include "ban/export.hpp"

#include <memory>
#include <string>

#include "ban/motion.hpp"

namespace ban {

class BAN_API GapFiller {
 public:
  virtual ~GapFiller() = default;
  // A short name ("linear", "spline", "ban", ...).
  virtual std::string name() const = 0;
  // Returns `damaged` with every entry filled: all positions finite, every observed flag set.
  // Entries observed in `damaged` are returned bit for bit. Throws ban::Error on input it cannot
  // fill (e.g. a clip with no observed value at all).
  virtual Motion fill(const Motion& damaged) const = 0;
};

}  // namespace ban
