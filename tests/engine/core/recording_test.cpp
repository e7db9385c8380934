#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "engine/core/recording.hpp"

namespace kata {
namespace {

Recording two_markers() {
  MarkerLayout layout;
  layout.labels = {"A", "B"};
  return Recording(layout, 100.0);
}

TEST(Recording, ImplausiblePositionsAreStoredAsInvalid) {
  Recording r = two_markers();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  r.append_frame({Vec3f(1, 2, 3), Vec3f(nan, 0, 0)}, {true, true});
  r.append_frame({Vec3f(0, inf, 0), Vec3f(0, 0, 2 * kMaxCoordinateMm)}, {true, true});
  r.append_frame({Vec3f(1, 1, 1), Vec3f(2, 2, 2)}, {false, true});
  EXPECT_EQ(r.frame_count(), 3u);
  EXPECT_TRUE(r.valid(0, 0));
  EXPECT_FALSE(r.valid(0, 1));
  EXPECT_FALSE(r.valid(1, 0));
  EXPECT_FALSE(r.valid(1, 1));
  EXPECT_FALSE(r.valid(2, 0));
  EXPECT_TRUE(r.valid(2, 1));
  EXPECT_EQ(r.invalid_sample_count(), 4u);
  EXPECT_DOUBLE_EQ(r.duration_s(), 0.03);
}

TEST(Recording, WrongMarkerCountIsRefused) {
  Recording r = two_markers();
  EXPECT_THROW(r.append_frame({Vec3f(1, 2, 3)}, {true}), std::invalid_argument);
}

TEST(Recording, FrameCarriesPositionsValidityTimeAndSequence) {
  Recording r = two_markers();
  r.append_frame({Vec3f(1, 2, 3), Vec3f(4, 5, 6)}, {true, false});
  r.append_frame({Vec3f(7, 8, 9), Vec3f(4, 5, 6)}, {true, true});
  const Frame f = r.frame(1);
  EXPECT_EQ(f.marker_count, 2);
  EXPECT_EQ(f.sequence, 1u);
  EXPECT_EQ(f.capture_time_ns, 10'000'000);
  EXPECT_EQ(f.position_mm[0], Vec3f(7, 8, 9));
  EXPECT_TRUE(f.valid[1]);
  EXPECT_FALSE(r.frame(0).valid[1]);
}

TEST(Recording, FrameRefusesMoreMarkersThanItsCapacity) {
  MarkerLayout layout;
  for (std::size_t i = 0; i <= kMaxMarkers; ++i) layout.labels.push_back("M" + std::to_string(i));
  Recording r(layout, 30.0);
  r.append_frame(std::vector<Vec3f>(layout.count(), Vec3f::Zero()), std::vector<bool>(layout.count(), true));
  EXPECT_THROW(r.frame(0), std::length_error);
}

TEST(Frame, SetMarkerRejectsNonFiniteAndFarPositions) {
  Frame f;
  f.set_marker(0, Vec3f(1, 2, 3));
  f.set_marker(1, Vec3f(std::numeric_limits<float>::quiet_NaN(), 0, 0));
  f.set_marker(2, Vec3f(0, -2 * kMaxCoordinateMm, 0));
  EXPECT_TRUE(f.valid[0]);
  EXPECT_FALSE(f.valid[1]);
  EXPECT_FALSE(f.valid[2]);
  EXPECT_GE(kMaxMarkers, 64u);
}

TEST(Axes, YUpSourcesAreRotatedToZUp) {
  // Up stays up, forward (+Z in a Y-up file) becomes -Y, handedness is kept.
  EXPECT_EQ(to_internal_axes(Vec3f(0, 1, 0), UpAxis::Y), Vec3f(0, 0, 1));
  EXPECT_EQ(to_internal_axes(Vec3f(0, 0, 1), UpAxis::Y), Vec3f(0, -1, 0));
  EXPECT_EQ(to_internal_axes(Vec3f(1, 0, 0), UpAxis::Y), Vec3f(1, 0, 0));
  const Vec3f x = to_internal_axes(Vec3f(1, 0, 0), UpAxis::Y), y = to_internal_axes(Vec3f(0, 1, 0), UpAxis::Y),
              z = to_internal_axes(Vec3f(0, 0, 1), UpAxis::Y);
  EXPECT_EQ(x.cross(y), z);
  EXPECT_EQ(to_internal_axes(Vec3f(1, 2, 3), UpAxis::Z), Vec3f(1, 2, 3));
}

}  // namespace
}  // namespace kata
