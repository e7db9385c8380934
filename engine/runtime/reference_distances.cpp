#include "engine/runtime/reference_distances.hpp"

#include "engine/core/build_info.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace kata {

namespace {

// A coordinate beyond a kilometre is a corrupt sample, not a marker: treated as invalid
// (also keeps the squared differences finite, so a zero weight never meets infinity).
constexpr double kMaxCoordinateMm = 1.0e6;

bool plausible(double v) { return std::fabs(v) < kMaxCoordinateMm; }  // false for NaN

constexpr std::size_t kBlock = ReferenceDistances::kBlockFrames;

// One value per reference frame of a block: GCC/Clang vector extensions, which every
// target lowers to what it has (one AVX-512 register, two AVX2 or four SSE2/NEON ones),
// so there is one kernel body for every architecture (only the AVX-512 variant's
// widening below is an intrinsic).
using Lanes = float __attribute__((vector_size(kBlock * sizeof(float))));
using QuantisedLanes = std::int16_t __attribute__((vector_size(kBlock * sizeof(std::int16_t))));
// Converting through int32 lets GCC use one widening move and one conversion per
// vector where it can (int16 -> float directly is split into halves and reassembled).
using WideLanes = std::int32_t __attribute__((vector_size(kBlock * sizeof(std::int32_t))));

// Largest quantised magnitude: the reference coordinates use the whole int16 range.
constexpr double kQuantisedMax = 32767.0;

// kBlock quantised coordinates at q as floats, the portable way. (Out-parameters, not
// return values: a vector returned by value would depend on the instruction set's ABI.)
struct PortableWiden {
  void operator()(const std::int16_t* q, Lanes& out) const noexcept {
    QuantisedLanes v;
    std::memcpy(&v, q, sizeof v);
    out = __builtin_convertvector(__builtin_convertvector(v, WideLanes), Lanes);
  }
};

// out[f] = RMS distance over the markers valid in both (see the header), for the `blocks`
// blocks of reference frames laid out as the header describes. The live frame is its
// `count` valid markers: indices live_markers, coordinates live (x, y, z each), all in
// quantisation steps; `step` is the step in mm. *largest_finite: the largest finite
// distance written, or -1. Widen turns 16 stored int16 into Lanes; the variants below
// inline everything (flatten), so that the body is compiled for each one's instruction set.
struct DistanceJob {
  const std::int16_t* reference;
  const float* weights;
  const std::uint32_t* block_weight_row;
  const std::uint16_t* live_markers;
  const float* live;
  std::size_t count;
  std::size_t markers;
  std::size_t blocks;
  float step;
  float* out;
  float* largest_finite;
};

template <typename Widen>
inline void rms_distances(const DistanceJob job) noexcept {
  // Locals, so that the writes through `out` cannot be taken to change them.
  const std::int16_t* const reference = job.reference;
  const float* const weights = job.weights;
  const std::uint32_t* const block_weight_row = job.block_weight_row;
  const std::uint16_t* const live_markers = job.live_markers;
  const float* const live = job.live;
  const std::size_t count = job.count, markers = job.markers, blocks = job.blocks;
  const float step = job.step;
  float* const out = job.out;
  const Widen widen;
  const std::size_t block_values = markers * 3 * kBlock;
  float largest[kBlock];
  std::fill(largest, largest + kBlock, -1.0f);
  Lanes rx, ry, rz;
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::int16_t* block = reference + b * block_values;
    // One sum per axis: three independent chains of additions, not one.
    Lanes sx{}, sy{}, sz{}, n{};
    if (block_weight_row[b] == ReferenceDistances::kAllValid) {
      for (std::size_t i = 0; i < count; ++i) {
        const std::int16_t* r = block + std::size_t{live_markers[i]} * 3 * kBlock;
        widen(r, rx);
        widen(r + kBlock, ry);
        widen(r + 2 * kBlock, rz);
        const Lanes dx = rx - live[3 * i], dy = ry - live[3 * i + 1], dz = rz - live[3 * i + 2];
        sx += dx * dx;
        sy += dy * dy;
        sz += dz * dz;
      }
      n += static_cast<float>(count);
    } else {
      const float* w = weights + std::size_t{block_weight_row[b]} * markers * kBlock;
      Lanes wk;
      for (std::size_t i = 0; i < count; ++i) {
        const std::size_t k = live_markers[i];
        const std::int16_t* r = block + k * 3 * kBlock;
        std::memcpy(&wk, w + k * kBlock, sizeof wk);
        widen(r, rx);
        widen(r + kBlock, ry);
        widen(r + 2 * kBlock, rz);
        const Lanes dx = rx - live[3 * i], dy = ry - live[3 * i + 1], dz = rz - live[3 * i + 2];
        sx += wk * (dx * dx);
        sy += wk * (dy * dy);
        sz += wk * (dz * dz);
        n += wk;
      }
    }
    // n = 0 (no shared marker) makes 0/0: replaced by infinity.
    float mean[kBlock], shared[kBlock];
    const Lanes quotient = (sx + sy + sz) / n;
    std::memcpy(mean, &quotient, sizeof mean);
    std::memcpy(shared, &n, sizeof shared);
    float* o = out + b * kBlock;
#pragma omp simd
    for (std::size_t l = 0; l < kBlock; ++l) {
      o[l] = shared[l] > 0.0f ? step * std::sqrt(mean[l]) : std::numeric_limits<float>::infinity();
      largest[l] = shared[l] > 0.0f && o[l] > largest[l] ? o[l] : largest[l];
    }
  }
  *job.largest_finite = *std::max_element(largest, largest + kBlock);
}

// The portable variant. On x86-64 with GCC it is also compiled for AVX2 + FMA, and the
// loader picks the variant the CPU runs (ifunc), without raising the whole build's
// instruction set. Elsewhere (aarch64: NEON) one version, and in a sanitizer build:
// there the loader would run the ifunc resolver, instrumented, before the sanitizer's
// runtime is set up (ThreadSanitizer crashes at start-up).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !KATA_SANITIZED_BUILD
#define KATA_DISTANCE_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define KATA_DISTANCE_CLONES
#endif

KATA_DISTANCE_CLONES [[gnu::flatten]] void rms_distances_portable(const DistanceJob& job) noexcept {
  rms_distances<PortableWiden>(job);
}

#if defined(__x86_64__) && defined(__GNUC__)
#define KATA_HAVE_AVX512_KERNEL 1
// The AVX-512 variant (chosen at construction when the CPU has AVX-512F): the same body,
// with the widening as one vpmovsxwd and one vcvtdq2ps per 16 coordinates, which GCC's
// generic lowering of the portable widening does not find (it splits it into halves).
struct Avx512Widen {
  [[gnu::target("avx512f")]] void operator()(const std::int16_t* q, Lanes& out) const noexcept {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q));
    // The zero-masking forms with every lane on: the plain ones start from an undefined
    // register, which GCC 12's -Wmaybe-uninitialized reports inside its own header.
    constexpr __mmask16 kEveryLane = 0xFFFF;
    out = _mm512_maskz_cvtepi32_ps(kEveryLane, _mm512_maskz_cvtepi16_epi32(kEveryLane, v));
  }
};

[[gnu::target("avx512f"), gnu::flatten]] void rms_distances_avx512(const DistanceJob& job) noexcept {
  rms_distances<Avx512Widen>(job);
}

bool cpu_has_avx512() { return __builtin_cpu_supports("avx512f"); }
#else
#define KATA_HAVE_AVX512_KERNEL 0
bool cpu_has_avx512() { return false; }
#endif

}  // namespace

ReferenceDistances::ReferenceDistances(const Tables& tables, Kernel kernel)
    : markers_(tables.user_markers.size()), avx512_(kernel == Kernel::kFastest && cpu_has_avx512()) {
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
  blocks_ = (total_frames_ + kBlock - 1) / kBlock;
  // The step: the largest valid magnitude maps to the largest int16.
  double largest = 0.0;
  for (const MotionTable& motion : tables.motions) {
    for (const PrimitiveTable& primitive : motion.primitives) {
      for (std::size_t v = 0; v + 2 < primitive.reference.size(); v += 3) {
        const float* xyz = &primitive.reference[v];
        if (!plausible(xyz[0]) || !plausible(xyz[1]) || !plausible(xyz[2])) continue;
        for (int a = 0; a < 3; ++a) largest = std::max(largest, std::fabs(double{xyz[a]}));
      }
    }
  }
  step_mm_ = largest > 0.0 ? largest / kQuantisedMax : 1.0;
  const double per_mm = 1.0 / step_mm_;
  const auto quantise = [per_mm](float v) {
    return static_cast<std::int16_t>(std::clamp(std::lround(v * per_mm), -32767L, 32767L));
  };
  reference_.assign(blocks_ * markers_ * 3 * kBlock, 0);
  // Validity per block, [marker][lane]; padding frames past the end are invalid.
  std::vector<float> valid(blocks_ * markers_ * kBlock, 0.0f);
  std::size_t frame = 0;
  for (const MotionTable& motion : tables.motions) {
    for (const PrimitiveTable& primitive : motion.primitives) {
      for (std::uint32_t j = 0; j < primitive.reference_frames; ++j, ++frame) {
        const std::size_t b = frame / kBlock, lane = frame % kBlock;
        for (std::size_t k = 0; k < markers_; ++k) {
          const float* xyz = &primitive.reference[(j * markers_ + k) * 3];
          if (!plausible(xyz[0]) || !plausible(xyz[1]) || !plausible(xyz[2])) continue;
          std::int16_t* rows = &reference_[(b * markers_ + k) * 3 * kBlock + lane];
          rows[0] = quantise(xyz[0]);
          rows[kBlock] = quantise(xyz[1]);
          rows[2 * kBlock] = quantise(xyz[2]);
          valid[(b * markers_ + k) * kBlock + lane] = 1.0f;
        }
      }
    }
  }
  block_weight_row_.assign(blocks_, kAllValid);
  const std::size_t block_weights = markers_ * kBlock;
  for (std::size_t b = 0; b < blocks_; ++b) {
    const auto first = valid.begin() + static_cast<std::ptrdiff_t>(b * block_weights);
    const auto last = first + static_cast<std::ptrdiff_t>(block_weights);
    if (std::all_of(first, last, [](float w) { return w == 1.0f; })) continue;
    block_weight_row_[b] = static_cast<std::uint32_t>(weights_.size() / block_weights);
    weights_.insert(weights_.end(), first, last);
  }
  per_step_ = per_mm;
  live_markers_.assign(markers_, 0);
  live_.assign(3 * markers_, 0.0f);
  distances_.assign(blocks_ * kBlock, std::numeric_limits<float>::infinity());
}

bool ReferenceDistances::compute(std::span<const double> coordinates) noexcept {
  std::size_t count = 0;
  for (std::size_t k = 0; k < markers_; ++k) {
    if (3 * k + 2 >= coordinates.size() || !plausible(coordinates[3 * k]) || !plausible(coordinates[3 * k + 1]) ||
        !plausible(coordinates[3 * k + 2])) {
      continue;
    }
    live_markers_[count] = static_cast<std::uint16_t>(k);
    for (std::size_t a = 0; a < 3; ++a) live_[3 * count + a] = static_cast<float>(coordinates[3 * k + a] * per_step_);
    ++count;
  }
  if (count == 0) return false;
  const DistanceJob job{
      reference_.data(), weights_.data(), block_weight_row_.data(),     live_markers_.data(), live_.data(),    count,
      markers_,          blocks_,         static_cast<float>(step_mm_), distances_.data(),    &largest_finite_};
#if KATA_HAVE_AVX512_KERNEL
  if (avx512_) {
    rms_distances_avx512(job);
    return true;
  }
#endif
  rms_distances_portable(job);
  return true;
}

}  // namespace kata
