// A pipeline node: fills the gaps of each clip it is given and reports what it filled. It
// depends only on the ban::GapFiller interface, so tests can inject a fake and a pipeline can
// choose BAN, spline or linear.
#pragma once

#include <ban/fill/gap_filler.hpp>
#include <ban/motion.hpp>

#include <memory>
#include <string>
#include <vector>

namespace plugin {

struct FillReport {
  std::string filler;
  std::size_t frames = 0;
  std::size_t filled = 0;                  // (frame, joint) samples filled
  std::vector<std::string> joints_filled;  // joints that had at least one gap
  bool skipped = false;                    // nothing was missing: the clip passed through
};

class GapFillNode {
 public:
  explicit GapFillNode(std::shared_ptr<const ban::GapFiller> filler);
  // Replaces `clip` by its filled version; throws ban::Error from the filler unchanged.
  FillReport process(ban::Motion& clip) const;

 private:
  std::shared_ptr<const ban::GapFiller> filler_;
};

std::string describe(const FillReport& report);

}  // namespace plugin
