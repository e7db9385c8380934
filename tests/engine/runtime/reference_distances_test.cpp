#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "engine/runtime/reference_distances.hpp"
#include "tests/engine/runtime/recognition_tables.hpp"

namespace kata {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// d is the RMS, over the markers valid in both frames, of the 3-D marker distances.
TEST(ReferenceDistances, RmsOverTheMarkersValidInBoth) {
  Tables t = test::recognition_tables(2, 2, 4, 11);  // 11 markers: padding is exercised
  // Reference frame 1 of motion 1, primitive 0 loses marker 3.
  float* ref = &t.motions[1].primitives[0].reference[(1 * 11 + 3) * 3];
  ref[1] = std::numeric_limits<float>::quiet_NaN();
  ASSERT_EQ(validate_tables(t), "");
  ReferenceDistances distances(t);
  ASSERT_EQ(distances.candidates(), 4u);
  ASSERT_EQ(distances.total_frames(), 16u);

  std::vector<double> live = test::reference_frame(t, 0, 0, 0);
  live[0] += 30.0;          // marker 0: 30 mm off in x
  live[3 * 5 + 2] -= 40.0;  // marker 5: 40 mm off in z
  live[3 * 7] = kNaN;       // marker 7 occluded
  ASSERT_TRUE(distances.compute(live));
  // 10 markers compared, squared distances 900 and 1600.
  // Within the documented bound of the int16 reference (the header): (sqrt 3 / 2) step.
  const double bound = std::sqrt(3.0) / 2.0 * distances.quantisation_step_mm();
  EXPECT_GT(distances.quantisation_step_mm(), 0.0);
  EXPECT_LT(distances.quantisation_step_mm(), 0.1);  // the tables' coordinates are within 3.2 m
  EXPECT_NEAR(distances.distances()[0], std::sqrt(2500.0 / 10.0), bound + 1e-3);

  for (std::size_t c = 0; c < distances.candidates(); ++c) {
    const PrimitiveRef ref_c = distances.candidate(c);
    for (std::size_t j = 0; j < distances.frames(c); ++j) {
      const PrimitiveTable& p = t.motions[ref_c.motion].primitives[ref_c.primitive];
      double sum = 0.0;
      int n = 0;
      for (std::size_t k = 0; k < 11; ++k) {
        const float* r = &p.reference[(j * 11 + k) * 3];
        if (std::isnan(live[3 * k]) || std::isnan(r[0]) || std::isnan(r[1]) || std::isnan(r[2])) continue;
        for (int a = 0; a < 3; ++a) sum += (live[3 * k + a] - r[a]) * (live[3 * k + a] - r[a]);
        ++n;
      }
      EXPECT_NEAR(distances.distances()[distances.first_frame(c) + j], std::sqrt(sum / n),
                  1e-5 * std::sqrt(sum / n) + bound + 1e-4)
          << "candidate " << c << " frame " << j;
    }
  }
}

TEST(ReferenceDistances, NoSharedMarkerIsInfiniteAndNoValidMarkerIsRefused) {
  Tables t = test::recognition_tables(1, 1, 2, 2);
  for (int a = 0; a < 3; ++a) t.motions[0].primitives[0].reference[a] = std::numeric_limits<float>::quiet_NaN();
  ReferenceDistances distances(t);
  // Only marker 0 valid live; frame 0 of the reference lacks it.
  std::vector<double> live = {1.0, 2.0, 3.0, kNaN, kNaN, kNaN};
  ASSERT_TRUE(distances.compute(live));
  EXPECT_TRUE(std::isinf(distances.distances()[0]));
  EXPECT_TRUE(std::isfinite(distances.distances()[1]));
  EXPECT_EQ(distances.largest_finite_distance(), distances.distances()[1]);
  // Frame 1 losing marker 0 too: every distance infinite, and no largest finite one.
  for (int a = 0; a < 3; ++a) t.motions[0].primitives[0].reference[2 * 3 + a] = std::numeric_limits<float>::quiet_NaN();
  ReferenceDistances none_shared(t);
  ASSERT_TRUE(none_shared.compute(live));
  EXPECT_TRUE(std::isinf(none_shared.distances()[0]));
  EXPECT_TRUE(std::isinf(none_shared.distances()[1]));
  EXPECT_EQ(none_shared.largest_finite_distance(), -1.0f);
  EXPECT_FALSE(distances.compute(std::vector<double>(6, kNaN)));
  EXPECT_FALSE(distances.compute(std::vector<double>{}));
  EXPECT_FALSE(distances.compute(std::vector<double>(6, 2.0e6)));  // beyond 1 km: invalid
}

// The exact definition in double precision, for comparing against the kernel.
double exact_rms(const Tables& t, const ReferenceDistances& distances, std::size_t c, std::size_t j,
                 const std::vector<double>& live) {
  const std::size_t markers = t.user_markers.size();
  const PrimitiveRef ref = distances.candidate(c);
  const PrimitiveTable& p = t.motions[ref.motion].primitives[ref.primitive];
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < markers; ++k) {
    const float* r = &p.reference[(j * markers + k) * 3];
    bool valid = true;
    for (int a = 0; a < 3; ++a) valid = valid && !std::isnan(live[3 * k + a]) && !std::isnan(r[a]);
    if (!valid) continue;
    for (int a = 0; a < 3; ++a) sum += (live[3 * k + a] - r[a]) * (live[3 * k + a] - r[a]);
    ++n;
  }
  return n == 0 ? std::numeric_limits<double>::infinity() : std::sqrt(sum / n);
}

// The kernel works on blocks of ReferenceDistances::kBlockFrames reference frames: a
// frame count that is not a multiple of it (a partial last block), blocks with and
// without an invalid reference marker, and live frames with occluded markers all give
// the definition's value for every reference frame.
TEST(ReferenceDistances, BlocksPartialAndMaskedMatchTheDefinition) {
  Tables t = test::recognition_tables(3, 2, 7, 13);  // 42 frames: 2 full blocks and a partial one
  static_assert(ReferenceDistances::kBlockFrames == 16);
  // An invalid marker in frame 5 of motion 2, primitive 1 (flat frame 40, last block)
  // and in frame 0 of motion 0, primitive 0 (flat frame 0, first block); the middle
  // block stays all valid.
  t.motions[2].primitives[1].reference[(5 * 13 + 12) * 3 + 2] = std::numeric_limits<float>::quiet_NaN();
  t.motions[0].primitives[0].reference[(0 * 13 + 4) * 3] = std::numeric_limits<float>::quiet_NaN();
  ASSERT_EQ(validate_tables(t), "");
  ReferenceDistances distances(t);
  ASSERT_EQ(distances.total_frames(), 42u);
  ASSERT_EQ(distances.distances().size(), 42u);

  const double bound = std::sqrt(3.0) / 2.0 * distances.quantisation_step_mm();
  double worst_error = 0.0;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 40.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> live = test::reference_frame(t, trial % 3, trial % 2, static_cast<std::uint32_t>(trial % 7));
    for (double& v : live) v += noise(rng);
    for (int occluded = 0; occluded < trial % 4; ++occluded) live[3 * (rng() % 13)] = kNaN;
    if (trial == 7) live.resize(3 * 10);  // a short span: markers 10..12 invalid
    ASSERT_TRUE(distances.compute(live));
    live.resize(3 * 13, kNaN);
    float largest = -1.0f;
    for (float v : distances.distances()) largest = std::isfinite(v) ? std::max(largest, v) : largest;
    EXPECT_EQ(distances.largest_finite_distance(), largest) << "trial " << trial;
    for (std::size_t c = 0; c < distances.candidates(); ++c) {
      for (std::size_t j = 0; j < distances.frames(c); ++j) {
        const double expected = exact_rms(t, distances, c, j, live);
        const float got = distances.distances()[distances.first_frame(c) + j];
        if (std::isinf(expected)) {
          EXPECT_TRUE(std::isinf(got)) << "trial " << trial << " candidate " << c << " frame " << j;
        } else {
          EXPECT_NEAR(got, expected, 1e-5 * expected + bound + 1e-4)
              << "trial " << trial << " candidate " << c << " frame " << j;
          worst_error = std::max(worst_error, std::fabs(got - expected));
        }
      }
    }
  }
  // Not only within the bound: it is a bound, and the errors of the markers partly cancel.
  EXPECT_GT(worst_error, 0.0);
  std::printf("worst |d - exact| %.4f mm, bound %.4f mm (step %.4f mm)\n", worst_error, bound,
              distances.quantisation_step_mm());
}

// A reference coordinate that is exactly a multiple of the step is stored exactly, and
// the largest one is (it defines the step): a live frame equal to that reference frame
// has d = 0 to float rounding, whatever the magnitude.
TEST(ReferenceDistances, TheLargestCoordinateIsExactAndAnEqualFrameIsAtZero) {
  Tables t = test::recognition_tables(1, 1, 3, 4);
  for (float& v : t.motions[0].primitives[0].reference) v = std::round(v);
  t.motions[0].primitives[0].reference[0] = 32767.0f;  // step exactly 1 mm
  ReferenceDistances distances(t);
  EXPECT_DOUBLE_EQ(distances.quantisation_step_mm(), 1.0);
  const std::vector<double> live = test::reference_frame(t, 0, 0, 0);
  ASSERT_TRUE(distances.compute(live));
  EXPECT_NEAR(distances.distances()[0], 0.0, 1e-3);
  EXPECT_GT(distances.distances()[1], 1.0);
}

// The kernels (AVX-512 where the CPU has it, the portable one built for AVX2 + FMA or
// the baseline) agree to float rounding on every reference frame, occluded and masked
// cases included. On a CPU without AVX-512 both are the portable kernel and this checks
// only that kFastest chose it.
TEST(ReferenceDistances, FastestAndPortableKernelsAgree) {
  Tables t = test::recognition_tables(4, 3, 23, 30);  // 276 frames: 17 full blocks and a partial one
  t.motions[1].primitives[2].reference[(7 * 30 + 29) * 3 + 1] = std::numeric_limits<float>::quiet_NaN();
  ASSERT_EQ(validate_tables(t), "");
  ReferenceDistances fastest(t);
  ReferenceDistances portable(t, ReferenceDistances::Kernel::kPortable);
  EXPECT_FALSE(portable.uses_avx512());
#if defined(__x86_64__) && defined(__GNUC__)
  EXPECT_EQ(fastest.uses_avx512(), __builtin_cpu_supports("avx512f") != 0);
#else
  EXPECT_FALSE(fastest.uses_avx512());
#endif
  std::printf("fastest kernel: %s\n", fastest.uses_avx512() ? "AVX-512" : "portable");
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 30.0);
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<double> live = test::reference_frame(t, trial % 4, trial % 3, static_cast<std::uint32_t>(trial % 23));
    for (double& v : live) v += noise(rng);
    for (int occluded = 0; occluded < trial % 5; ++occluded) {
      const std::size_t marker = rng() % 30;  // two statements: the draws' order is then fixed on every target
      live[3 * marker + rng() % 3] = kNaN;
    }
    ASSERT_TRUE(fastest.compute(live));
    ASSERT_TRUE(portable.compute(live));
    for (std::size_t f = 0; f < fastest.total_frames(); ++f) {
      const float a = fastest.distances()[f], b = portable.distances()[f];
      if (std::isinf(b)) {
        EXPECT_TRUE(std::isinf(a)) << "trial " << trial << " frame " << f;
      } else {
        EXPECT_NEAR(a, b, 1e-5f * b + 1e-5f) << "trial " << trial << " frame " << f;
      }
    }
    EXPECT_NEAR(fastest.largest_finite_distance(), portable.largest_finite_distance(),
                1e-5f * portable.largest_finite_distance());
  }
}

}  // namespace
}  // namespace kata
