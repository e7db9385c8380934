// The control loop on simulated time, one thread driving every activity period by
// period, so each figure is exact: N frames in -> N packets out, sequence numbers
// without a gap, no-input periods flagged, missed periods counted, the decoded
// packets equal to an offline frame step over the same frames.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <thread>
#include <string>
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/loop/bare_periodic_loop.hpp"
#include "engine/loop/control_loop.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "engine/runtime/frame_step.hpp"
#include "hal/sim/recording_sink.hpp"
#include "hal/sim/simulated_clock.hpp"
#include "hal/sim/simulated_gpio.hpp"
#include "hal/sim/simulated_source.hpp"
#include "platform/linux/monotonic_clock.hpp"
#include "platform/linux/realtime.hpp"
#include "tests/engine/runtime/step_tables.hpp"

namespace kata {
namespace {

constexpr std::int64_t kPeriodNs = 33'333'333;  // 30 Hz, as the loop rounds it

// A user sweeping through every primitive of the step tables, `frames` frames at 30 Hz.
Recording sweep_recording(const test::StepTablesShape& shape, std::size_t frames) {
  MarkerLayout layout;
  for (std::size_t u = 0; u < shape.markers; ++u) layout.labels.push_back("U" + std::to_string(u));
  Recording rec(layout, 30.0);
  const std::size_t per_primitive = 25;
  for (std::size_t i = 0; i < frames; ++i) {
    const std::size_t which = (i / per_primitive) % (shape.motions * shape.primitives);
    const double s = static_cast<double>(i % per_primitive) / (per_primitive - 1);
    const Frame f = test::step_user_frame(shape, which / shape.primitives, which % shape.primitives, s);
    std::vector<Vec3f> positions(shape.markers);
    std::vector<bool> valid(shape.markers);
    for (std::size_t u = 0; u < shape.markers; ++u) {
      positions[u] = f.position_mm[u];
      valid[u] = f.valid[u];
    }
    rec.append_frame(positions, valid);
  }
  return rec;
}

struct Rig {
  test::StepTablesShape shape;
  Tables tables = test::step_tables(shape);
  FrameStep step{tables, FrameStepParams{}};
  StepProcessor processor{step};
  SimulatedClock clock{1'000'000'000};
  RecordingSink sink{4096, 64, &clock};
  SimulatedGpio gpio;
};

// Runs the loop to its end: per period, wake, take every frame due, serve, send.
void run_to_end(ControlLoop& loop, std::size_t max_periods = 100000) {
  for (std::size_t i = 0; i < max_periods; ++i) {
    loop.wait_period();
    while (loop.acquire_once(0) == SourceStatus::kFrame) {
    }
    const bool served = loop.serve_period();
    loop.drain_output();
    if (!served) return;
  }
  FAIL() << "the loop did not end";
}

std::vector<PosePacket> decoded(const RecordingSink& sink) {
  std::vector<PosePacket> out;
  for (std::size_t i = 0; i < sink.size(); ++i) {
    PosePacket p;
    const PoseDecodeError error = decode_pose_packet(sink.packet(i), p);
    EXPECT_EQ(error, PoseDecodeError::kNone) << "packet " << i << ": " << describe(error);
    out.push_back(p);
  }
  return out;
}

SimulatedSourceOptions starting_at_first_deadline(SimulatedClock& clock, std::vector<FrameGap> gaps = {}) {
  SimulatedSourceOptions options;
  // Each frame arrives half a period before the deadline of its period, so rounding of
  // 1/30 s to whole nanoseconds never moves a frame into the next period.
  options.start_ns = clock.now_ns() + kPeriodNs / 2;
  options.gaps = std::move(gaps);
  return options;
}

TEST(ControlLoop, NFramesInGiveNPacketsOutWithoutASequenceGapAndNoInputPeriodsFlagged) {
  Rig rig;
  const Recording rec = sweep_recording(rig.shape, 120);
  // Frames 30..34 never arrive: those five periods go out flagged "no new input".
  SimulatedSource source(rec, rig.clock, starting_at_first_deadline(rig.clock, {{30, 5, false}}));
  ControlLoop loop(source, rig.processor, rig.sink, rig.clock, &rig.gpio, ControlLoopOptions{});
  run_to_end(loop);

  const LoopStats s = loop.stats();
  EXPECT_EQ(s.frames_in, 115u);
  EXPECT_EQ(s.frames_stepped, 115u);
  EXPECT_EQ(s.periods, 120u);  // one packet per period, gaps included
  EXPECT_EQ(s.packets_out, 120u);
  EXPECT_EQ(s.no_input_periods, 5u);
  EXPECT_EQ(s.missed_periods, 0u);
  EXPECT_EQ(s.frames_superseded, 0u);
  EXPECT_EQ(s.frame_queue_drops, 0u);
  EXPECT_EQ(s.packet_queue_drops, 0u);
  EXPECT_TRUE(loop.control_done());
  EXPECT_EQ(rig.gpio.latency_toggles(), 120u);
  EXPECT_FALSE(rig.gpio.status_led());  // off once the run is over

  const std::vector<PosePacket> packets = decoded(rig.sink);
  ASSERT_EQ(packets.size(), 120u);
  for (std::size_t i = 0; i < packets.size(); ++i) {
    EXPECT_EQ(packets[i].sequence, i);
    const bool gap = i >= 30 && i < 35;
    EXPECT_EQ((packets[i].flags & kPoseNoInput) != 0, gap) << "packet " << i;
    if (gap) {
      // The display holds the last pose.
      EXPECT_EQ(packets[i].actor_frame, packets[29].actor_frame);
      EXPECT_EQ(packets[i].motion, packets[29].motion);
      EXPECT_EQ(packets[i].flags & kPoseSwitched, 0);
    }
    EXPECT_GE(packets[i].send_time_ns, packets[i].capture_time_ns);
  }

  // The same frames through a frame step of their own: the same decisions.
  FrameStep offline(rig.tables, FrameStepParams{});
  std::size_t packet = 0;
  for (std::size_t f = 0; f < rec.frame_count(); ++f, ++packet) {
    if (f == 30) packet += 5;
    if (f >= 30 && f < 35) {
      --packet;
      continue;
    }
    const PoseOutput expected = offline.step(rec.frame(f));
    ASSERT_LT(packet, packets.size());
    EXPECT_EQ(packets[packet].actor_frame, expected.actor_frame) << "frame " << f;
    EXPECT_EQ(packets[packet].motion, expected.motion) << "frame " << f;
    EXPECT_EQ(packets[packet].primitive, expected.primitive) << "frame " << f;
    EXPECT_EQ(packets[packet].flags, expected.flags) << "frame " << f;
  }
}

TEST(ControlLoop, ALateWakeUpSkipsAndCountsTheMissedPeriodsInsteadOfBursting) {
  Rig rig;
  const Recording rec = sweep_recording(rig.shape, 60);
  SimulatedSource source(rec, rig.clock, starting_at_first_deadline(rig.clock));
  ControlLoop loop(source, rig.processor, rig.sink, rig.clock, &rig.gpio, ControlLoopOptions{});
  for (int i = 0; i < 10; ++i) {
    loop.wait_period();
    while (loop.acquire_once(0) == SourceStatus::kFrame) {
    }
    ASSERT_TRUE(loop.serve_period());
    loop.drain_output();
  }
  // A scheduling spike: the 11th wake-up comes 2.25 periods late.
  rig.clock.oversleep_next(kPeriodNs * 9 / 4);
  run_to_end(loop);

  const LoopStats s = loop.stats();
  EXPECT_EQ(s.missed_periods, 2u);
  // The three frames due meanwhile: the newest is stepped, the two older superseded.
  EXPECT_EQ(s.frames_superseded, 2u);
  EXPECT_EQ(s.frames_in, 60u);
  EXPECT_EQ(s.frames_stepped, 58u);
  EXPECT_EQ(s.periods, 58u);
  EXPECT_EQ(s.no_input_periods, 0u);
  EXPECT_GE(s.wake_max_us, 2.25 * kPeriodNs / 1000 - 1);
  const std::vector<PosePacket> packets = decoded(rig.sink);
  ASSERT_EQ(packets.size(), 58u);
  for (std::size_t i = 0; i < packets.size(); ++i) EXPECT_EQ(packets[i].sequence, i);
}

TEST(ControlLoop, EachStageOfAFreshFrameIsTimedInItsHistogram) {
  Rig rig;
  const Recording rec = sweep_recording(rig.shape, 30);
  SimulatedSource source(rec, rig.clock, starting_at_first_deadline(rig.clock, {{10, 2, false}}));
  ControlLoop loop(source, rig.processor, rig.sink, rig.clock, &rig.gpio, ControlLoopOptions{});
  for (;;) {
    rig.clock.oversleep_next(3'000);  // every wake-up 3 us late
    loop.wait_period();
    while (loop.acquire_once(0) == SourceStatus::kFrame) {
    }
    rig.clock.advance(5'000);  // 5 us between arrival and control taking the frame
    const bool served = loop.serve_period();
    rig.clock.advance(7'000);  // 7 us before output writes the packet
    loop.drain_output();
    if (!served) break;
  }
  // 28 fresh frames (two never arrive): each stage saw each of them once; the two
  // no-input packets carry no frame and are timed by nothing.
  const LatencyHistogram::Summary queue = loop.latency(LoopLatency::kArrivalToDequeue).summary();
  const LatencyHistogram::Summary step = loop.latency(LoopLatency::kDequeueToStepEnd).summary();
  const LatencyHistogram::Summary output = loop.latency(LoopLatency::kStepEndToWritten).summary();
  const LatencyHistogram::Summary whole = loop.latency(LoopLatency::kArrivalToWritten).summary();
  const LatencyHistogram::Summary wake = loop.latency(LoopLatency::kWakeLateness).summary();
  for (const auto* s : {&queue, &step, &output, &whole}) EXPECT_EQ(s->count, 28u);
  EXPECT_EQ(queue.min_ns, 5'000);
  EXPECT_EQ(queue.max_ns, 5'000);
  EXPECT_EQ(step.max_ns, 0);  // the simulated clock stands still during the step
  EXPECT_EQ(output.p50_us, 7);
  EXPECT_EQ(whole.p999_us, 12);
  EXPECT_DOUBLE_EQ(whole.mean_ns, 12'000.0);
  EXPECT_EQ(wake.count, 31u);  // every period, the last (which ends the run) included
  EXPECT_EQ(wake.p99_us, 3);
  EXPECT_EQ(loop.stats().latency_p99_us, 12);  // the stats line's latency is end to end
}

TEST(ControlLoop, ControlRunsInWindowsAndUnpacedWithoutSleeping) {
  Rig rig;
  const Recording rec = sweep_recording(rig.shape, 1000);
  SimulatedSourceOptions looped;
  looped.loop = true;
  SimulatedSource source(rec, rig.clock, looped);
  ControlLoopOptions options;
  options.source_paced_by_loop = true;
  options.packet_queue_capacity = 64;
  ControlLoop loop(source, rig.processor, rig.sink, rig.clock, &rig.gpio, options);
  // A window of ten periods: deadlines 1..10 periods from now are before its end.
  const std::int64_t start = rig.clock.now_ns();
  EXPECT_TRUE(loop.run_control_until(start + 10 * kPeriodNs + 1));
  EXPECT_EQ(loop.stats().periods, 10u);
  EXPECT_EQ(loop.drain_output(), 10u);
  // Time passes outside the loop (a bare loop's window): the next window starts afresh,
  // so none of it counts as missed periods.
  rig.clock.advance(50 * kPeriodNs);
  EXPECT_TRUE(loop.run_control_until(rig.clock.now_ns() + 5 * kPeriodNs + 1));
  EXPECT_EQ(loop.stats().periods, 15u);
  EXPECT_EQ(loop.stats().missed_periods, 0u);
  loop.request_stop();
  EXPECT_FALSE(loop.run_control_until(INT64_MAX));
  EXPECT_TRUE(loop.control_done());

  // Unpaced: no sleep at all; a window ends when the clock reaches its end.
  ControlLoopOptions unpaced = options;
  unpaced.unpaced = true;
  ControlLoop fast(source, rig.processor, rig.sink, rig.clock, &rig.gpio, unpaced);
  const std::uint64_t sleeps = rig.clock.sleeps();
  EXPECT_TRUE(fast.run_control_until(rig.clock.now_ns()));  // already at its end: nothing served
  EXPECT_EQ(fast.stats().periods, 0u);
  EXPECT_EQ(rig.clock.sleeps(), sleeps);
  fast.request_stop();
  EXPECT_FALSE(fast.run_control_until(INT64_MAX));
  EXPECT_EQ(fast.latency(LoopLatency::kWakeLateness).count(), 0u);
}

TEST(BarePeriodicLoop, SleepsToEachDeadlineOfTheWindowAndRecordsItsLateness) {
  SimulatedClock clock(1'000'000'000);
  BarePeriodicLoop bare(clock, 30.0, 1000);
  EXPECT_THROW(BarePeriodicLoop(clock, 0.0, 1000), std::invalid_argument);
  const std::int64_t start = clock.now_ns();
  EXPECT_EQ(bare.run_until(start + 10 * kPeriodNs + 1), 10u);
  EXPECT_EQ(clock.now_ns(), start + 10 * kPeriodNs);  // woke exactly at the last deadline
  EXPECT_EQ(bare.lateness().count(), 10u);
  EXPECT_EQ(bare.lateness().max_ns(), 0);
  // One wake-up 1.5 periods late: its lateness is recorded and the passed deadline skipped.
  clock.oversleep_next(kPeriodNs * 3 / 2);
  EXPECT_EQ(bare.run_until(clock.now_ns() + 10 * kPeriodNs + 1), 9u);
  EXPECT_EQ(bare.missed_periods(), 1u);
  EXPECT_EQ(bare.periods(), 19u);
  EXPECT_EQ(bare.lateness().max_ns(), kPeriodNs * 3 / 2);
}

TEST(ControlLoop, LinkFailuresAndAFullPacketQueueAreCounted) {
  Rig rig;
  const Recording rec = sweep_recording(rig.shape, 40);
  SimulatedSource source(rec, rig.clock, starting_at_first_deadline(rig.clock));
  ControlLoopOptions options;
  options.packet_queue_capacity = 2;
  ControlLoop loop(source, rig.processor, rig.sink, rig.clock, &rig.gpio, options);
  rig.sink.fail_next(3);
  // Four periods with output stalled, then a fifth that queues before output resumes:
  // two packets queue, three are dropped.
  for (int i = 0; i < 4; ++i) {
    loop.wait_period();
    while (loop.acquire_once(0) == SourceStatus::kFrame) {
    }
    ASSERT_TRUE(loop.serve_period());
  }
  run_to_end(loop);
  const LoopStats s = loop.stats();
  EXPECT_EQ(s.periods, 40u);
  EXPECT_EQ(s.packet_queue_drops, 3u);
  EXPECT_EQ(s.sink_failures, 3u);
  EXPECT_EQ(s.packets_out, 34u);
  EXPECT_EQ(rig.gpio.latency_toggles(), 34u);  // only packets the sink took
  // Every packet the sink took was produced by the loop, in order: the receiver sees
  // the drops and failures as gaps in the sequence.
  const std::vector<PosePacket> packets = decoded(rig.sink);
  ASSERT_EQ(packets.size(), 34u);
  for (std::size_t i = 1; i < packets.size(); ++i) EXPECT_GT(packets[i].sequence, packets[i - 1].sequence);
  EXPECT_EQ(packets.back().sequence, 39u);
}

TEST(ControlLoop, MaxFramesAndStopEndTheRun) {
  Rig rig;
  const Recording rec = sweep_recording(rig.shape, 100);
  SimulatedSourceOptions looping = starting_at_first_deadline(rig.clock);
  looping.loop = true;
  SimulatedSource source(rec, rig.clock, looping);
  ControlLoopOptions options;
  options.max_frames = 250;
  ControlLoop loop(source, rig.processor, rig.sink, rig.clock, nullptr, options);
  run_to_end(loop);
  EXPECT_EQ(loop.stats().frames_stepped, 250u);
  EXPECT_EQ(rig.sink.size(), 250u);

  RecordingSink sink2(64, 64, &rig.clock);
  SimulatedSource source2(rec, rig.clock, starting_at_first_deadline(rig.clock));
  ControlLoop stopped(source2, rig.processor, sink2, rig.clock, nullptr, ControlLoopOptions{});
  stopped.request_stop();
  stopped.wait_period();
  EXPECT_FALSE(stopped.serve_period());
  EXPECT_TRUE(stopped.control_done());
  EXPECT_EQ(sink2.size(), 0u);
}

// The four activities on their own threads (the thread table's, the real clock), the
// source a generator at 1 kHz against a 500 Hz loop: the counters add up and the
// packets come out in order. Run under the tsan preset, it is the loop's race check.
TEST(ControlLoop, OnRealThreadsTheCountersAddUpAndPacketsStayInOrder) {
  test::StepTablesShape shape;
  const Tables tables = test::step_tables(shape);
  FrameStep step(tables, FrameStepParams{});
  MonotonicClock clock;
  RecordingSink sink(20000, 64, &clock);
  SimulatedGpio gpio;
  MarkerLayout layout;
  for (const auto& label : tables.user_markers) layout.labels.push_back(label);
  SimulatedSource source(
      layout, 1000.0,
      [&shape](std::uint64_t index, Frame& out) {
        out = test::step_user_frame(shape, 0, index % 2, static_cast<double>(index % 50) / 49.0);
        return index < 1500;
      },
      clock);
  ControlLoopOptions options;
  options.rate_hz = 500.0;
  options.frame_queue_capacity = 64;
  options.packet_queue_capacity = 64;
  StepProcessor processor(step);
  ControlLoop loop(source, processor, sink, clock, &gpio, options);
  std::vector<RealtimeThread> threads;
  threads.push_back(RealtimeThread::start(thread_spec(ThreadRole::kOutput), [&loop] { loop.run_output(); }));
  threads.push_back(RealtimeThread::start(thread_spec(ThreadRole::kControl), [&loop] { loop.run_control(); }));
  threads.push_back(RealtimeThread::start(thread_spec(ThreadRole::kAcquisition), [&loop] { loop.run_acquisition(); }));
  // Housekeeping's reads race with nothing: every counter is atomic.
  for (int i = 0; i < 200 && !loop.finished(); ++i) {
    char line[512];
    format_stats_line(loop.stats(), line, sizeof line);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  loop.request_stop();
  for (RealtimeThread& t : threads) t.join();
  ASSERT_TRUE(loop.finished());
  const LoopStats s = loop.stats();
  EXPECT_EQ(s.frames_in, 1500u);
  EXPECT_EQ(s.frames_in, s.frames_stepped + s.frames_superseded + s.frame_queue_drops);
  EXPECT_EQ(s.periods, s.frames_stepped + s.no_input_periods);
  EXPECT_EQ(s.periods, s.packets_out + s.packet_queue_drops + s.sink_failures);
  EXPECT_GT(s.frames_superseded, 0u);  // two frames per period: one of them superseded
  EXPECT_EQ(gpio.latency_toggles(), s.packets_out);
  const std::vector<PosePacket> packets = decoded(sink);
  ASSERT_EQ(packets.size(), s.packets_out);
  for (std::size_t i = 1; i < packets.size(); ++i) ASSERT_GT(packets[i].sequence, packets[i - 1].sequence);
}

TEST(ControlLoop, TheStatsLineNamesEveryFigure) {
  LoopStats s;
  s.frames_in = 11;
  s.packets_out = 22;
  s.missed_periods = 3;
  s.bad_input = 4;
  s.latency_p50_us = 5;
  s.latency_p99_us = 6;
  s.latency_max_us = 7;
  char line[512];
  const std::size_t n = format_stats_line(s, line, sizeof line);
  const std::string text(line, n);
  for (const char* part : {"frames in 11", "packets out 22", "overruns 3", "bad input 4", "p50 5", "p99 6", "max 7",
                           "frame queue 0", "packet queue 0"}) {
    EXPECT_NE(text.find(part), std::string::npos) << part << " in: " << text;
  }
  char tiny[8];
  EXPECT_EQ(format_stats_line(s, tiny, sizeof tiny), 7u);
}

TEST(ControlLoop, RefusesOptionsOutOfRange) {
  Rig rig;
  const Recording rec = sweep_recording(rig.shape, 4);
  SimulatedSource source(rec, rig.clock);
  ControlLoopOptions bad;
  bad.rate_hz = 0.0;
  EXPECT_THROW(ControlLoop(source, rig.processor, rig.sink, rig.clock, nullptr, bad), std::invalid_argument);
  bad = ControlLoopOptions{};
  bad.frame_queue_capacity = 0;
  EXPECT_THROW(ControlLoop(source, rig.processor, rig.sink, rig.clock, nullptr, bad), std::invalid_argument);
}

}  // namespace
}  // namespace kata
