#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/resample.hpp"

namespace kata {
namespace {

// Marker A moves along x by 1 mm per frame; B is invalid on frame 5.
Recording ramp(std::size_t frames, double rate) {
  MarkerLayout layout;
  layout.labels = {"A", "B"};
  Recording r(layout, rate);
  for (std::size_t f = 0; f < frames; ++f) {
    r.append_frame({Vec3f(static_cast<float>(f), 0, 0), Vec3f(0, static_cast<float>(f), 0)}, {true, f != 5});
  }
  return r;
}

TEST(Resample, From120To30TakesEveryFourthFrame) {
  const Recording r = resample(ramp(121, 120.0), 30.0);
  EXPECT_DOUBLE_EQ(r.rate_hz(), 30.0);
  ASSERT_EQ(r.frame_count(), 31u);  // frames 0, 4, ..., 120
  for (std::size_t k = 0; k < r.frame_count(); ++k) EXPECT_FLOAT_EQ(r.position(k, 0).x(), static_cast<float>(4 * k));
  EXPECT_TRUE(r.valid(1, 1));  // frame 4; frame 5 is not taken
}

TEST(Resample, BetweenFramesInterpolatesAndInvalidNeighboursInvalidate) {
  const Recording r = resample(ramp(11, 10.0), 20.0);
  ASSERT_EQ(r.frame_count(), 21u);
  EXPECT_FLOAT_EQ(r.position(1, 0).x(), 0.5f);
  EXPECT_FALSE(r.valid(9, 1));   // t = 0.45 s: between frames 4 and 5
  EXPECT_FALSE(r.valid(10, 1));  // t = 0.5 s: frame 5 itself
  EXPECT_FALSE(r.valid(11, 1));  // between 5 and 6
  EXPECT_TRUE(r.valid(12, 1));
}

TEST(Resample, NonPositiveRateIsRefused) {
  EXPECT_THROW(resample(ramp(3, 10.0), 0.0), std::invalid_argument);
  EXPECT_THROW(resample(ramp(3, 10.0), -5.0), std::invalid_argument);
}

TEST(SelectMarkers, KeepsTheNamedMarkersInTheGivenOrder) {
  const Recording r = select_markers(ramp(6, 10.0), {"B", "A"});
  EXPECT_EQ(r.layout().labels, (std::vector<std::string>{"B", "A"}));
  EXPECT_FLOAT_EQ(r.position(3, 0).y(), 3.0f);
  EXPECT_FLOAT_EQ(r.position(3, 1).x(), 3.0f);
  EXPECT_FALSE(r.valid(5, 0));
}

TEST(SelectMarkers, UnknownLabelIsNamedWithTheKnownOnes) {
  try {
    select_markers(ramp(2, 10.0), {"A", "Q"});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "no marker 'Q' in the recording; its markers are: A B");
  }
}

TEST(TurnAboutVertical, TurnsEveryMarkerCounterClockwiseSeenFromAboveAndKeepsHeightAndValidity) {
  const Recording r = turn_about_vertical(ramp(6, 10.0), 90.0);
  ASSERT_EQ(r.frame_count(), 6u);
  EXPECT_EQ(r.layout().labels, (std::vector<std::string>{"A", "B"}));
  EXPECT_DOUBLE_EQ(r.rate_hz(), 10.0);
  // A at (3, 0, 0) goes to (0, 3, 0); B at (0, 3, 0) to (-3, 0, 0).
  EXPECT_NEAR(r.position(3, 0).x(), 0.0f, 1e-5f);
  EXPECT_NEAR(r.position(3, 0).y(), 3.0f, 1e-5f);
  EXPECT_NEAR(r.position(3, 1).x(), -3.0f, 1e-5f);
  EXPECT_NEAR(r.position(3, 1).y(), 0.0f, 1e-5f);
  EXPECT_FALSE(r.valid(5, 1));
  EXPECT_TRUE(r.valid(4, 1));
  // Heights and distances are kept; a full turn back gives the recording again.
  const Recording back = turn_about_vertical(r, -90.0);
  for (std::size_t f = 0; f < 6; ++f) {
    EXPECT_NEAR(back.position(f, 0).x(), static_cast<float>(f), 1e-4f);
    if (back.valid(f, 1)) {
      EXPECT_NEAR(back.position(f, 1).y(), static_cast<float>(f), 1e-4f);
    }
    EXPECT_FLOAT_EQ(back.position(f, 0).z(), 0.0f);
  }
  EXPECT_THROW(turn_about_vertical(r, std::nan("")), std::invalid_argument);
}

TEST(SliceFrames, TakesAClampedRange) {
  const Recording r = slice_frames(ramp(10, 10.0), 3, 100);
  EXPECT_EQ(r.frame_count(), 7u);
  EXPECT_FLOAT_EQ(r.position(0, 0).x(), 3.0f);
}

}  // namespace
}  // namespace kata
