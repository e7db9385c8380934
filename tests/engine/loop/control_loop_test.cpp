// The control loop on simulated time, one thread driving every activity period by
// period, so each figure is exact: N frames in -> N packets out, sequence numbers
// without a gap, no-input periods flagged, missed periods counted, the decoded
// packets equal to an offline frame step over the same frames.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/loop/control_loop.hpp"
#include "engine/protocol/move_event_packet.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "engine/protocol/pose_stream.hpp"
#include "engine/runtime/frame_step.hpp"
#include "hal/net/udp_pose_sink.hpp"
#include "hal/serial/serial_pose_sink.hpp"
#include "hal/sim/recording_sink.hpp"
#include "hal/sim/simulated_clock.hpp"
#include "hal/sim/simulated_gpio.hpp"
#include "hal/sim/simulated_source.hpp"
#include "platform/linux/monotonic_clock.hpp"
#include "platform/linux/realtime.hpp"
#include "tests/engine/runtime/step_tables.hpp"
#include "tests/tools/pose_receivers.hpp"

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

// Everything the sink took, both kinds, decoded as a display decodes it; every packet
// must decode.
struct Decoded {
  std::vector<PosePacket> poses;
  struct Event {
    MoveEventPacket event;
    std::size_t sink_index = 0;    // where in the sink it was
    std::size_t poses_before = 0;  // pose packets before it in the sink
  };
  std::vector<Event> events;
  PoseStreamCounters counters;
};

Decoded decode_all(const RecordingSink& sink) {
  Decoded out;
  PoseStreamDecoder decoder;
  for (std::size_t i = 0; i < sink.size(); ++i) {
    PosePacket pose;
    MoveEventPacket event;
    switch (decoder.decode_datagram(sink.packet(i), pose, event)) {
      case StreamPacketKind::kPose: out.poses.push_back(pose); break;
      case StreamPacketKind::kMoveEvent: out.events.push_back({event, i, out.poses.size()}); break;
      case StreamPacketKind::kRejected:
        ADD_FAILURE() << "packet " << i << " of " << sink.packet(i).size() << " bytes rejected";
        break;
    }
  }
  out.counters = decoder.counters();
  return out;
}

std::vector<PosePacket> decoded(const RecordingSink& sink) { return decode_all(sink).poses; }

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

TEST(ControlLoop, SendingOnControlWritesEachPacketAtTheEndOfItsStep) {
  Rig rig;
  const Recording rec = sweep_recording(rig.shape, 30);
  SimulatedSource source(rec, rig.clock, starting_at_first_deadline(rig.clock, {{10, 2, false}}));
  ControlLoopOptions options;
  options.send_on_control = true;
  ControlLoop loop(source, rig.processor, rig.sink, rig.clock, &rig.gpio, options);
  std::size_t periods = 0;
  for (;;) {
    loop.wait_period();
    while (loop.acquire_once(0) == SourceStatus::kFrame) {
    }
    rig.clock.advance(5'000);
    const std::size_t before = rig.sink.size();
    const bool served = loop.serve_period();
    if (!served) break;
    ++periods;
    // Written by serve_period itself (the pose, and a move event when one completed):
    // nothing waits for output.
    EXPECT_GT(rig.sink.size(), before);
    EXPECT_EQ(loop.drain_output(), 0u);
  }
  EXPECT_EQ(periods, 30u);
  const std::vector<PosePacket> packets = decoded(rig.sink);
  ASSERT_EQ(packets.size(), 30u);
  for (std::size_t i = 0; i < packets.size(); ++i) EXPECT_EQ(packets[i].sequence, i);
  const LoopStats stats = loop.stats();
  EXPECT_EQ(stats.packets_out, 30u);
  EXPECT_EQ(stats.packet_queue_drops, 0u);
  // The simulated clock stands still from the step's end to the write: 0 us between.
  const LatencyHistogram::Summary output = loop.latency(LoopLatency::kStepEndToWritten).summary();
  EXPECT_EQ(output.count, 28u);
  EXPECT_EQ(output.max_ns, 0);
  // Output's thread has nothing to do and ends with control.
  loop.run_output();
  EXPECT_TRUE(loop.finished());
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
  EXPECT_EQ(decoded(rig.sink).size(), 250u);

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
class ControlLoopOnRealThreads : public ::testing::TestWithParam<bool> {};

// Both ways out: through the output thread, and sent by control itself.
TEST_P(ControlLoopOnRealThreads, TheCountersAddUpAndPacketsStayInOrder) {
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
  options.send_on_control = GetParam();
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

// The sweep of the step tables: each primitive swept from phase 0 to 1 over 25 frames,
// primitives in the order (0, 0), (0, 1), (1, 0), (1, 1), ... The primitive event of
// sweep j (motion j / 2 % 2, primitive j % 2), and after each second primitive the
// motion's.
struct ExpectedEvent {
  std::uint16_t motion, primitive;
};
std::vector<ExpectedEvent> sweep_events(const test::StepTablesShape& shape, std::size_t frames) {
  std::vector<ExpectedEvent> out;
  for (std::size_t j = 0; j < frames / 25; ++j) {
    const auto motion = static_cast<std::uint16_t>((j / shape.primitives) % shape.motions);
    const auto primitive = static_cast<std::uint16_t>(j % shape.primitives);
    out.push_back({motion, primitive});
    if (primitive + 1u == shape.primitives) out.push_back({motion, kWholeMotion});
  }
  return out;
}

// Checks what a receiver got: every event right after the pose packet it names, the
// events in order of their own sequence without a gap, the motions those performed.
void expect_events_after_their_poses(const std::vector<PosePacket>& poses, const std::vector<MoveEventPacket>& events,
                                     const std::vector<std::size_t>& poses_before,
                                     const std::vector<ExpectedEvent>& expected, const char* link) {
  ASSERT_EQ(events.size(), expected.size()) << link;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const MoveEventPacket& e = events[i];
    EXPECT_EQ(e.sequence, i) << link << " event " << i;
    EXPECT_EQ(e.motion, expected[i].motion) << link << " event " << i;
    EXPECT_EQ(e.primitive, expected[i].primitive) << link << " event " << i;
    ASSERT_GE(poses_before[i], 1u) << link << " event " << i;
    const PosePacket& pose = poses[poses_before[i] - 1];
    EXPECT_EQ(e.pose_sequence, pose.sequence) << link << " event " << i << ": not right after its pose packet";
    EXPECT_GE(e.send_time_ns, pose.send_time_ns) << link << " event " << i;
    EXPECT_LE(e.start_capture_ns, e.end_capture_ns) << link << " event " << i;
    EXPECT_LE(e.end_capture_ns, pose.capture_time_ns) << link << " event " << i;
    // The exact imitation; 0.76 measured for the move through the gap of no input
    // (the recogniser's path advances at most two reference frames per frame, so its
    // match lags for a few frames after the jump).
    EXPECT_GT(e.quality, 0.7f) << link << " event " << i;
    if (e.primitive == kWholeMotion) {
      // Queued behind its last primitive's event: the next period.
      ASSERT_GT(i, 0u);
      EXPECT_EQ(e.pose_sequence, events[i - 1].pose_sequence + 1) << link << " event " << i;
      EXPECT_EQ(e.end_capture_ns, events[i - 1].end_capture_ns) << link << " event " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(OutputThreadOrControl, ControlLoopOnRealThreads, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? "SentByControl" : "SentByOutputThread";
                         });

TEST(ControlLoop, MoveEventsGoOutAfterTheirPosePacketsWithoutAGapInEitherSequence) {
  Rig rig;
  rig.step.set_coordinate_scale(1.0);  // the sweep's user is the tables' size
  const std::size_t frames = 200;      // 8 sweeps: 8 primitive events, 4 whole motions
  const Recording rec = sweep_recording(rig.shape, frames);
  // A gap of no input in the middle of the fourth sweep (frames 85..89): the move goes on.
  SimulatedSource source(rec, rig.clock, starting_at_first_deadline(rig.clock, {{85, 5, false}}));
  ControlLoop loop(source, rig.processor, rig.sink, rig.clock, &rig.gpio, ControlLoopOptions{});
  run_to_end(loop);

  const LoopStats s = loop.stats();
  const std::vector<ExpectedEvent> expected = sweep_events(rig.shape, frames);
  ASSERT_EQ(expected.size(), 12u);
  EXPECT_EQ(s.periods, frames);
  EXPECT_EQ(s.packets_out, frames);  // pose packets only
  EXPECT_EQ(s.events, 12u);
  EXPECT_EQ(s.events_out, 12u);
  EXPECT_EQ(s.event_failures, 0u);
  EXPECT_EQ(s.event_queue_drops, 0u);
  EXPECT_EQ(rig.sink.size(), frames + 12);
  EXPECT_EQ(rig.gpio.latency_toggles(), frames);  // the latency pin: pose packets only
  EXPECT_EQ(rig.processor.move_detector().events_dropped(), 0u);

  const Decoded d = decode_all(rig.sink);
  ASSERT_EQ(d.poses.size(), frames);
  for (std::size_t i = 0; i < d.poses.size(); ++i) EXPECT_EQ(d.poses[i].sequence, i);
  std::vector<MoveEventPacket> events;
  std::vector<std::size_t> before;
  for (const Decoded::Event& e : d.events) {
    events.push_back(e.event);
    before.push_back(e.poses_before);
    // In the sink, right after its pose packet.
    ASSERT_GT(e.sink_index, 0u);
    PosePacket previous;
    EXPECT_EQ(decode_pose_packet(rig.sink.packet(e.sink_index - 1), previous), PoseDecodeError::kNone);
  }
  expect_events_after_their_poses(d.poses, events, before, expected, "recording sink");
  EXPECT_EQ(d.counters.events, 12u);
  EXPECT_EQ(d.counters.missing_events, 0u);
  EXPECT_EQ(d.counters.out_of_order_events, 0u);
  EXPECT_EQ(d.counters.missing, 0u);
  // No event in the no-input periods, and each primitive event in the period of the
  // frame that completed it: its capture time is that pose's.
  for (const Decoded::Event& e : d.events) {
    const PosePacket& pose = d.poses[e.poses_before - 1];
    if (e.event.primitive != kWholeMotion) {
      EXPECT_EQ(pose.flags & kPoseNoInput, 0) << "event " << e.event.sequence;
      EXPECT_EQ(e.event.end_capture_ns, pose.capture_time_ns) << "event " << e.event.sequence;
    }
  }
}

// A sink whose link loses the first move-event packet it is given (a send failing as a
// broken link's would); every other packet goes to the recording sink.
class LosingFirstEventSink final : public PoseSink {
 public:
  explicit LosingFirstEventSink(RecordingSink& inner) : inner_(inner) {}
  bool send(std::span<const std::uint8_t> packet) noexcept override {
    if (!lost_one_ && has_move_event_magic(packet)) {
      lost_one_ = true;
      return false;
    }
    return inner_.send(packet);
  }
  SinkCounters counters() const noexcept override { return inner_.counters(); }

 private:
  RecordingSink& inner_;
  bool lost_one_ = false;
};

TEST(ControlLoop, AMoveEventLostToTheLinkIsCountedAndShowsAsAnEventGap) {
  Rig rig;
  rig.step.set_coordinate_scale(1.0);
  const Recording rec = sweep_recording(rig.shape, 50);  // (0, 0), (0, 1), then motion 0
  SimulatedSource source(rec, rig.clock, starting_at_first_deadline(rig.clock));
  LosingFirstEventSink sink(rig.sink);
  ControlLoop loop(source, rig.processor, sink, rig.clock, &rig.gpio, ControlLoopOptions{});
  run_to_end(loop);
  const LoopStats s = loop.stats();
  EXPECT_EQ(s.events, 3u);
  EXPECT_EQ(s.events_out, 2u);
  EXPECT_EQ(s.event_failures, 1u);
  EXPECT_EQ(s.packets_out, 50u);  // the pose packets are not affected
  EXPECT_EQ(s.sink_failures, 0u);
  const Decoded d = decode_all(rig.sink);
  ASSERT_EQ(d.events.size(), 2u);
  EXPECT_EQ(d.events[0].event.sequence, 1u);  // event 0 lost: the receiver sees the gap
  EXPECT_EQ(d.counters.missing, 0u);
  // A display that saw no event before counts no gap for the first one it sees; the
  // lost one shows when the sequence is known from 0, as the pose sequence is.
  EXPECT_EQ(d.events[1].event.sequence, 2u);
  EXPECT_EQ(d.events[1].event.primitive, kWholeMotion);
}

// The same run over real links: UDP on loopback (a datagram per packet) and a serial
// line on a pty pair (a COBS frame per packet), decoded by the display's decoder on a
// receiving thread; the loop itself on the simulated clock.
void run_sweep_over_link(test::PoseReceiverThread& receiver, PoseSink& sink, SimulatedClock& clock, const char* link) {
  test::StepTablesShape shape;
  const Tables tables = test::step_tables(shape);
  FrameStep step(tables, FrameStepParams{});
  step.set_coordinate_scale(1.0);
  StepProcessor processor(step);
  const std::size_t frames = 200;
  const Recording rec = sweep_recording(shape, frames);
  SimulatedSource source(rec, clock, starting_at_first_deadline(clock));
  ControlLoop loop(source, processor, sink, clock, nullptr, ControlLoopOptions{});
  for (std::size_t i = 0; i < 100000; ++i) {
    loop.wait_period();
    while (loop.acquire_once(0) == SourceStatus::kFrame) {
    }
    const bool served = loop.serve_period();
    loop.drain_output();
    if (!served) break;
    // Paced by the receiver, not by a real clock: wait until this period's pose has
    // arrived, so neither the socket buffer nor the pty's can overflow.
    for (int wait = 0; wait < 5000 && receiver.new_frame_packets() < loop.stats().packets_out; ++wait) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  const std::vector<PosePacket> poses = receiver.finish();
  const LoopStats s = loop.stats();
  EXPECT_EQ(s.packets_out, frames) << link;
  EXPECT_EQ(s.events_out, 12u) << link;
  EXPECT_EQ(s.event_failures + s.sink_failures, 0u) << link;
  ASSERT_EQ(poses.size(), frames) << link;
  std::vector<MoveEventPacket> events;
  std::vector<std::size_t> before;
  for (const auto& e : receiver.events()) {
    events.push_back(e.event);
    before.push_back(e.poses_before);
  }
  expect_events_after_their_poses(poses, events, before, sweep_events(shape, frames), link);
  const PoseStreamCounters& c = receiver.counters();
  EXPECT_EQ(c.packets, frames) << link;
  EXPECT_EQ(c.events, 12u) << link;
  EXPECT_EQ(c.missing, 0u) << link;
  EXPECT_EQ(c.missing_events, 0u) << link;
  EXPECT_EQ(c.rejected_total() + c.rejected_events_total() + c.framing_errors, 0u) << link;
}

TEST(ControlLoop, MoveEventsFollowTheirPosePacketsOverRealUdpAndSerialLinks) {
  {
    test::UdpPoseReceiver receiver;
    SimulatedClock clock{1'000'000'000};
    net::UdpPoseSink sink(net::HostPort{"127.0.0.1", receiver.port()});
    run_sweep_over_link(receiver, sink, clock, "UDP loopback");
  }
  {
    test::PtyPoseReceiver receiver;
    SimulatedClock clock{1'000'000'000};
    serial::SerialSinkOptions options;
    options.device = receiver.slave_path();
    serial::SerialPoseSink sink(options, clock);
    run_sweep_over_link(receiver, sink, clock, "serial (pty)");
  }
}

TEST(ControlLoop, TheStatsLineNamesEveryFigure) {
  LoopStats s;
  s.frames_in = 11;
  s.packets_out = 22;
  s.events = 8;
  s.events_out = 7;
  s.missed_periods = 3;
  s.bad_input = 4;
  s.latency_p50_us = 5;
  s.latency_p99_us = 6;
  s.latency_max_us = 7;
  char line[512];
  const std::size_t n = format_stats_line(s, line, sizeof line);
  const std::string text(line, n);
  for (const char* part : {"frames in 11", "packets out 22", "overruns 3", "bad input 4", "p50 5", "p99 6", "max 7",
                           "frame queue 0", "packet queue 0", "events 8 out 7"}) {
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
