// Several sinks at once (engine/loop/sink_fanout.hpp): every sink gets every packet; a
// sink that may block sits behind its own queue, so a stalled one costs the others
// nothing and its losses are counted for it alone; nothing allocates on the send path.
#include "engine/loop/sink_fanout.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "hal/sim/recording_sink.hpp"
#include "hal/sim/simulated_clock.hpp"
#include "platform/linux/monotonic_clock.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata {
namespace {

// A sink that may block: each send waits until released (a browser that stalls).
class StallingSink final : public PoseSink {
 public:
  bool send(std::span<const std::uint8_t> packet) noexcept override {
    while (stalled_.load()) std::this_thread::yield();
    last_size_ = packet.size();
    counts_.bump(&SinkCounters::packets);
    return true;
  }
  SinkCounters counters() const noexcept override { return counts_.snapshot(); }
  void release() { stalled_.store(false); }
  std::size_t last_size() const { return last_size_; }

 private:
  std::atomic<bool> stalled_{true};
  std::size_t last_size_ = 0;
  CountsOf<SinkCounters> counts_;
};

std::array<std::uint8_t, kPosePacketBytes> packet_numbered(std::uint8_t n) {
  std::array<std::uint8_t, kPosePacketBytes> p{};
  p[0] = n;
  return p;
}

TEST(SinkFanout, TheCounterSeesADeliberateNewAndMalloc) { test::expect_deliberate_allocations_counted(); }

TEST(SinkFanout, EverySinkGetsEveryPacketInOrder) {
  RecordingSink a(16), b(16);
  SinkFanout fanout({&a, &b});
  for (std::uint8_t n = 0; n < 10; ++n) EXPECT_TRUE(fanout.send(packet_numbered(n)));
  ASSERT_EQ(a.size(), 10u);
  ASSERT_EQ(b.size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(a.packet(i)[0], i);
    EXPECT_EQ(b.packet(i)[0], i);
  }
  EXPECT_EQ(fanout.counters().packets, 20u);  // the sum, once per sink
}

TEST(SinkFanout, APacketIsOutWhenAnySinkTookItAndEachSinkCountsItsOwnLosses) {
  RecordingSink good(16), failing(16);
  SinkFanout fanout({&failing, &good});
  failing.fail_next(3);
  for (std::uint8_t n = 0; n < 5; ++n) EXPECT_TRUE(fanout.send(packet_numbered(n))) << int(n);
  EXPECT_EQ(good.size(), 5u);  // the failing one first in the list delayed nothing
  EXPECT_EQ(failing.counters().failures, 3u);
  EXPECT_EQ(good.counters().failures, 0u);
  // Lost by every sink: the loop counts it lost to the link.
  good.fail_next(1);
  failing.fail_next(1);
  EXPECT_FALSE(fanout.send(packet_numbered(9)));
}

TEST(SinkFanout, RefusesASinkThatMayBlockUnlessItIsQueued) {
  StallingSink stalling;
  RecordingSink fine(4);
  EXPECT_THROW(SinkFanout({&fine, &stalling}), std::invalid_argument);
  EXPECT_THROW(SinkFanout({}), std::invalid_argument);
  EXPECT_THROW(SinkFanout({&fine, nullptr}), std::invalid_argument);
  SimulatedClock clock;
  QueuedSink queued(stalling, 4, clock, 1000);
  EXPECT_NO_THROW(SinkFanout({&fine, &queued}));
  EXPECT_THROW(QueuedSink(stalling, 0, clock, 1000), std::invalid_argument);
  EXPECT_THROW(QueuedSink(stalling, 4, clock, 0), std::invalid_argument);
}

TEST(SinkFanout, AStalledSinkBehindItsQueueCostsTheOthersNothingAndItsDropsAreItsOwn) {
  MonotonicClock clock;
  StallingSink stalling;
  QueuedSink queued(stalling, 8, clock, 100'000);
  RecordingSink udp(1000);
  SinkFanout fanout({&queued, &udp});
  std::thread writer([&] { queued.run(); });
  // 100 packets while the queued sink's writer is stuck inside its first send: the
  // others get every one at once; the stalled one keeps what its queue holds.
  for (std::uint8_t n = 0; n < 100; ++n) ASSERT_TRUE(fanout.send(packet_numbered(n)));
  EXPECT_EQ(udp.size(), 100u);
  const SinkCounters stalled_counts = queued.counters();
  EXPECT_GE(stalled_counts.queue_drops, 100u - 8u - 1u);  // its queue and the one being written
  EXPECT_LE(stalled_counts.queue_drops, 100u - 8u);
  EXPECT_EQ(udp.counters().queue_drops, 0u);
  stalling.release();
  queued.stop();
  writer.join();
  // Everything it had room for was written, and counted.
  EXPECT_EQ(queued.counters().packets + queued.counters().queue_drops, 100u);
  EXPECT_EQ(stalling.last_size(), kPosePacketBytes);
}

TEST(SinkFanout, QueuedPacketsKeepTheirBytesAndSizeAndAreAllWrittenBeforeTheWriterEnds) {
  SimulatedClock clock;
  RecordingSink inner(16, kLargestPacketBytes);
  QueuedSink queued(inner, 16, clock, 1000);
  std::array<std::uint8_t, kMoveEventPacketBytes> event{};
  event[0] = 'K';
  event[55] = 7;
  EXPECT_TRUE(queued.send(packet_numbered(1)));
  EXPECT_TRUE(queued.send(event));
  std::array<std::uint8_t, kLargestPacketBytes + 1> too_large{};
  EXPECT_FALSE(queued.send(too_large));
  queued.stop();
  queued.run();  // stop() before run(): writes what is queued, then returns
  ASSERT_EQ(inner.size(), 2u);
  EXPECT_EQ(inner.packet(0).size(), kPosePacketBytes);
  EXPECT_EQ(inner.packet(0)[0], 1);
  ASSERT_EQ(inner.packet(1).size(), kMoveEventPacketBytes);
  EXPECT_EQ(inner.packet(1)[55], 7);
  EXPECT_EQ(queued.counters().queue_drops, 1u);  // the oversized one
}

TEST(SinkFanout, EachSinkTimesItsOwnWriteFromTheStepEndOfAFreshFrame) {
  SimulatedClock clock(1'000'000);
  RecordingSink direct(16), inner(16);
  QueuedSink queued(inner, 16, clock, 1000);
  SinkFanout fanout({&direct, &queued}, &clock);
  fanout.mark_step_end(1'000'000 - 7'000);  // the step ended 7 us ago
  fanout.send(packet_numbered(1));
  fanout.send(packet_numbered(2));  // a move event after it: not timed
  fanout.mark_step_end(-1);         // a period without a fresh frame: not timed
  fanout.send(packet_numbered(3));
  ASSERT_NE(fanout.latency(0), nullptr);
  EXPECT_EQ(fanout.latency(0)->count(), 1u);
  EXPECT_EQ(fanout.latency(0)->percentile_us(0.5), 7);
  clock.advance(3'000);  // the queued sink's writer gets to it 3 us later
  queued.drain();
  EXPECT_EQ(queued.latency().count(), 1u);
  EXPECT_EQ(queued.latency().percentile_us(0.5), 10);
  EXPECT_EQ(inner.size(), 3u);
  SinkFanout untimed({&direct});
  EXPECT_EQ(untimed.latency(0), nullptr);
}

TEST(SinkFanout, SendingAllocatesNothing) {
  SimulatedClock clock;
  RecordingSink a(300), inner(300);
  QueuedSink queued(inner, 300, clock, 1000);
  SinkFanout fanout({&a, &queued}, &clock);
  const auto p = packet_numbered(3);
  {
    AllocationCountScope scope;
    for (int i = 0; i < 250; ++i) {
      fanout.mark_step_end(i % 2 == 0 ? clock.now_ns() : -1);
      fanout.send(p);
    }
    queued.drain();
    (void)fanout.counters();
    EXPECT_EQ(scope.allocations(), 0u);
  }
  EXPECT_EQ(inner.size(), 250u);
}

}  // namespace
}  // namespace kata
