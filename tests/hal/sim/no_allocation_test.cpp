// The frame-path pieces of this layer and of engine/loop, run in simulated time under
// the process's allocation counter (tools/instrument/allocation_counter): after
// construction, pushing, popping, waiting for deadlines, recording latency, reading
// frames and sending packets must not allocate at all.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include "engine/core/recording.hpp"
#include "engine/loop/latency_histogram.hpp"
#include "engine/loop/periodic_timer.hpp"
#include "engine/loop/spsc_queue.hpp"
#include "hal/sim/recording_sink.hpp"
#include "hal/sim/simulated_clock.hpp"
#include "hal/sim/simulated_source.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata {
namespace {

TEST(NoAllocationAfterStart, TheCounterSeesAllocations) { test::expect_deliberate_allocations_counted(); }

TEST(NoAllocationAfterStart, ALoopOfFramesQueuesDeadlinesAndPackets) {
  // Load time: everything sized here.
  Recording recording(MarkerLayout{{"A", "B", "C"}}, 120.0);
  for (int f = 0; f < 240; ++f) {
    const float x = static_cast<float>(f);
    recording.append_frame({Vec3f(x, 0, 0), Vec3f(0, x, 0), Vec3f(0, 0, x)}, {true, f % 3 != 0, true});
  }
  SimulatedClock clock(0);
  SimulatedSourceOptions options;
  options.loop = true;
  options.gaps = {{100, 20, true}};
  SimulatedSource source(recording, clock, options);
  SpscQueue<Frame> frames(16);
  SpscQueue<std::array<std::uint8_t, 48>> packets(8);
  RecordingSink sink(400, 48, &clock);
  LatencyHistogram latency(10000);
  PeriodicTimer timer(clock, 33'333'333, latency);
  Frame frame;
  Frame newest;
  std::array<std::uint8_t, 48> packet{};

  std::uint64_t periods_with_input = 0;
  std::uint64_t allocations = 0;
  {
    // Counts this thread's allocations, so gtest's own bookkeeping elsewhere does not
    // show up.
    const AllocationCountScope counting(AllocationCountScope::Threads::kCalling);
    // 300 control periods (10 s at 30 Hz), with acquisition interleaved on one thread:
    // read the frames due in this period, keep the newest, send a packet.
    for (int period = 0; period < 300; ++period) {
      const PeriodWake wake = timer.wait_next();
      while (source.next_due_ns() <= wake.wake_ns) {
        if (source.next_frame(frame, 0) == SourceStatus::kFrame) frames.push_or_drop_newest(frame);
      }
      if (frames.pop_latest(newest)) ++periods_with_input;
      packet[0] = static_cast<std::uint8_t>(newest.sequence);
      packets.push_or_drop_newest(packet);
      std::array<std::uint8_t, 48> out{};
      while (packets.try_pop(out)) sink.send(out);
    }
    allocations = counting.allocations();
  }
  EXPECT_EQ(allocations, 0u) << "allocations on the frame path after start";
  // The run did what it says: every period sent, the gap cost frames, not periods.
  EXPECT_EQ(sink.size(), 300u);
  EXPECT_EQ(latency.count(), 300u);
  EXPECT_GT(source.counters().frames, 1000u);
  EXPECT_EQ(source.counters().bad_input, 20u);
  EXPECT_GT(frames.counters().superseded, 0u);
  EXPECT_GT(periods_with_input, 290u);
}

}  // namespace
}  // namespace kata
