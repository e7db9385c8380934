#include "engine/tables/actor_pose.hpp"

#include <array>
#include <cmath>
#include <limits>

namespace kata {

double actor_pose_distance_mm(const Tables& tables, std::size_t motion_index, std::size_t a, std::size_t b) noexcept {
  const MotionTable& motion = tables.motions[motion_index];
  const std::size_t markers = tables.actor_markers.size();
  const float* pa = &motion.actor_positions[a * markers * 3];
  const float* pb = &motion.actor_positions[b * markers * 3];
  std::array<double, 3> ca{}, cb{};
  std::size_t na = 0, nb = 0;
  for (std::size_t m = 0; m < markers; ++m) {
    if (std::isfinite(pa[3 * m])) {
      for (int i = 0; i < 3; ++i) ca[i] += pa[3 * m + i];
      ++na;
    }
    if (std::isfinite(pb[3 * m])) {
      for (int i = 0; i < 3; ++i) cb[i] += pb[3 * m + i];
      ++nb;
    }
  }
  if (na == 0 || nb == 0) return std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 3; ++i) {
    ca[i] /= static_cast<double>(na);
    cb[i] /= static_cast<double>(nb);
  }
  double sum = 0.0;
  std::size_t used = 0;
  for (std::size_t m = 0; m < markers; ++m) {
    if (!std::isfinite(pa[3 * m]) || !std::isfinite(pb[3 * m])) continue;
    double d2 = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double d = (pa[3 * m + i] - ca[i]) - (pb[3 * m + i] - cb[i]);
      d2 += d * d;
    }
    sum += std::sqrt(d2);
    ++used;
  }
  return used > 0 ? sum / static_cast<double>(used) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace kata
