#pragma once
// MocapSource over UDP: KMRK marker datagrams (docs/protocol.md) received on a bound
// [ADDR:]PORT. KMRK carries no labels, so the layout is given at construction and every
// datagram must carry exactly that many markers. Each frame's capture time is the
// injected clock's now_ns() on arrival; its sequence is the datagram's, widened to 64
// bits across wraps. Bad datagrams are counted by kind and logged once per kind; the
// source then goes on with the next datagram. next_frame() runs on the acquisition
// thread only (it waits in ppoll, measuring the timeout on CLOCK_MONOTONIC so a
// simulated clock cannot stall it); counters may be read from any thread.
#include <array>
#include <atomic>
#include <bitset>
#include <cstdint>
#include <string>

#include "engine/core/frame.hpp"
#include "engine/loop/counters.hpp"
#include "engine/ports/clock.hpp"
#include "engine/ports/mocap_source.hpp"
#include "engine/protocol/link_log.hpp"
#include "engine/protocol/marker_datagram.hpp"
#include "hal/net/endpoint.hpp"

namespace kata::net {

// What can be wrong with received input, by kind.
enum class MarkerInputFault : std::uint8_t {
  kShort,              // datagram shorter than 24 bytes
  kBadMagic,           // not "KMRK"
  kBadVersion,         // version byte not 1
  kBadCount,           // marker count over 64, or not matching the datagram's length (also: longer than 792 bytes)
  kBadCrc,             // CRC-32 mismatch
  kLayoutMismatch,     // a valid datagram with a marker count other than the layout's
  kImplausibleMarker,  // a marker with an infinite or out-of-range coordinate (the marker is invalid)
  kReceiveError,       // recvfrom/ppoll failed
  // A datagram with such markers (bad input: a valid CRC over garbage). Delivered with
  // those markers invalid when some other marker is good; dropped when none is, so that
  // a flood of garbage cannot displace honest frames.
  kImplausibleDatagram,
};
inline constexpr std::size_t kMarkerInputFaultKinds = 9;
const char* describe(MarkerInputFault fault) noexcept;

class UdpMarkerSource final : public MocapSource {
 public:
  // Binds to bind_to (an empty host: 127.0.0.1, loopback only; "0.0.0.0" for every
  // interface); throws std::runtime_error / std::invalid_argument saying what failed.
  // layout.count() must be <= kMaxMarkers. `clock` must outlive the source.
  UdpMarkerSource(const HostPort& bind_to, MarkerLayout layout, Clock& clock, LinkLogFn log = log_link_to_stderr);
  ~UdpMarkerSource() override;
  UdpMarkerSource(const UdpMarkerSource&) = delete;
  UdpMarkerSource& operator=(const UdpMarkerSource&) = delete;

  const MarkerLayout& layout() const noexcept override { return layout_; }
  SourceStatus next_frame(Frame& out, std::int64_t timeout_ns) noexcept override;
  // bad_input = datagrams rejected or carrying implausible markers (every fault but
  // kImplausibleMarker, which counts markers, and kReceiveError).
  SourceCounters counters() const noexcept override;

  // Occurrences of one kind of fault (kImplausibleMarker counts markers, the rest datagrams).
  std::uint64_t fault_count(MarkerInputFault fault) const noexcept;
  // Markers received as NaN (the format's occlusion; not a fault).
  std::uint64_t occluded_markers() const noexcept { return occluded_.load(std::memory_order_relaxed); }
  // The port actually bound (when 0 was asked for).
  std::uint16_t bound_port() const noexcept { return bound_port_; }

 private:
  // True when the datagram in buffer_ became a frame in `out`.
  bool accept_datagram(std::size_t size, const sockaddr_storage& sender, Frame& out) noexcept;
  void count_fault(MarkerInputFault fault, std::uint64_t occurrences, const char* detail) noexcept;

  int fd_ = -1;
  MarkerLayout layout_;
  Clock& clock_;
  LinkLogFn log_;
  std::uint16_t bound_port_ = 0;
  char bound_text_[64] = {};
  // One byte more than the largest datagram, so that a longer one is seen as such.
  std::array<std::uint8_t, kMarkerDatagramMaxBytes + 1> buffer_{};
  Frame scratch_;
  bool seen_any_ = false;
  std::uint64_t last_sequence_ = 0;
  std::bitset<kMarkerInputFaultKinds> logged_;  // acquisition thread only
  std::array<std::atomic<std::uint64_t>, kMarkerInputFaultKinds> faults_{};
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<std::uint64_t> occluded_{0};
};

}  // namespace kata::net
