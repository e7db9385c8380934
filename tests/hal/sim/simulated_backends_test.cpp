#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/loop/latency_histogram.hpp"
#include "engine/loop/periodic_timer.hpp"
#include "hal/sim/recording_sink.hpp"
#include "hal/sim/simulated_clock.hpp"
#include "hal/sim/simulated_gpio.hpp"
#include "hal/sim/simulated_source.hpp"

namespace kata {
namespace {

constexpr std::int64_t kMs = 1'000'000;

// Two markers; marker 0 at x = 10 * frame, marker 1 occluded on odd frames.
Recording make_recording(std::size_t frames, double rate_hz) {
  Recording recording(MarkerLayout{{"LFHD", "RFHD"}}, rate_hz);
  for (std::size_t f = 0; f < frames; ++f) {
    const float x = 10.0f * static_cast<float>(f);
    recording.append_frame({Vec3f(x, 0, 0), Vec3f(0, x, 0)}, {true, f % 2 == 0});
  }
  return recording;
}

TEST(SimulatedClock, MovesOnlyWhenTold) {
  SimulatedClock clock(5 * kMs);
  EXPECT_EQ(clock.now_ns(), 5 * kMs);
  EXPECT_EQ(clock.now_ns(), 5 * kMs);
  clock.advance(2 * kMs);
  EXPECT_EQ(clock.now_ns(), 7 * kMs);
  clock.advance(-kMs);  // ignored: monotonic
  EXPECT_EQ(clock.now_ns(), 7 * kMs);
  clock.sleep_until(10 * kMs);
  EXPECT_EQ(clock.now_ns(), 10 * kMs);
  clock.sleep_until(3 * kMs);  // in the past: returns at once
  EXPECT_EQ(clock.now_ns(), 10 * kMs);
  clock.oversleep_next(kMs / 2);
  clock.sleep_until(11 * kMs);
  EXPECT_EQ(clock.now_ns(), 11 * kMs + kMs / 2);
  clock.sleep_until(12 * kMs);  // the oversleep was one-shot
  EXPECT_EQ(clock.now_ns(), 12 * kMs);
  EXPECT_EQ(clock.sleeps(), 4u);
}

// The loop's timer, driven by simulated time: periods on the grid, a spike and an
// overrunning period skip deadlines (counted) instead of bursting.
TEST(PeriodicTimerOnSimulatedClock, SkipsAndCountsMissedPeriodsInsteadOfBursting) {
  SimulatedClock clock(0);
  LatencyHistogram latency(1000);
  const std::int64_t period = 33 * kMs;
  PeriodicTimer timer(clock, period, latency);

  PeriodWake wake = timer.wait_next();
  EXPECT_EQ(wake.deadline_ns, period);
  EXPECT_EQ(wake.lateness_ns, 0);

  clock.oversleep_next(250'000);  // a 250 us wake-up latency
  wake = timer.wait_next();
  EXPECT_EQ(wake.deadline_ns, 2 * period);
  EXPECT_EQ(wake.lateness_ns, 250'000);
  EXPECT_EQ(wake.skipped, 0u);

  clock.advance(period * 5 / 2);  // this period's work overran by 2.5 periods
  wake = timer.wait_next();       // deadline 3 passed long ago: served late, at once
  EXPECT_EQ(wake.deadline_ns, 3 * period);
  EXPECT_EQ(wake.skipped, 1u);  // deadline 4 also passed; skipped, not served
  wake = timer.wait_next();
  EXPECT_EQ(wake.deadline_ns, 5 * period);  // back on the grid, no burst
  EXPECT_EQ(wake.lateness_ns, 0);

  EXPECT_EQ(timer.schedule().periods(), 4u);
  EXPECT_EQ(timer.schedule().missed_periods(), 1u);
  EXPECT_EQ(latency.count(), 4u);
  EXPECT_EQ(latency.bin(0), 2u);
  EXPECT_EQ(latency.bin(250), 1u);
  EXPECT_EQ(latency.max_ns(), 2 * period + period / 2 + 250'000 - period);
}

TEST(SimulatedSource, PlaysARecordingAtItsRateStampedByTheClock) {
  SimulatedClock clock(1000 * kMs);
  const Recording recording = make_recording(5, 100.0);  // a frame every 10 ms
  SimulatedSource source(recording, clock);
  EXPECT_EQ(source.layout().labels, recording.layout().labels);
  Frame frame;
  for (std::uint64_t i = 0; i < 5; ++i) {
    ASSERT_EQ(source.next_frame(frame, 100 * kMs), SourceStatus::kFrame);
    EXPECT_EQ(frame.sequence, i);
    EXPECT_EQ(frame.capture_time_ns, 1000 * kMs + static_cast<std::int64_t>(i) * 10 * kMs);
    EXPECT_EQ(frame.marker_count, 2);
    EXPECT_FLOAT_EQ(frame.position_mm[0].x(), 10.0f * static_cast<float>(i));
    EXPECT_EQ(frame.valid[1], i % 2 == 0);
  }
  EXPECT_EQ(source.next_frame(frame, 100 * kMs), SourceStatus::kEnd);
  EXPECT_EQ(source.next_frame(frame, 100 * kMs), SourceStatus::kEnd);
  EXPECT_EQ(source.counters().frames, 5u);
}

TEST(SimulatedSource, TimesOutWhenTheNextFrameIsNotDueYet) {
  SimulatedClock clock(0);
  SimulatedSource source(make_recording(3, 10.0), clock);  // every 100 ms
  Frame frame;
  ASSERT_EQ(source.next_frame(frame, 0), SourceStatus::kFrame);  // frame 0 is due at once
  EXPECT_EQ(source.next_frame(frame, 30 * kMs), SourceStatus::kTimeout);
  EXPECT_EQ(clock.now_ns(), 30 * kMs);  // waited exactly the timeout
  EXPECT_EQ(source.next_frame(frame, 30 * kMs), SourceStatus::kTimeout);
  ASSERT_EQ(source.next_frame(frame, 100 * kMs), SourceStatus::kFrame);
  EXPECT_EQ(frame.sequence, 1u);
  EXPECT_EQ(clock.now_ns(), 100 * kMs);
}

TEST(SimulatedSource, ScriptedGapsWithholdFramesAndCanCountThemAsBadInput) {
  SimulatedClock clock(0);
  SimulatedSourceOptions options;
  options.loop = true;
  options.gaps = {{2, 3, false}, {7, 1, true}};
  SimulatedSource source(make_recording(4, 100.0), clock, options);
  Frame frame;
  std::vector<std::uint64_t> sequences;
  std::vector<float> xs;
  for (int i = 0; i < 6; ++i) {
    ASSERT_EQ(source.next_frame(frame, 1000 * kMs), SourceStatus::kFrame);
    sequences.push_back(frame.sequence);
    xs.push_back(frame.position_mm[0].x());
  }
  EXPECT_EQ(sequences, (std::vector<std::uint64_t>{0, 1, 5, 6, 8, 9}));
  // Looping: grid index 5 is recording frame 1, 8 is frame 0.
  EXPECT_EQ(xs, (std::vector<float>{0, 10, 10, 20, 0, 10}));
  EXPECT_EQ(source.counters().frames, 6u);
  EXPECT_EQ(source.counters().bad_input, 1u);
  // A gap lasts as long on the clock as the frames it withholds.
  EXPECT_EQ(frame.capture_time_ns, 9 * 10 * kMs);
}

TEST(SimulatedSource, AGapLongerThanTheTimeoutReportsTimeouts) {
  SimulatedClock clock(0);
  SimulatedSourceOptions options;
  options.gaps = {{1, 10, false}};
  SimulatedSource source(make_recording(20, 100.0), clock, options);
  Frame frame;
  ASSERT_EQ(source.next_frame(frame, 50 * kMs), SourceStatus::kFrame);
  EXPECT_EQ(source.next_frame(frame, 50 * kMs), SourceStatus::kTimeout);
  EXPECT_EQ(source.next_frame(frame, 50 * kMs), SourceStatus::kTimeout);
  ASSERT_EQ(source.next_frame(frame, 50 * kMs), SourceStatus::kFrame);
  EXPECT_EQ(frame.sequence, 11u);
}

TEST(SimulatedSource, PlaysAGeneratorUntilItEnds) {
  SimulatedClock clock(0);
  SimulatedSource source(
      MarkerLayout{{"A"}}, 30.0,
      [](std::uint64_t index, Frame& out) {
        if (index >= 3) return false;
        out.marker_count = 1;
        out.set_marker(0, Vec3f(static_cast<float>(index), 0, 0));
        return true;
      },
      clock);
  Frame frame;
  for (std::uint64_t i = 0; i < 3; ++i) {
    ASSERT_EQ(source.next_frame(frame, kMs * 100), SourceStatus::kFrame);
    EXPECT_FLOAT_EQ(frame.position_mm[0].x(), static_cast<float>(i));
    EXPECT_EQ(frame.capture_time_ns, std::llround(static_cast<double>(i) * 1e9 / 30.0));
  }
  EXPECT_EQ(source.next_frame(frame, kMs * 100), SourceStatus::kEnd);
}

TEST(SimulatedSource, RefusesUnplayableInput) {
  SimulatedClock clock;
  EXPECT_THROW(SimulatedSource(Recording(MarkerLayout{{"A"}}, 100.0), clock), std::invalid_argument);
  EXPECT_THROW(SimulatedSource(make_recording(3, 0.0), clock), std::invalid_argument);
  MarkerLayout too_many;
  too_many.labels.resize(kMaxMarkers + 1, "M");
  Recording wide(too_many, 100.0);
  wide.append_frame(std::vector<Vec3f>(kMaxMarkers + 1, Vec3f::Zero()), std::vector<bool>(kMaxMarkers + 1, true));
  EXPECT_THROW(SimulatedSource(wide, clock), std::invalid_argument);
  EXPECT_THROW(SimulatedSource(MarkerLayout{{"A"}}, 30.0, SimulatedSource::Generator{}, clock), std::invalid_argument);
}

TEST(RecordingSink, KeepsPacketsWithSendTimes) {
  SimulatedClock clock(42);
  RecordingSink sink(3, 48, &clock);
  const std::array<std::uint8_t, 4> a{1, 2, 3, 4};
  const std::array<std::uint8_t, 48> b{};
  EXPECT_TRUE(sink.send(a));
  clock.advance(10);
  EXPECT_TRUE(sink.send(b));
  ASSERT_EQ(sink.size(), 2u);
  EXPECT_EQ(std::vector<std::uint8_t>(sink.packet(0).begin(), sink.packet(0).end()),
            (std::vector<std::uint8_t>{1, 2, 3, 4}));
  EXPECT_EQ(sink.packet(1).size(), 48u);
  EXPECT_EQ(sink.send_time_ns(0), 42);
  EXPECT_EQ(sink.send_time_ns(1), 52);
  EXPECT_TRUE(sink.packet(2).empty());
  EXPECT_EQ(sink.counters().packets, 2u);
}

TEST(RecordingSink, FullOversizedAndScriptedFailuresAreCountedNotThrown) {
  RecordingSink sink(2, 8);
  const std::array<std::uint8_t, 9> too_long{};
  const std::array<std::uint8_t, 8> ok{};
  EXPECT_FALSE(sink.send(too_long));
  sink.fail_next(2);
  EXPECT_FALSE(sink.send(ok));
  EXPECT_FALSE(sink.send(ok));
  EXPECT_TRUE(sink.send(ok));  // the link is back: one reopen
  EXPECT_TRUE(sink.send(ok));
  EXPECT_FALSE(sink.send(ok));  // full
  const SinkCounters counters = sink.counters();
  EXPECT_EQ(counters.packets, 2u);
  EXPECT_EQ(counters.failures, 4u);
  EXPECT_EQ(counters.reopens, 1u);
  EXPECT_THROW(RecordingSink(0), std::invalid_argument);
}

TEST(SimulatedGpio, ReflectsWhatTheLoopAndTheTestDo) {
  SimulatedGpio gpio;
  Gpio& port = gpio;
  EXPECT_FALSE(port.button_pressed());
  gpio.set_button(true);
  EXPECT_TRUE(port.button_pressed());
  port.set_status_led(true);
  EXPECT_TRUE(gpio.status_led());
  port.toggle_latency_pin();
  EXPECT_TRUE(gpio.latency_pin());
  port.toggle_latency_pin();
  EXPECT_FALSE(gpio.latency_pin());
  EXPECT_EQ(gpio.latency_toggles(), 2u);
}

}  // namespace
}  // namespace kata
