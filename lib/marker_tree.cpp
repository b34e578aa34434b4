#include "ban/marker_tree.hpp"

#include <cmath>
#include <limits>

#include "ban/error.hpp"

namespace ban {

namespace {

// Pooled count, sum and sum of squares of the distance (in metres) of every pair (a < b), row-major over a
// (upper triangle of a J x J table).
struct PairStats {
  std::size_t joints = 0;
  std::vector<double> n, sum, sq;
  std::vector<double> seen;  // frames each marker is observed in

  explicit PairStats(std::size_t j) : joints(j), n(j * j, 0.0), sum(j * j, 0.0), sq(j * j, 0.0), seen(j, 0.0) {}

  void add(const Motion& clip) {
    const double metres = clip.unit != Unit::File       ? metres_per(clip.unit)
                          : clip.file_unit_metres > 0.0 ? clip.file_unit_metres
                                                        : 1.0;
    for (std::size_t t = 0; t < clip.frames(); ++t) {
      const double* pose = clip.pose(t);
      for (std::size_t a = 0; a < joints; ++a) {
        if (!clip.is_observed(t, a)) continue;
        seen[a] += 1.0;
        for (std::size_t b = a + 1; b < joints; ++b) {
          if (!clip.is_observed(t, b)) continue;
          const double dx = pose[3 * a] - pose[3 * b], dy = pose[3 * a + 1] - pose[3 * b + 1],
                       dz = pose[3 * a + 2] - pose[3 * b + 2];
          const double d = metres * std::sqrt(dx * dx + dy * dy + dz * dz);
          n[a * joints + b] += 1.0;
          sum[a * joints + b] += d;
          sq[a * joints + b] += d * d;
        }
      }
    }
  }

  double spread(std::size_t a, std::size_t b, std::size_t min_frames) const {
    if (a > b) std::swap(a, b);
    const std::size_t k = a * joints + b;
    if (n[k] < static_cast<double>(std::max<std::size_t>(min_frames, 1))) return std::nan("");
    const double mean = sum[k] / n[k];
    return std::sqrt(std::max(0.0, sq[k] / n[k] - mean * mean));
  }
};

PairStats pooled(const std::vector<const Motion*>& clips) {
  if (clips.empty() || clips.front() == nullptr) throw ArgumentError("a marker tree needs at least one clip");
  const Skeleton& first = clips.front()->skeleton;
  PairStats stats(first.size());
  for (const Motion* clip : clips) {
    if (clip == nullptr || clip->skeleton.names() != first.names()) {
      throw SkeletonError("a marker tree needs clips with the same marker names in the same order",
                          clip == nullptr ? std::string() : clip->source);
    }
    stats.add(*clip);
  }
  return stats;
}

}  // namespace

double distance_spread(const std::vector<const Motion*>& clips, std::size_t a, std::size_t b,
                       const MarkerTreeOptions& options) {
  const PairStats stats = pooled(clips);
  if (a >= stats.joints || b >= stats.joints || a == b) throw ArgumentError("distance_spread: bad marker pair");
  return stats.spread(a, b, options.min_frames);
}

Skeleton rigid_marker_tree(const std::vector<const Motion*>& clips, const MarkerTreeOptions& options) {
  const PairStats stats = pooled(clips);
  std::vector<int> parents(stats.joints, -1);
  for (std::size_t j = 1; j < stats.joints; ++j) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < j; ++i) {
      if (stats.n[i * stats.joints + j] < options.min_share * stats.seen[j]) continue;
      const double v = stats.spread(i, j, options.min_frames);
      if (v <= options.max_spread && v < best) best = v, parents[j] = static_cast<int>(i);  // NaN: never
    }
  }
  return Skeleton(clips.front()->skeleton.names(), parents);
}

}  // namespace ban
