#pragma once
// The ReActor as a MocapSource: UsbTransport (libusb) -> ReactorDecoder (the
// documented packet format, docs/reactor.md) -> frames of the 30 ReActor markers.
//
// Threads: construct, call next_frame() and destroy on the acquisition thread only.
// next_frame() does not allocate while the device streams; while the device is lost
// it looks for it again (on libusb's hotplug notice and every reconnect interval; a
// look allocates libusb's device list) and returns kTimeout meanwhile, so the loop
// keeps its rate.
// Capture time: the injected clock's now_ns() when the transfer carrying the packet
// completed. Timeouts are measured on std::chrono::steady_clock, so a simulated clock
// that does not advance cannot make next_frame() wait forever.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/ports/clock.hpp"
#include "engine/ports/mocap_source.hpp"
#include "hal/reactor/reactor_codec.hpp"
#include "hal/reactor/usb_transport.hpp"

namespace kata::reactor {

struct ReactorSourceConfig {
  UsbTransportConfig usb;
  std::size_t frame_queue = 16;  // decoded frames waiting for next_frame(); oldest dropped
  bool require_device = true;    // true: the constructor throws UsbError when the device is absent
};

// Everything the source counts, for a detailed stats line.
struct ReactorCounters {
  SourceCounters source;
  DecoderCounters decoder;
  UsbTransportCounters usb;
  std::uint64_t wrong_marker_count = 0;  // valid packets without exactly 30 markers
  std::uint64_t dropped_frames = 0;      // decoded but pushed out of a full frame queue
};

class ReactorSource final : public MocapSource {
 public:
  // Throws UsbError (libusb failed, or the device is absent and require_device is
  // set: the message names the VID:PID and the reason), std::invalid_argument for an
  // impossible configuration. `clock` must outlive the source.
  ReactorSource(const ReactorSourceConfig& config, Clock& clock);

  const MarkerLayout& layout() const noexcept override { return layout_; }
  SourceStatus next_frame(Frame& out, std::int64_t timeout_ns) noexcept override;
  SourceCounters counters() const noexcept override;

  ReactorCounters reactor_counters() const noexcept;
  bool streaming() const noexcept { return transport_.streaming(); }
  bool hotplug() const noexcept { return transport_.hotplug(); }
  // "the ReActor VID:PID" while the device is absent (as of the last next_frame), else
  // nullptr. Any thread.
  const char* waiting_for() const noexcept override {
    return waiting_.load(std::memory_order_relaxed) ? waiting_text_.c_str() : nullptr;
  }
  const std::string& last_problem() const noexcept { return transport_.last_problem(); }
  const std::string& last_disconnect_reason() const noexcept { return transport_.last_disconnect_reason(); }

 private:
  class Sink final : public UsbByteSink {
   public:
    explicit Sink(ReactorSource& source) : source_(source) {}
    void on_bytes(const std::uint8_t* data, std::size_t size) noexcept override;

   private:
    ReactorSource& source_;
  };

  void drain_decoder(std::int64_t arrival_ns) noexcept;
  void enqueue(const Frame& frame) noexcept;

  MarkerLayout layout_;
  Clock& clock_;
  UsbTransport transport_;
  ReactorDecoder decoder_;
  DecodedPacket scratch_;
  std::vector<Frame> queue_;
  std::size_t queue_head_ = 0;
  std::size_t queue_size_ = 0;
  std::uint64_t seen_disconnects_ = 0;
  std::uint64_t frames_ = 0;
  std::uint64_t wrong_marker_count_ = 0;
  std::uint64_t dropped_frames_ = 0;
  std::atomic<bool> waiting_{false};  // the device absent (the acquisition thread writes it)
  std::string waiting_text_;          // "the ReActor VID:PID"
  Sink sink_{*this};
};

}  // namespace kata::reactor
