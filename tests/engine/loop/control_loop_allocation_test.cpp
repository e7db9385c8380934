// Proof that the loop never touches the heap once started: every activity (replay
// source, queues, frame step, packet encoding, sink, GPIO, stats) over long runs, with
// the process's allocation counter (tools/instrument/allocation_counter, the counter
// kata eval uses: operator new and the malloc family) counting every allocation of
// every thread. Once on simulated time
// (ten minutes of 30 Hz frames, deterministic) in both source modes, with the packets
// queued or sent by control and the body size fixed or calibrated, once on real
// threads with the monotonic clock and the real-time thread table.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "engine/loop/control_loop.hpp"
#include "engine/runtime/frame_step.hpp"
#include "hal/replay/replay_source.hpp"
#include "hal/sim/recording_sink.hpp"
#include "hal/sim/simulated_clock.hpp"
#include "hal/sim/simulated_gpio.hpp"
#include "platform/linux/monotonic_clock.hpp"
#include "platform/linux/realtime.hpp"
#include "tests/engine/runtime/step_tables.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata {
namespace {

// The user sweeping every primitive, with an occluded marker now and then.
Recording sweep(const test::StepTablesShape& shape, std::size_t frames) {
  MarkerLayout layout;
  for (std::size_t u = 0; u < shape.markers; ++u) layout.labels.push_back("U" + std::to_string(u));
  Recording rec(layout, 30.0);
  for (std::size_t i = 0; i < frames; ++i) {
    const std::size_t which = (i / 20) % (shape.motions * shape.primitives);
    const Frame f = test::step_user_frame(shape, which / shape.primitives, which % shape.primitives,
                                          static_cast<double>(i % 20) / 19.0);
    std::vector<Vec3f> p(shape.markers);
    std::vector<bool> valid(shape.markers);
    for (std::size_t u = 0; u < shape.markers; ++u) {
      p[u] = f.position_mm[u];
      valid[u] = f.valid[u] && !(i % 7 == 0 && u == 2);
    }
    rec.append_frame(p, valid);
  }
  return rec;
}

void ignore_line(const char*) noexcept {}

class LoopAllocations : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!malloc_counted()) GTEST_SKIP() << "malloc cannot be interposed in this build (sanitizer)";
    // The counter sees an allocation when there is one (a zero below means something).
    test::expect_deliberate_allocations_counted();
  }
  test::StepTablesShape shape;
  Tables tables = test::step_tables(shape);
  Recording recording = sweep(shape, 500);
};

// The modes: the source queued by acquisition or pulled by the loop; the packet queued
// for the output thread or sent by control itself (kata run's default for a sink that
// never blocks); the body size fixed or calibrated on each new user's first second
// (kata run's default).
struct LoopMode {
  bool pulled, send_on_control, calibrated;
  std::string name() const {
    return std::string(pulled ? "pulled" : "queued") + (send_on_control ? ", sent on control" : "") +
           (calibrated ? ", calibrated" : "");
  }
};

TEST_F(LoopAllocations, NoneOverTenMinutesOfSimulatedFramesInEitherSourceMode) {
  for (const LoopMode mode : {LoopMode{false, false, false}, LoopMode{true, false, false}, LoopMode{false, true, true},
                              LoopMode{true, true, true}}) {
    const bool pulled = mode.pulled;
    SimulatedClock clock(1'000'000'000);
    ReplayOptions replay;
    replay.loop = true;
    replay.pacing = pulled ? ReplayPacing::kPulledByLoop : ReplayPacing::kOwnRate;
    ReplaySource source(recording, "sweep", tables.user_markers, clock, replay);
    FrameStep step(tables, FrameStepParams{});
    // The sweep's user is the tables' size: moves are detected with the scale fixed at
    // 1 or calibrated.
    if (!mode.calibrated) step.set_coordinate_scale(1.0);
    RecordingSink sink(64, 64, &clock);
    SimulatedGpio gpio;
    ControlLoopOptions options;
    options.source_paced_by_loop = pulled;
    options.send_on_control = mode.send_on_control;
    StepProcessor processor(step);
    ControlLoop loop(source, processor, sink, clock, &gpio, options);
    char line[512];
    constexpr std::size_t kPeriods = 30 * 600;  // ten minutes at 30 Hz

    reset_allocation_count();
    set_allocation_counting(true);
    for (std::size_t i = 0; i < kPeriods; ++i) {
      loop.wait_period();
      if (!pulled) {
        while (loop.acquire_once(0) == SourceStatus::kFrame) {
        }
      }
      if (i == 9000) gpio.set_button(true);  // a new user: the step resets
      if (i == 9010) gpio.set_button(false);
      if (!loop.serve_period()) break;
      loop.drain_output();
      if (sink.size() + 2 > sink.capacity()) sink.clear();  // room for a pose and a move event
      if (i % 300 == 0) format_stats_line(loop.stats(), line, sizeof line);
    }
    set_allocation_counting(false);

    EXPECT_EQ(allocation_count(), 0u) << mode.name();
    if (mode.calibrated) {
      EXPECT_TRUE(step.calibrated()) << mode.name();
    }
    const LoopStats s = loop.stats();
    EXPECT_EQ(s.periods, kPeriods);
    EXPECT_GE(s.frames_stepped, kPeriods - 1);
    EXPECT_EQ(s.packets_out, kPeriods);
    // Move events on (every sweep of a primitive completes one at scale 1): 3 per 40 frames.
    // The fixture's size pair is no rigid part (its user measures about 445 mm, not
    // 500), so calibrated the scale is 2.2 and fewer sweeps complete a move; the
    // calibrated modes are here for their allocations.
    EXPECT_GT(s.events, mode.calibrated ? kPeriods / 40 : kPeriods / 20) << mode.name();
    EXPECT_EQ(s.events_out, s.events);
  }
}

TEST_F(LoopAllocations, NoneOnRealThreadsWithTheMonotonicClock) {
  MonotonicClock clock;
  ReplayOptions replay;
  replay.loop = true;
  replay.rate_hz = 300.0;  // the file, resampled, at its own pace on the clock
  ReplaySource source(recording, "sweep", tables.user_markers, clock, replay);
  FrameStep step(tables, FrameStepParams{});
  step.set_coordinate_scale(1.0);
  RecordingSink sink(4096, 64, &clock);
  SimulatedGpio gpio;
  ControlLoopOptions options;
  options.rate_hz = 300.0;
  options.frame_queue_capacity = 150;
  options.packet_queue_capacity = 150;
  StepProcessor processor(step);
  ControlLoop loop(source, processor, sink, clock, &gpio, options);

  std::vector<RealtimeThread> threads;
  threads.push_back(RealtimeThread::start(thread_spec(ThreadRole::kHousekeeping),
                                          [&loop] { loop.run_housekeeping(0.5, ignore_line); }));
  threads.push_back(RealtimeThread::start(thread_spec(ThreadRole::kOutput), [&loop] { loop.run_output(); }));
  threads.push_back(RealtimeThread::start(thread_spec(ThreadRole::kControl), [&loop] { loop.run_control(); }));
  threads.push_back(RealtimeThread::start(thread_spec(ThreadRole::kAcquisition), [&loop] { loop.run_acquisition(); }));
  // Counting starts once every thread runs its body: from here on is "after start".
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  reset_allocation_count();
  set_allocation_counting(true);
  std::this_thread::sleep_for(std::chrono::seconds(4));  // 1200 frames: 40 s of 30 Hz frames
  set_allocation_counting(false);
  const std::uint64_t allocations = allocation_count();
  loop.request_stop();
  for (RealtimeThread& t : threads) t.join();

  EXPECT_EQ(allocations, 0u);
  const LoopStats s = loop.stats();
  EXPECT_GT(s.frames_stepped, 1000u);
  EXPECT_GT(s.packets_out, 1000u);
  EXPECT_EQ(s.packet_queue_drops, 0u);
  // Move events on: the sweep resampled to 300 Hz takes 0.67 s per primitive, so the
  // 4.2 s give about six primitives and three whole motions (9 measured).
  EXPECT_GE(s.events, 6u);
  EXPECT_EQ(s.events_out, s.events);
}

}  // namespace
}  // namespace kata
