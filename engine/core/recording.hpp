#pragma once
// An offline recording: what the file readers produce and the offline tools (inspect,
// convert, segment, train) consume. Unlike Frame it has no capacity limit and lives on
// the heap; Recording::frame() turns one of its samples into a run-time Frame.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/frame.hpp"

namespace kata {

enum class UpAxis { Y, Z };

// Where a recording came from, for reports: the readers fill it in.
struct SourceInfo {
  std::string format;          // "c3d", "asf/amc", "bvh", "trc", "synth"
  std::string path;            // the file read
  std::string units;           // units of the file as stored ("mm", "m", "asf 0.45 inch", ...)
  UpAxis up_axis = UpAxis::Z;  // the file's vertical axis before conversion
  std::string notes;           // anything a user should know (e.g. "forward kinematics of 31 joints")
};

class Recording {
 public:
  Recording() = default;
  Recording(MarkerLayout layout, double rate_hz);

  const MarkerLayout& layout() const { return layout_; }
  double rate_hz() const { return rate_hz_; }
  std::size_t frame_count() const { return marker_count() == 0 ? 0 : positions_.size() / marker_count(); }
  std::size_t marker_count() const { return layout_.count(); }
  double duration_s() const { return rate_hz_ > 0 ? static_cast<double>(frame_count()) / rate_hz_ : 0.0; }

  // Appends one frame; positions in mm, internal axes. Implausible positions (NaN, inf,
  // beyond kMaxCoordinateMm) are stored as invalid whatever `valid` says.
  void append_frame(const std::vector<Vec3f>& positions_mm, const std::vector<bool>& valid);
  void reserve_frames(std::size_t frames);

  const Vec3f& position(std::size_t frame, std::size_t marker) const {
    return positions_[frame * marker_count() + marker];
  }
  bool valid(std::size_t frame, std::size_t marker) const { return valid_[frame * marker_count() + marker] != 0; }
  std::size_t invalid_sample_count() const;

  // A run-time frame for sample `index`, timestamped at index / rate. Requires
  // marker_count() <= kMaxMarkers (throws std::length_error otherwise).
  Frame frame(std::size_t index) const;

  SourceInfo source;

 private:
  MarkerLayout layout_;
  double rate_hz_ = 0.0;
  std::vector<Vec3f> positions_;     // frame-major: frame * marker_count + marker
  std::vector<std::uint8_t> valid_;  // same indexing, 1 = valid
};

// Converts a position from a right-handed source convention with the given vertical
// axis into kata's (right-handed, Z up): Y-up sources are rotated +90 degrees about X,
// so (x, y, z) becomes (x, -z, y).
inline Vec3f to_internal_axes(const Vec3f& p, UpAxis source_up) {
  return source_up == UpAxis::Z ? p : Vec3f(p.x(), -p.z(), p.y());
}

}  // namespace kata
