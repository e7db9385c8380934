#include "engine/loop/sink_fanout.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace kata {

QueuedSink::QueuedSink(PoseSink& inner, std::size_t capacity, Clock& clock, std::int64_t poll_ns,
                       std::size_t latency_bins_us)
    : inner_(inner), clock_(clock), poll_ns_(poll_ns), queue_(capacity), latency_(latency_bins_us) {
  if (capacity == 0) throw std::invalid_argument("queued sink: the queue needs room for at least one packet");
  if (poll_ns <= 0) throw std::invalid_argument("queued sink: the writer's poll interval must be positive");
}

bool QueuedSink::send(std::span<const std::uint8_t> packet) noexcept {
  const std::int64_t mark = mark_ns_;
  mark_ns_ = -1;
  if (packet.size() > kLargestPacketBytes) {
    counts_.bump(&QueueCounts::drops);
    return false;
  }
  Packet copy;
  std::memcpy(copy.bytes.data(), packet.data(), packet.size());
  copy.size = packet.size();
  copy.step_end_ns = mark;
  if (queue_.try_push(copy)) return true;
  counts_.bump(&QueueCounts::drops);
  return false;
}

SinkCounters QueuedSink::counters() const noexcept {
  SinkCounters counts = inner_.counters();
  counts.queue_drops += counts_.load(&QueueCounts::drops);
  return counts;
}

std::size_t QueuedSink::drain() noexcept {
  std::size_t written = 0;
  while (queue_.try_pop(writing_)) {
    const bool sent = inner_.send(std::span<const std::uint8_t>(writing_.bytes.data(), writing_.size));
    if (sent && writing_.step_end_ns >= 0) latency_.record(clock_.now_ns() - writing_.step_end_ns);
    ++written;
  }
  return written;
}

void QueuedSink::run() noexcept {
  for (;;) {
    // Read the flag before draining: whatever was queued before stop() is then
    // certainly written by this pass.
    const bool stopping = stop_.load(std::memory_order_acquire);
    if (drain() == 0) {
      if (stopping) return;
      clock_.sleep_until(clock_.now_ns() + poll_ns_);
    }
  }
}

SinkFanout::SinkFanout(std::vector<PoseSink*> sinks, Clock* clock, std::size_t latency_bins_us)
    : sinks_(std::move(sinks)), clock_(clock) {
  if (sinks_.empty()) throw std::invalid_argument("sink fanout: no sink given");
  for (PoseSink* sink : sinks_) {
    if (sink == nullptr) throw std::invalid_argument("sink fanout: a sink is missing");
    if (!sink->never_blocks())
      throw std::invalid_argument("sink fanout: a sink that may block must be given behind a QueuedSink");
  }
  if (clock_ != nullptr) {
    latencies_.reserve(sinks_.size());
    for (std::size_t i = 0; i < sinks_.size(); ++i)
      latencies_.push_back(std::make_unique<LatencyHistogram>(latency_bins_us));
  }
}

void SinkFanout::mark_step_end(std::int64_t step_end_ns) noexcept {
  mark_ns_ = step_end_ns;
  for (PoseSink* sink : sinks_) sink->mark_step_end(step_end_ns);
}

bool SinkFanout::send(std::span<const std::uint8_t> packet) noexcept {
  const std::int64_t mark = mark_ns_;
  mark_ns_ = -1;
  bool any = false;
  for (std::size_t i = 0; i < sinks_.size(); ++i) {
    const bool sent = sinks_[i]->send(packet);
    if (sent && mark >= 0 && clock_ != nullptr) latencies_[i]->record(clock_->now_ns() - mark);
    any = sent || any;
  }
  return any;
}

SinkCounters SinkFanout::counters() const noexcept {
  SinkCounters sum;
  for (const PoseSink* sink : sinks_) {
    const SinkCounters c = sink->counters();
    sum.packets += c.packets;
    sum.failures += c.failures;
    sum.reopens += c.reopens;
    sum.queue_drops += c.queue_drops;
  }
  return sum;
}

}  // namespace kata
