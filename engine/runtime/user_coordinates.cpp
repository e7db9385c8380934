#include "engine/runtime/user_coordinates.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine/tables/tables.hpp"

namespace kata {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The mean of the valid root markers; false when none is valid.
bool root_of(const Frame& frame, std::span<const std::uint16_t> root_markers, Eigen::Vector3d& root) noexcept {
  root = Eigen::Vector3d::Zero();
  int count = 0;
  for (std::uint16_t m : root_markers) {
    if (m >= frame.marker_count || !frame.valid[m]) continue;
    root += frame.position_mm[m].cast<double>();
    ++count;
  }
  if (count > 0) root /= count;
  return count > 0;
}

}  // namespace

void root_relative_coordinates(const Frame& frame, std::span<const std::uint16_t> root_markers, double scale,
                               std::span<double> out) noexcept {
  Eigen::Vector3d root;
  const bool rooted = root_of(frame, root_markers, root);
  for (std::size_t m = 0; m < frame.marker_count; ++m) {
    const bool ok = rooted && frame.valid[m];
    for (int a = 0; a < 3; ++a) {
      out[3 * m + static_cast<std::size_t>(a)] = ok ? (frame.position_mm[m][a] - root[a]) * scale : kNaN;
    }
  }
}

BodySizeCalibration::BodySizeCalibration(std::span<const SizePair> pairs, double reference_size_mm,
                                         std::size_t marker_count, std::size_t capacity)
    : pairs_(pairs.begin(), pairs.end()),
      reference_size_mm_(reference_size_mm),
      markers_(marker_count),
      capacity_(capacity) {
  if (marker_count == 0 || marker_count > kMaxMarkers) {
    throw std::invalid_argument("body-size calibration: " + std::to_string(marker_count) + " markers, need 1 to " +
                                std::to_string(kMaxMarkers));
  }
  if (capacity == 0) throw std::invalid_argument("body-size calibration: needs room for at least 1 frame");
  if (pairs_.empty()) throw std::invalid_argument("body-size calibration: no size pair");
  if (!std::isfinite(reference_size_mm) || !(reference_size_mm > 0)) {
    throw std::invalid_argument("body-size calibration: the reference size must be finite and > 0 mm");
  }
  for (std::size_t i = 0; i < pairs_.size(); ++i) {
    const SizePair& p = pairs_[i];
    if (p.a >= marker_count || p.b >= marker_count || p.a == p.b || !std::isfinite(p.reference_length_mm) ||
        !(p.reference_length_mm > 0)) {
      throw std::invalid_argument("body-size calibration: size pair " + std::to_string(i) +
                                  " needs two distinct markers below " + std::to_string(marker_count) +
                                  " and a reference length > 0");
    }
  }
  length_.assign(capacity * pairs_.size(), kNaN);
  scratch_.resize(capacity);
  ratios_.resize(pairs_.size());
}

BodySizeCalibration::BodySizeCalibration(const Tables& tables, std::size_t capacity)
    : BodySizeCalibration(tables.user_size_pairs, tables.user_reference_size_mm, tables.user_markers.size(), capacity) {
}

void BodySizeCalibration::reset() noexcept { frames_ = 0; }

bool BodySizeCalibration::add(const Frame& frame) noexcept {
  if (frames_ == capacity_ || frame.marker_count < markers_) return false;
  double* row = length_.data() + frames_ * pairs_.size();
  for (std::size_t i = 0; i < pairs_.size(); ++i) {
    const SizePair& p = pairs_[i];
    row[i] = frame.valid[p.a] && frame.valid[p.b]
                 ? (frame.position_mm[p.a].cast<double>() - frame.position_mm[p.b].cast<double>()).norm()
                 : kNaN;
  }
  ++frames_;
  return true;
}

double median_of(std::vector<double>& values, std::size_t n) noexcept {
  const auto begin = values.begin();
  const auto mid = begin + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(begin, mid, begin + static_cast<std::ptrdiff_t>(n));
  if (n % 2 == 1) return *mid;
  const double upper = *mid;
  const double lower = *std::max_element(begin, mid);
  return 0.5 * (lower + upper);
}

double BodySizeCalibration::body_size_mm() noexcept {
  if (frames_ == 0) return kNaN;
  std::size_t measured = 0;
  for (std::size_t i = 0; i < pairs_.size(); ++i) {
    std::size_t seen = 0;
    for (std::size_t f = 0; f < frames_; ++f) {
      const double d = length_[f * pairs_.size() + i];
      if (std::isfinite(d)) scratch_[seen++] = d;
    }
    if (seen == 0 || 2 * seen < frames_) continue;
    ratios_[measured++] = median_of(scratch_, seen) / static_cast<double>(pairs_[i].reference_length_mm);
  }
  if (measured == 0 || 2 * measured < pairs_.size()) return kNaN;
  return reference_size_mm_ * median_of(ratios_, measured);
}

double coordinate_scale(const Tables& tables, double live_body_size_mm) noexcept {
  if (!std::isfinite(live_body_size_mm) || !(live_body_size_mm > 0)) return kNaN;
  return static_cast<double>(tables.user_reference_size_mm) / live_body_size_mm;
}

}  // namespace kata
