// ReplaySource: timing on the injected clock (own rate), the pulled mode, looping and
// the end, label mapping and its errors, resampling; and a real AMC file read at open.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/core/recording.hpp"
#include "hal/replay/replay_source.hpp"
#include "hal/sim/simulated_clock.hpp"
#include "tests/support/mocap_data.hpp"

namespace kata {
namespace {

// Marker m of frame f at (1000 m + f, 2 f, 3); labels M0..M{n-1}; marker 1 occluded in frame 2.
Recording numbered(std::size_t markers, std::size_t frames, double rate_hz) {
  MarkerLayout layout;
  for (std::size_t m = 0; m < markers; ++m) layout.labels.push_back("M" + std::to_string(m));
  Recording rec(layout, rate_hz);
  for (std::size_t f = 0; f < frames; ++f) {
    std::vector<Vec3f> p;
    std::vector<bool> valid;
    for (std::size_t m = 0; m < markers; ++m) {
      p.emplace_back(static_cast<float>(1000 * m + f), static_cast<float>(2 * f), 3.0f);
      valid.push_back(!(f == 2 && m == 1));
    }
    rec.append_frame(p, valid);
  }
  return rec;
}

TEST(ReplaySource, OwnRatePacingDeliversEachFrameWhenDueOnTheClock) {
  SimulatedClock clock(5'000'000'000);
  const Recording rec = numbered(3, 4, 100.0);
  ReplaySource source(rec, "numbered", {"M0", "M1", "M2"}, clock);
  EXPECT_EQ(source.frame_count(), 4u);
  EXPECT_DOUBLE_EQ(source.rate_hz(), 100.0);
  Frame f;
  // Frame 0 is due at once (the first call starts the clock of the replay).
  ASSERT_EQ(source.next_frame(f, 1'000'000), SourceStatus::kFrame);
  EXPECT_EQ(f.capture_time_ns, 5'000'000'000);
  EXPECT_EQ(f.sequence, 0u);
  // Frame 1 is due 10 ms later: a 4 ms wait times out, with the clock at the give-up time.
  EXPECT_EQ(source.next_frame(f, 4'000'000), SourceStatus::kTimeout);
  EXPECT_EQ(clock.now_ns(), 5'004'000'000);
  ASSERT_EQ(source.next_frame(f, 20'000'000), SourceStatus::kFrame);
  EXPECT_EQ(f.capture_time_ns, 5'010'000'000);  // slept to the due time, stamped on delivery
  EXPECT_EQ(f.sequence, 1u);
  EXPECT_FLOAT_EQ(f.position_mm[2].x(), 2001.0f);
  ASSERT_EQ(source.next_frame(f, 20'000'000), SourceStatus::kFrame);
  EXPECT_FALSE(f.valid[1]);  // occluded in the file, occluded live
  EXPECT_TRUE(f.valid[0]);
  ASSERT_EQ(source.next_frame(f, 20'000'000), SourceStatus::kFrame);
  EXPECT_EQ(source.next_frame(f, 20'000'000), SourceStatus::kEnd);
  EXPECT_EQ(source.next_frame(f, 20'000'000), SourceStatus::kEnd);
  EXPECT_EQ(source.counters().frames, 4u);
  EXPECT_EQ(source.counters().bad_input, 0u);
}

TEST(ReplaySource, PulledByTheLoopItDeliversAtOnceAndLoopsWithRisingSequence) {
  SimulatedClock clock(1'000);
  ReplayOptions options;
  options.pacing = ReplayPacing::kPulledByLoop;
  options.loop = true;
  ReplaySource source(numbered(2, 3, 30.0), "numbered", {"M1", "M0"}, clock, options);
  ASSERT_EQ(source.layout().labels, (std::vector<std::string>{"M1", "M0"}));
  Frame f;
  for (std::uint64_t i = 0; i < 10; ++i) {
    ASSERT_EQ(source.next_frame(f, 0), SourceStatus::kFrame);
    EXPECT_EQ(f.sequence, i);
    EXPECT_EQ(f.marker_count, 2u);
    // Markers in the requested order: M1 first (occluded in file frame 2).
    EXPECT_EQ(f.valid[0], i % 3 != 2) << i;
    if (f.valid[0]) {
      EXPECT_FLOAT_EQ(f.position_mm[0].x(), 1000.0f + static_cast<float>(i % 3)) << i;
    }
    EXPECT_FLOAT_EQ(f.position_mm[1].x(), static_cast<float>(i % 3)) << i;
  }
  EXPECT_EQ(clock.now_ns(), 1'000);  // no time of its own
  EXPECT_EQ(source.counters().frames, 10u);
}

TEST(ReplaySource, ResamplesToTheRequestedRate) {
  SimulatedClock clock;
  ReplayOptions options;
  options.rate_hz = 30.0;
  ReplaySource source(numbered(2, 121, 120.0), "numbered", {"M0", "M1"}, clock, options);
  EXPECT_EQ(source.frame_count(), 31u);  // 0, 4, ..., 120
  EXPECT_DOUBLE_EQ(source.rate_hz(), 30.0);
  Frame f;
  ASSERT_EQ(source.next_frame(f, 0), SourceStatus::kFrame);
  ASSERT_EQ(source.next_frame(f, 40'000'000), SourceStatus::kFrame);
  EXPECT_FLOAT_EQ(f.position_mm[0].x(), 4.0f);  // the 120 Hz file's frame 4
}

TEST(ReplaySource, AMissingLabelIsAClearErrorNamingItAndTheFile) {
  SimulatedClock clock;
  try {
    ReplaySource source(numbered(2, 3, 30.0), "walk.c3d", {"M0", "LFHD"}, clock);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("walk.c3d"), std::string::npos) << what;
    EXPECT_NE(what.find("'LFHD'"), std::string::npos) << what;
    EXPECT_NE(what.find("M0, M1"), std::string::npos) << what;  // what it has
  }
  EXPECT_THROW(ReplaySource(Recording(MarkerLayout{{"M0"}}, 30.0), "empty.trc", {"M0"}, clock), std::invalid_argument);
  // No labels asked: every marker of the file, in its order (what kata record replays).
  EXPECT_EQ(ReplaySource(numbered(2, 3, 30.0), "x", {}, clock).layout().labels, (std::vector<std::string>{"M0", "M1"}));
  EXPECT_THROW(ReplaySource(Recording(MarkerLayout{}, 30.0), "x", {}, clock), std::invalid_argument);
  ReplayOptions bad_rate;
  bad_rate.rate_hz = -5.0;
  EXPECT_THROW(ReplaySource(numbered(2, 3, 30.0), "x", {"M0"}, clock, bad_rate), std::invalid_argument);
  EXPECT_THROW(ReplaySource("/nonexistent/file.c3d", {"M0"}, clock), std::runtime_error);
  EXPECT_THROW(ReplaySource("/tmp/file.xyz", {"M0"}, clock), std::runtime_error);
}

class ReplayRealData : public test::RealData {};

TEST_F(ReplayRealData, AnAmcWithItsSkeletonPlaysItsJointsByName) {
  SimulatedClock clock;
  ReplayOptions options;
  options.read.skeleton = path("asfamc/cmu135/135.asf");
  options.rate_hz = 30.0;
  ReplaySource source(path("asfamc/cmu135/135_04.amc"), {"lfoot", "root", "rhand"}, clock, options);
  EXPECT_EQ(source.frame_count(), 329u);  // 1316 frames at 120 Hz -> 0, 4, ..., 1312
  Frame f;
  std::size_t frames = 0;
  while (source.next_frame(f, 1'000'000'000) == SourceStatus::kFrame) {
    ++frames;
    ASSERT_TRUE(f.valid[0] && f.valid[1] && f.valid[2]);
  }
  EXPECT_EQ(frames, 329u);
  // 329 frames at 30 Hz from t = 0: the last is due at 328 / 30 s.
  EXPECT_NEAR(static_cast<double>(f.capture_time_ns), 328e9 / 30.0, 1.0);
  ReplayOptions no_skeleton;
  EXPECT_THROW(ReplaySource(path("asfamc/cmu135/135_04.amc"), {"root"}, clock, no_skeleton), std::runtime_error);
}

}  // namespace
}  // namespace kata
