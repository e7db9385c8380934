#include "engine/runtime/reference_distances.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace kata {

namespace {

// A coordinate beyond a kilometre is a corrupt sample, not a marker: treated as invalid
// (also keeps the squared differences finite, so a zero weight never meets infinity).
constexpr double kMaxCoordinateMm = 1.0e6;

bool plausible(double v) { return std::fabs(v) < kMaxCoordinateMm; }  // false for NaN

// On x86-64 with GCC the kernel is also compiled for AVX2 and the loader picks the
// variant the CPU runs (ifunc): twice the lanes of the SSE2 baseline, without raising
// the whole build's instruction set. Elsewhere one portable version.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define KATA_DISTANCE_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define KATA_DISTANCE_CLONES
#endif

// out[f] = RMS distance over the markers valid in both (see the header). Reference frame
// f is three rows of `padded` floats (x, y, z) at reference + 3 padded f; its validity
// weights are at weights + padded weight_row[f], or, for kAllValid, all 1 (the common
// case, which then reads a quarter less memory). The live frame is four rows at live
// (x, y, z, weight), live_valid of its weights being 1.
KATA_DISTANCE_CLONES void rms_distances(const float* reference, const float* weights, const std::uint32_t* weight_row,
                                        const float* live, float live_valid, std::size_t padded, std::size_t frames,
                                        float* out) noexcept {
  const float* lx = live;
  const float* ly = live + padded;
  const float* lz = live + 2 * padded;
  const float* lw = live + 3 * padded;
  for (std::size_t f = 0; f < frames; ++f) {
    const float* rx = reference + f * 3 * padded;
    const float* ry = rx + padded;
    const float* rz = ry + padded;
    // An explicit SIMD reduction (built with -fopenmp-simd: vectorisation only, no
    // threads): without it the compiler may not reorder the floating-point sums.
    float total = 0.0f, n = live_valid;
    if (weight_row[f] == ReferenceDistances::kAllValid) {
#pragma omp simd reduction(+ : total)
      for (std::size_t k = 0; k < padded; ++k) {
        const float dx = rx[k] - lx[k];
        const float dy = ry[k] - ly[k];
        const float dz = rz[k] - lz[k];
        total += lw[k] * (dx * dx + dy * dy + dz * dz);
      }
    } else {
      const float* rw = weights + std::size_t{weight_row[f]} * padded;
      n = 0.0f;
#pragma omp simd reduction(+ : total, n)
      for (std::size_t k = 0; k < padded; ++k) {
        const float w = rw[k] * lw[k];
        const float dx = rx[k] - lx[k];
        const float dy = ry[k] - ly[k];
        const float dz = rz[k] - lz[k];
        total += w * (dx * dx + dy * dy + dz * dz);
        n += w;
      }
    }
    out[f] = n > 0.0f ? std::sqrt(total / n) : std::numeric_limits<float>::infinity();
  }
}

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
  reference_.assign(total_frames_ * 3 * padded_, 0.0f);
  weight_row_.assign(total_frames_, kAllValid);
  live_.assign(4 * padded_, 0.0f);
  distances_.assign(total_frames_, std::numeric_limits<float>::infinity());
  std::size_t frame = 0;
  std::vector<float> weight(padded_);
  for (const MotionTable& motion : tables.motions) {
    for (const PrimitiveTable& primitive : motion.primitives) {
      for (std::uint32_t j = 0; j < primitive.reference_frames; ++j, ++frame) {
        float* rows = &reference_[frame * 3 * padded_];
        std::fill(weight.begin(), weight.end(), 0.0f);
        bool all_valid = true;
        for (std::size_t k = 0; k < markers_; ++k) {
          const float* xyz = &primitive.reference[(j * markers_ + k) * 3];
          if (!plausible(xyz[0]) || !plausible(xyz[1]) || !plausible(xyz[2])) {
            all_valid = false;
            continue;
          }
          rows[k] = xyz[0];
          rows[padded_ + k] = xyz[1];
          rows[2 * padded_ + k] = xyz[2];
          weight[k] = 1.0f;
        }
        if (!all_valid) {
          weight_row_[frame] = static_cast<std::uint32_t>(weights_.size() / padded_);
          weights_.insert(weights_.end(), weight.begin(), weight.end());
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
  rms_distances(reference_.data(), weights_.data(), weight_row_.data(), live_.data(), static_cast<float>(valid),
                padded_, total_frames_, distances_.data());
  return true;
}

}  // namespace kata
