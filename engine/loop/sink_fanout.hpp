#pragma once
// Several sinks at once (kata run --sink given more than once; docs/display.md): every
// period's pose packet and every move-event packet goes to each of them.
//
// Two kinds of sink, one rule: the caller (the control thread) never waits for any.
//  - A sink that never_blocks() (UDP, serial, OSC: a datagram or a non-blocking write
//    goes or fails at once) is called in place, in the order given.
//  - A sink that may block (the WebSocket server writing to browsers over TCP) sits
//    behind a QueuedSink: send() copies the packet into the queued sink's own SPSC
//    queue and returns; its own thread (run()) writes it. A full queue drops the
//    packet, counted for that sink alone. The caller pays no system call and no lock
//    for it: the writer thread polls its queue (the same reasoning as the loop's
//    output poll, docs/benchmarks.md: a futex wake from control costs more than it saves).
// So a slow or failing sink costs the others, and the loop, nothing.
//
// Nothing here allocates after construction, throws or locks on the send path.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "engine/loop/counters.hpp"
#include "engine/loop/latency_histogram.hpp"
#include "engine/loop/spsc_queue.hpp"
#include "engine/ports/clock.hpp"
#include "engine/ports/pose_sink.hpp"
#include "engine/protocol/move_event_packet.hpp"
#include "engine/protocol/pose_packet.hpp"

namespace kata {

// The largest packet a sink is given (the move event's 56 bytes; the pose's 48).
inline constexpr std::size_t kLargestPacketBytes =
    kMoveEventPacketBytes > kPosePacketBytes ? kMoveEventPacketBytes : kPosePacketBytes;

class QueuedSink final : public PoseSink {
 public:
  // `inner` must outlive this. capacity: packets that may wait (>= 1); poll_ns: the
  // writer's sleep when its queue is empty (> 0); latency_bins_us: the bins of its
  // step end -> written histogram (latency()). Throws std::invalid_argument.
  QueuedSink(PoseSink& inner, std::size_t capacity, Clock& clock, std::int64_t poll_ns,
             std::size_t latency_bins_us = 100'000);

  // Copies the packet into the queue: true when queued, false when the queue was full
  // (counted in counters().queue_drops) or the packet is larger than any we send.
  bool send(std::span<const std::uint8_t> packet) noexcept override;
  bool never_blocks() const noexcept override { return true; }
  // The inner sink's counts (what reached the link) with this queue's drops.
  SinkCounters counters() const noexcept override;
  void mark_step_end(std::int64_t step_end_ns) noexcept override { mark_ns_ = step_end_ns; }
  // Step end (mark_step_end) -> written by the inner sink, on the writer: the queue's
  // wait included. Readable from any thread.
  const LatencyHistogram& latency() const noexcept { return latency_; }

  // The writer thread's body: writes queued packets to the inner sink until stop() was
  // called and the queue is empty. One thread at a time.
  void run() noexcept;
  // Writes every queued packet now (the writer's single step, for a test); how many.
  std::size_t drain() noexcept;
  // Any thread: run() returns once what is queued is written.
  void stop() noexcept { stop_.store(true, std::memory_order_release); }

  PoseSink& inner() noexcept { return inner_; }

 private:
  struct Packet {
    std::array<std::uint8_t, kLargestPacketBytes> bytes{};
    std::size_t size = 0;
    std::int64_t step_end_ns = -1;  // the mark it was sent with
  };
  struct QueueCounts {
    std::uint64_t drops = 0;
  };

  PoseSink& inner_;
  Clock& clock_;
  std::int64_t poll_ns_;
  SpscQueue<Packet> queue_;
  Packet writing_{};           // the writer's
  std::int64_t mark_ns_ = -1;  // the sender's
  LatencyHistogram latency_;   // the writer's
  std::atomic<bool> stop_{false};
  CountsOf<QueueCounts> counts_;  // written by the sending thread
};

class SinkFanout final : public PoseSink {
 public:
  // Every sink must never_block() (wrap one that may in a QueuedSink) and outlive this;
  // at least one. Throws std::invalid_argument otherwise. With `clock`, each sink's
  // step end -> its send() returned is timed (latency(i)), latency_bins_us 1-us bins each.
  explicit SinkFanout(std::vector<PoseSink*> sinks, Clock* clock = nullptr, std::size_t latency_bins_us = 100'000);

  // Sends to every sink, in order, whatever each answers: true when at least one took
  // it. So the loop counts a packet out when it left by any sink, and lost to the link
  // only when every sink lost it; each sink's own counters() say which lost what (kata
  // run prints them, and its status line names a failing sink).
  bool send(std::span<const std::uint8_t> packet) noexcept override;
  bool never_blocks() const noexcept override { return true; }
  // The sum over the sinks (each packet counts once per sink); per sink: sink(i).counters().
  SinkCounters counters() const noexcept override;
  // Passed on to every sink (a QueuedSink times its own writes), and timed here.
  void mark_step_end(std::int64_t step_end_ns) noexcept override;

  std::size_t size() const noexcept { return sinks_.size(); }
  const PoseSink& sink(std::size_t i) const noexcept { return *sinks_[i]; }
  // Step end -> sink i's send() returned (for a QueuedSink: queued; its own latency()
  // has the write). Empty without a clock. Readable from any thread.
  const LatencyHistogram* latency(std::size_t i) const noexcept {
    return latencies_.empty() ? nullptr : latencies_[i].get();
  }

 private:
  std::vector<PoseSink*> sinks_;
  Clock* clock_;
  std::vector<std::unique_ptr<LatencyHistogram>> latencies_;  // not movable: one allocation each
  std::int64_t mark_ns_ = -1;
};

}  // namespace kata
