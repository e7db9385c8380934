#include "engine/core/recording.hpp"

#include <algorithm>
#include <stdexcept>

namespace kata {

Recording::Recording(MarkerLayout layout, double rate_hz) : layout_(std::move(layout)), rate_hz_(rate_hz) {}

void Recording::reserve_frames(std::size_t frames) {
  positions_.reserve(frames * marker_count());
  valid_.reserve(frames * marker_count());
}

void Recording::append_frame(const std::vector<Vec3f>& positions_mm, const std::vector<bool>& valid) {
  if (positions_mm.size() != marker_count() || valid.size() != marker_count()) {
    throw std::invalid_argument("Recording::append_frame: " + std::to_string(positions_mm.size()) +
                                " positions for a layout of " + std::to_string(marker_count()) + " markers");
  }
  for (std::size_t i = 0; i < marker_count(); ++i) {
    const bool ok = valid[i] && is_plausible_position(positions_mm[i]);
    positions_.push_back(ok ? positions_mm[i] : Vec3f::Zero());
    valid_.push_back(ok ? 1 : 0);
  }
}

std::size_t Recording::invalid_sample_count() const {
  return static_cast<std::size_t>(std::count(valid_.begin(), valid_.end(), std::uint8_t{0}));
}

Frame Recording::frame(std::size_t index) const {
  if (marker_count() > kMaxMarkers) {
    throw std::length_error("recording has " + std::to_string(marker_count()) + " markers; a frame holds at most " +
                            std::to_string(kMaxMarkers) + " (choose a subset)");
  }
  Frame f;
  f.marker_count = static_cast<std::uint16_t>(marker_count());
  f.sequence = index;
  f.capture_time_ns = rate_hz_ > 0 ? static_cast<std::int64_t>(static_cast<double>(index) * 1e9 / rate_hz_) : 0;
  for (std::size_t m = 0; m < marker_count(); ++m) {
    f.position_mm[m] = position(index, m);
    f.valid[m] = valid(index, m);
  }
  return f;
}

}  // namespace kata
