#pragma once
// A kata::PoseSink that keeps every packet it is sent, for tests to decode: storage for
// capacity packets of up to max_packet_bytes each is allocated at construction; send()
// copies, never allocates. A full sink, an oversized packet or a scripted link failure
// (fail_next) counts as a failure and returns false, as a broken link would.
// Threads: one writer (the output thread); readers may call size() and packet(i) for
// i < size() meanwhile (size() publishes the packets before it with release/acquire).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/loop/counters.hpp"
#include "engine/ports/clock.hpp"
#include "engine/ports/pose_sink.hpp"

namespace kata {

class RecordingSink final : public PoseSink {
 public:
  // clock (optional, must outlive the sink) stamps each packet's send time.
  RecordingSink(std::size_t capacity_packets, std::size_t max_packet_bytes = 64, Clock* clock = nullptr);

  bool send(std::span<const std::uint8_t> packet) noexcept override;
  SinkCounters counters() const noexcept override;
  bool never_blocks() const noexcept override { return true; }  // a copy into memory

  // The next `count` sends fail (a link error); a later good send counts as a reopen.
  void fail_next(std::size_t count) noexcept { failures_pending_.store(count, std::memory_order_relaxed); }

  std::size_t size() const noexcept { return size_.load(std::memory_order_acquire); }
  std::size_t capacity() const noexcept { return capacity_; }
  std::span<const std::uint8_t> packet(std::size_t index) const noexcept;
  std::int64_t send_time_ns(std::size_t index) const noexcept;  // 0 without a clock
  void clear() noexcept;                                        // writer thread only

 private:
  std::size_t capacity_;
  std::size_t max_packet_bytes_;
  Clock* clock_;
  std::vector<std::uint8_t> bytes_;       // capacity_ * max_packet_bytes_
  std::vector<std::uint32_t> lengths_;    // per packet
  std::vector<std::int64_t> send_times_;  // per packet
  std::atomic<std::size_t> size_{0};
  std::atomic<std::size_t> failures_pending_{0};
  CountsOf<SinkCounters> counts_;
  bool link_broken_ = false;
};

}  // namespace kata
