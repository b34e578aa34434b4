// Links only ban::core: reads nothing from LibTorch at build time. Fills a gap with the spline,
// then with the shipped BAN model, which loads libban_torch on first use.
#include <cmath>
#include <cstdio>

#include "ban/cmu_skeleton.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/recover.hpp"
#include "ban/recover/backend.hpp"
#include "ban/version.hpp"

int main() {
  ban::Motion motion = ban::Motion::make(ban::cmu_skeleton(), 90, 30.0);
  for (std::size_t f = 0; f < motion.frames(); ++f)
    for (std::size_t j = 0; j < motion.joints(); ++j)
      for (int a = 0; a < 3; ++a)
        motion.at(f, j, a) = 10.0 * std::sin(0.05 * static_cast<double>(f) + static_cast<double>(j + a));
  for (std::size_t f = 30; f < 45; ++f) {
    motion.observed[f * motion.joints() + 5] = 0;
    for (int a = 0; a < 3; ++a) motion.at(f, 5, a) = std::nan("");
  }
  const ban::Motion spline = ban::SplineFiller().fill(motion);
  if (ban::network_backend_loaded()) return 1;  // nothing so far needed the network
  const ban::Recoverer recoverer;               // the installed models/ban-cmu31.pt
  const ban::Recovery r = recoverer.recover(motion);
  if (!ban::network_backend_loaded() || r.stats.filled != 15) return 2;
  for (double v : r.motion.positions)
    if (!std::isfinite(v)) return 3;
  std::printf("libban %s core consumer: spline and %s filled %zu samples; backend %s\n", ban::version(),
              recoverer.name().c_str(), r.stats.filled, ban::network_backend_path().c_str());
  return 0;
}
