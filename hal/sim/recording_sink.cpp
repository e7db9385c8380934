#include "hal/sim/recording_sink.hpp"

#include <algorithm>
#include <stdexcept>

namespace kata {

RecordingSink::RecordingSink(std::size_t capacity_packets, std::size_t max_packet_bytes, Clock* clock)
    : capacity_(capacity_packets),
      max_packet_bytes_(max_packet_bytes),
      clock_(clock),
      bytes_(capacity_packets * max_packet_bytes),
      lengths_(capacity_packets),
      send_times_(capacity_packets) {
  if (capacity_packets == 0 || max_packet_bytes == 0) {
    throw std::invalid_argument("RecordingSink: capacity and packet size must be positive");
  }
}

bool RecordingSink::send(std::span<const std::uint8_t> packet) noexcept {
  const std::size_t pending = failures_pending_.load(std::memory_order_relaxed);
  const std::size_t index = size_.load(std::memory_order_relaxed);
  if (pending > 0 || index >= capacity_ || packet.size() > max_packet_bytes_) {
    if (pending > 0) {
      failures_pending_.store(pending - 1, std::memory_order_relaxed);
      link_broken_ = true;
    }
    counts_.bump(&SinkCounters::failures);
    return false;
  }
  if (link_broken_) {
    link_broken_ = false;
    counts_.bump(&SinkCounters::reopens);
  }
  std::copy(packet.begin(), packet.end(), bytes_.begin() + static_cast<std::ptrdiff_t>(index * max_packet_bytes_));
  lengths_[index] = static_cast<std::uint32_t>(packet.size());
  send_times_[index] = clock_ != nullptr ? clock_->now_ns() : 0;
  size_.store(index + 1, std::memory_order_release);
  counts_.bump(&SinkCounters::packets);
  return true;
}

SinkCounters RecordingSink::counters() const noexcept { return counts_.snapshot(); }

std::span<const std::uint8_t> RecordingSink::packet(std::size_t index) const noexcept {
  if (index >= size()) return {};
  return {bytes_.data() + index * max_packet_bytes_, lengths_[index]};
}

std::int64_t RecordingSink::send_time_ns(std::size_t index) const noexcept {
  return index < size() ? send_times_[index] : 0;
}

void RecordingSink::clear() noexcept { size_.store(0, std::memory_order_release); }

}  // namespace kata
