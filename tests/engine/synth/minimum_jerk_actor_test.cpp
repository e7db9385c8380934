#include <cmath>

#include <gtest/gtest.h>

#include "engine/synth/minimum_jerk_actor.hpp"

namespace kata {
namespace {

TEST(MinimumJerk, ProfileStartsAndEndsAtRestAndIsSymmetric) {
  EXPECT_DOUBLE_EQ(minimum_jerk(0), 0);
  EXPECT_DOUBLE_EQ(minimum_jerk(1), 1);
  EXPECT_DOUBLE_EQ(minimum_jerk(0.5), 0.5);
  EXPECT_DOUBLE_EQ(minimum_jerk(-1), 0);
  EXPECT_DOUBLE_EQ(minimum_jerk(2), 1);
  // Peak velocity 1.875 at tau = 0.5 (method.md, section 3).
  const double h = 1e-6;
  EXPECT_NEAR((minimum_jerk(0.5 + h) - minimum_jerk(0.5 - h)) / (2 * h), 1.875, 1e-6);
}

TEST(SynthPunch, HasTheCmuMarkersAndAPlausibleBody) {
  const Recording r = synthesize_punch_actor({});
  EXPECT_EQ(r.marker_count(), 41u);
  EXPECT_DOUBLE_EQ(r.rate_hz(), 120.0);
  EXPECT_EQ(r.frame_count(), static_cast<std::size_t>(std::floor(punch_duration_s({}) * 120)) + 1);
  EXPECT_EQ(r.invalid_sample_count(), 0u);
  const auto at = [&](std::size_t f, const char* label) {
    return r.position(f, static_cast<std::size_t>(r.layout().index_of(label)));
  };
  // Upright, Z up, about 1.7 m tall; feet on the floor.
  EXPECT_GT(at(0, "LFHD").z(), 1600);
  EXPECT_LT(at(0, "LFHD").z(), 1800);
  EXPECT_LT(at(0, "LTOE").z(), 60);
}

TEST(SynthPunch, TheRightFistGoesForwardAndComesBack) {
  const Recording r = synthesize_punch_actor({});
  const auto fist = static_cast<std::size_t>(r.layout().index_of("RFIN"));
  const auto left = static_cast<std::size_t>(r.layout().index_of("LFIN"));
  double reach = 0, left_travel = 0;
  for (std::size_t f = 0; f < r.frame_count(); ++f) {
    reach = std::max(reach, static_cast<double>(r.position(f, fist).y() - r.position(0, fist).y()));
    left_travel = std::max(left_travel, static_cast<double>((r.position(f, left) - r.position(0, left)).norm()));
  }
  EXPECT_GT(reach, 200);                                                                  // it punches forward (+Y)
  EXPECT_LT(left_travel, reach);                                                          // the guard hand moves less
  EXPECT_LT((r.position(r.frame_count() - 1, fist) - r.position(0, fist)).norm(), 1e-3);  // back to guard
}

TEST(SynthPunch, SpeedIsZeroAtRestAndPeaksInsideTheStroke) {
  const SynthActorOptions options;
  const Recording r = synthesize_punch_actor(options);
  const auto fist = static_cast<std::size_t>(r.layout().index_of("RFIN"));
  std::size_t peak_frame = 0;
  double peak = 0;
  for (std::size_t f = 1; f < r.frame_count(); ++f) {
    const double speed = (r.position(f, fist) - r.position(f - 1, fist)).norm() * r.rate_hz();
    if (f < 0.6 * r.rate_hz()) {
      EXPECT_LT(speed, 1e-3) << f;  // rest before the punch
    }
    if (speed > peak) {
      peak = speed;
      peak_frame = f;
    }
  }
  const double t = static_cast<double>(peak_frame) / r.rate_hz();
  EXPECT_GT(t, 0.6);
  EXPECT_LT(t, 1.0);
  EXPECT_GT(peak, 1000);  // a punch: over 1 m/s
}

TEST(SynthPunch, BadOptionsAreRefused) {
  EXPECT_THROW(synthesize_punch_actor({.rate_hz = 0}), std::invalid_argument);
  EXPECT_THROW(synthesize_punch_actor({.rate_hz = 30, .repetitions = 0}), std::invalid_argument);
}

}  // namespace
}  // namespace kata
