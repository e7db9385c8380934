// The frame-path pieces of this layer and of engine/loop, run in simulated time with
// a counter on the global allocation functions: after construction, pushing, popping,
// waiting for deadlines, recording latency, reading frames and sending packets must
// not allocate at all.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>

#include "engine/core/recording.hpp"
#include "engine/loop/latency_histogram.hpp"
#include "engine/loop/periodic_timer.hpp"
#include "engine/loop/spsc_queue.hpp"
#include "hal/sim/recording_sink.hpp"
#include "hal/sim/simulated_clock.hpp"
#include "hal/sim/simulated_source.hpp"

namespace {
// Counts allocations made by the thread that set `counting`, so gtest's own
// bookkeeping in other phases does not show up.
thread_local bool counting = false;
std::atomic<std::uint64_t> allocations{0};

void* allocate(std::size_t size) {
  if (counting) allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* allocate_aligned(std::size_t size, std::align_val_t alignment) {
  if (counting) allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(alignment);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void* operator new(std::size_t size, std::align_val_t alignment) { return allocate_aligned(size, alignment); }
void* operator new[](std::size_t size, std::align_val_t alignment) { return allocate_aligned(size, alignment); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace kata {
namespace {

struct CountAllocations {
  CountAllocations() {
    allocations = 0;
    counting = true;
  }
  ~CountAllocations() { counting = false; }
};

TEST(NoAllocationAfterStart, TheCounterSeesAllocations) {
  std::uint64_t seen = 0;
  {
    CountAllocations scope;
    auto* p = new int(3);
    delete p;
    seen = allocations.load();
  }
  EXPECT_EQ(seen, 1u);
}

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
  {
    CountAllocations scope;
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
  }
  EXPECT_EQ(allocations.load(), 0u) << "allocations on the frame path after start";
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
