#include "hal/reactor/reactor_source.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>

namespace kata::reactor {

ReactorSource::ReactorSource(const ReactorSourceConfig& config, Clock& clock)
    : layout_(reactor_layout()), clock_(clock), transport_(config.usb) {
  if (config.frame_queue < 1 || config.frame_queue > 1024) {
    throw std::invalid_argument("ReActor source: frame queue must hold 1 to 1024 frames, not " +
                                std::to_string(config.frame_queue));
  }
  queue_.resize(config.frame_queue);
  waiting_text_ = "the ReActor " + to_string(config.usb.id);
  std::string why;
  if (!transport_.open_now(&why) && config.require_device) throw UsbError("ReActor: " + why);
  waiting_.store(!transport_.streaming(), std::memory_order_relaxed);
}

void ReactorSource::Sink::on_bytes(const std::uint8_t* data, std::size_t size) noexcept {
  const std::int64_t arrival_ns = source_.clock_.now_ns();
  // Push in pieces the decoder can always take, decoding in between, so that no
  // byte is refused however large a transfer is.
  while (size > 0) {
    const std::size_t taken = source_.decoder_.push(data, size);
    data += taken;
    size -= taken;
    source_.drain_decoder(arrival_ns);
    if (taken == 0) break;  // cannot happen after a drain; never spin
  }
}

void ReactorSource::drain_decoder(std::int64_t arrival_ns) noexcept {
  while (decoder_.next(scratch_)) {
    if (scratch_.frame.marker_count != kReactorMarkers) {
      ++wrong_marker_count_;
      continue;
    }
    scratch_.frame.capture_time_ns = arrival_ns;
    enqueue(scratch_.frame);
  }
}

void ReactorSource::enqueue(const Frame& frame) noexcept {
  if (queue_size_ == queue_.size()) {
    // The consumer fell behind: the newest frames matter more to a live loop.
    queue_head_ = (queue_head_ + 1) % queue_.size();
    --queue_size_;
    ++dropped_frames_;
  }
  queue_[(queue_head_ + queue_size_) % queue_.size()] = frame;
  ++queue_size_;
}

SourceStatus ReactorSource::next_frame(Frame& out, std::int64_t timeout_ns) noexcept {
  using SteadyClock = std::chrono::steady_clock;
  const auto deadline = SteadyClock::now() + std::chrono::nanoseconds(std::max<std::int64_t>(timeout_ns, 0));
  bool polled = false;
  for (;;) {
    if (queue_size_ > 0) {
      out = queue_[queue_head_];
      queue_head_ = (queue_head_ + 1) % queue_.size();
      --queue_size_;
      ++frames_;
      return SourceStatus::kFrame;
    }
    const auto remaining = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - SteadyClock::now()).count();
    if (polled && remaining <= 0) return SourceStatus::kTimeout;
    transport_.poll(std::max<std::int64_t>(remaining, 0), sink_);
    polled = true;
    waiting_.store(!transport_.streaming(), std::memory_order_relaxed);
    if (transport_.counters().disconnects != seen_disconnects_) {
      // Bytes of a packet cut by the unplug must not be glued to the new stream.
      seen_disconnects_ = transport_.counters().disconnects;
      decoder_.reset();
    }
  }
}

SourceCounters ReactorSource::counters() const noexcept {
  SourceCounters c;
  c.frames = frames_;
  c.bad_input = decoder_.counters().rejected() + wrong_marker_count_;
  c.disconnects = transport_.counters().disconnects;
  return c;
}

ReactorCounters ReactorSource::reactor_counters() const noexcept {
  ReactorCounters c;
  c.source = counters();
  c.decoder = decoder_.counters();
  c.usb = transport_.counters();
  c.wrong_marker_count = wrong_marker_count_;
  c.dropped_frames = dropped_frames_;
  return c;
}

}  // namespace kata::reactor
