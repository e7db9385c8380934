#include "engine/method/user_coordinates.hpp"

#include <limits>

namespace kata {

void root_relative_coordinates(const Frame& frame, std::span<const std::uint16_t> root_markers, double scale,
                               std::span<double> out) noexcept {
  Eigen::Vector3d root = Eigen::Vector3d::Zero();
  int count = 0;
  for (std::uint16_t m : root_markers) {
    if (m >= frame.marker_count || !frame.valid[m]) continue;
    root += frame.position_mm[m].cast<double>();
    ++count;
  }
  if (count > 0) root /= count;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t m = 0; m < frame.marker_count; ++m) {
    const bool ok = count > 0 && frame.valid[m];
    for (int a = 0; a < 3; ++a) {
      out[3 * m + static_cast<std::size_t>(a)] = ok ? (frame.position_mm[m][a] - root[a]) * scale : kNaN;
    }
  }
}

}  // namespace kata
