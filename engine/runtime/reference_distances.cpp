#include "engine/runtime/reference_distances.hpp"

#include <array>
#include <cmath>
#include <limits>

namespace kata {

namespace {

// A coordinate beyond a kilometre is a corrupt sample, not a marker: treated as invalid
// (also keeps the squared differences finite, so a zero weight never meets infinity).
constexpr double kMaxCoordinateMm = 1.0e6;

bool plausible(double v) { return std::fabs(v) < kMaxCoordinateMm; }  // false for NaN

}  // namespace

ReferenceDistances::ReferenceDistances(const Tables& tables)
    : markers_(tables.user_markers.size()) {
  padded_ = (markers_ + kLanes - 1) / kLanes * kLanes;
  for (std::size_t m = 0; m < tables.motions.size(); ++m) {
    const MotionTable& motion = tables.motions[m];
    for (std::size_t p = 0; p < motion.primitives.size(); ++p) {
      Candidate c;
      c.ref.motion = static_cast<std::uint16_t>(m);
      c.ref.primitive = static_cast<std::uint16_t>(p);
      c.first_frame = total_frames_;
      c.frames = motion.primitives[p].reference_frames;
      total_frames_ += c.frames;
      candidates_.push_back(c);
    }
  }
  reference_.assign(total_frames_ * 4 * padded_, 0.0f);
  live_.assign(4 * padded_, 0.0f);
  distances_.assign(total_frames_, std::numeric_limits<float>::infinity());
  std::size_t frame = 0;
  for (const MotionTable& motion : tables.motions) {
    for (const PrimitiveTable& primitive : motion.primitives) {
      for (std::uint32_t j = 0; j < primitive.reference_frames; ++j, ++frame) {
        float* rows = &reference_[frame * 4 * padded_];
        for (std::size_t k = 0; k < markers_; ++k) {
          const float* xyz = &primitive.reference[(j * markers_ + k) * 3];
          if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2])) continue;
          rows[k] = xyz[0];
          rows[padded_ + k] = xyz[1];
          rows[2 * padded_ + k] = xyz[2];
          rows[3 * padded_ + k] = 1.0f;
        }
      }
    }
  }
}

bool ReferenceDistances::compute(std::span<const double> coordinates) noexcept {
  float* lx = &live_[0];
  float* ly = &live_[padded_];
  float* lz = &live_[2 * padded_];
  float* lw = &live_[3 * padded_];
  std::size_t valid = 0;
  for (std::size_t k = 0; k < markers_; ++k) {
    const bool present = 3 * k + 2 < coordinates.size() && plausible(coordinates[3 * k]) &&
                         plausible(coordinates[3 * k + 1]) && plausible(coordinates[3 * k + 2]);
    lx[k] = present ? static_cast<float>(coordinates[3 * k]) : 0.0f;
    ly[k] = present ? static_cast<float>(coordinates[3 * k + 1]) : 0.0f;
    lz[k] = present ? static_cast<float>(coordinates[3 * k + 2]) : 0.0f;
    lw[k] = present ? 1.0f : 0.0f;
    valid += present ? 1 : 0;
  }
  if (valid == 0) return false;

  const std::size_t stride = 4 * padded_;
  for (std::size_t f = 0; f < total_frames_; ++f) {
    const float* rx = &reference_[f * stride];
    const float* ry = rx + padded_;
    const float* rz = ry + padded_;
    const float* rw = rz + padded_;
    // kLanes independent partial sums: the compiler vectorises them without having to
    // reassociate a single floating-point sum (which it may not do without -ffast-math).
    std::array<float, kLanes> sum{};
    std::array<float, kLanes> count{};
    for (std::size_t base = 0; base < padded_; base += kLanes) {
      for (std::size_t lane = 0; lane < kLanes; ++lane) {
        const std::size_t k = base + lane;
        const float w = rw[k] * lw[k];
        const float dx = rx[k] - lx[k];
        const float dy = ry[k] - ly[k];
        const float dz = rz[k] - lz[k];
        sum[lane] += w * (dx * dx + dy * dy + dz * dz);
        count[lane] += w;
      }
    }
    float total = 0.0f, n = 0.0f;
    for (std::size_t lane = 0; lane < kLanes; ++lane) {
      total += sum[lane];
      n += count[lane];
    }
    distances_[f] = n > 0.0f ? std::sqrt(total / n) : std::numeric_limits<float>::infinity();
  }
  return true;
}

}  // namespace kata
