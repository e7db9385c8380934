#include "hal/net/udp_marker_source.hpp"

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace kata::net {
namespace {

MarkerInputFault fault_of(MarkerDecodeError error) noexcept {
  switch (error) {
    case MarkerDecodeError::kShort: return MarkerInputFault::kShort;
    case MarkerDecodeError::kBadMagic: return MarkerInputFault::kBadMagic;
    case MarkerDecodeError::kBadVersion: return MarkerInputFault::kBadVersion;
    case MarkerDecodeError::kBadCrc: return MarkerInputFault::kBadCrc;
    case MarkerDecodeError::kBadCount:
    case MarkerDecodeError::kNone: break;
  }
  return MarkerInputFault::kBadCount;
}

}  // namespace

const char* describe(MarkerInputFault fault) noexcept {
  switch (fault) {
    case MarkerInputFault::kShort: return describe(MarkerDecodeError::kShort);
    case MarkerInputFault::kBadMagic: return describe(MarkerDecodeError::kBadMagic);
    case MarkerInputFault::kBadVersion: return describe(MarkerDecodeError::kBadVersion);
    case MarkerInputFault::kBadCount: return describe(MarkerDecodeError::kBadCount);
    case MarkerInputFault::kBadCrc: return describe(MarkerDecodeError::kBadCrc);
    case MarkerInputFault::kLayoutMismatch: return "marker count differs from the layout's";
    case MarkerInputFault::kImplausibleMarker: return "infinite or out-of-range coordinate (marker made invalid)";
    case MarkerInputFault::kReceiveError: return "receive error";
    case MarkerInputFault::kImplausibleDatagram: return "datagram with implausible coordinates";
  }
  return "unknown fault";
}

UdpMarkerSource::UdpMarkerSource(const HostPort& bind_to, MarkerLayout layout, Clock& clock, LinkLogFn log)
    : layout_(std::move(layout)), clock_(clock), log_(log) {
  if (layout_.count() > kMaxMarkers) {
    throw std::invalid_argument("udp marker source: the layout has " + std::to_string(layout_.count()) +
                                " markers, more than the " + std::to_string(kMaxMarkers) + " a frame holds");
  }
  // No address given: loopback, never every interface (nobody else gets in unless the
  // configuration says so); "0.0.0.0" or "::" asks for every interface.
  const ResolvedAddress address = resolve_udp(receiving_address(bind_to), true);
  const BoundUdp socket = bind_udp(address, "udp marker source");
  fd_ = socket.fd;
  bound_port_ = socket.port;
  std::memcpy(bound_text_, socket.text, sizeof bound_text_);
}

UdpMarkerSource::~UdpMarkerSource() {
  if (fd_ >= 0) ::close(fd_);
}

SourceStatus UdpMarkerSource::next_frame(Frame& out, std::int64_t timeout_ns) noexcept {
  const std::int64_t deadline = clock_.now_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  for (;;) {
    sockaddr_storage sender{};
    socklen_t sender_length = sizeof sender;
    // MSG_TRUNC: the return value is the datagram's real length, even when it is longer
    // than the buffer, so an oversized datagram is recognised rather than cut.
    const ssize_t received = ::recvfrom(fd_, buffer_.data(), buffer_.size(), MSG_DONTWAIT | MSG_TRUNC,
                                        reinterpret_cast<sockaddr*>(&sender), &sender_length);
    if (received >= 0) {
      if (accept_datagram(static_cast<std::size_t>(received), sender, out)) return SourceStatus::kFrame;
      // A bad datagram: try the next one, but a flood of them must not hold the caller
      // past its timeout.
      if (clock_.now_ns() >= deadline) return SourceStatus::kTimeout;
      continue;
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      count_fault(MarkerInputFault::kReceiveError, 1, error_text(errno));
      // Errors such as ECONNREFUSED are reported once and cleared; wait out the timeout
      // rather than spin on a persistent one.
    }
    const std::int64_t remaining = deadline - clock_.now_ns();
    if (remaining <= 0) return SourceStatus::kTimeout;
    pollfd wait{fd_, POLLIN, 0};
    const timespec limit = wait_timespec(remaining);
    const int ready = ::ppoll(&wait, 1, &limit, nullptr);
    if (ready < 0 && errno != EINTR) {
      count_fault(MarkerInputFault::kReceiveError, 1, error_text(errno));
      return SourceStatus::kTimeout;
    }
    // The kernel waited out the rest: done, whatever the clock (a simulated one may not
    // have moved).
    if (ready == 0) return SourceStatus::kTimeout;
  }
}

bool UdpMarkerSource::accept_datagram(std::size_t size, const sockaddr_storage& sender, Frame& out) noexcept {
  const std::int64_t arrival_ns = clock_.now_ns();
  char where[160] = "";
  char from[64] = "";
  const auto detail = [&](std::size_t bytes) {
    format_address(sender, from, sizeof from);
    std::snprintf(where, sizeof where, "%zu-byte datagram from %s", bytes, from);
    return where;
  };
  if (size > kMarkerDatagramMaxBytes) {
    if (!logged_[static_cast<std::size_t>(MarkerInputFault::kBadCount)]) detail(size);
    count_fault(MarkerInputFault::kBadCount, 1, where);
    return false;
  }
  MarkerDatagramInfo info;
  const MarkerDecodeError error = decode_marker_datagram({buffer_.data(), size}, scratch_, info);
  if (error != MarkerDecodeError::kNone) {
    const MarkerInputFault fault = fault_of(error);
    if (!logged_[static_cast<std::size_t>(fault)]) detail(size);
    count_fault(fault, 1, where);
    return false;
  }
  if (scratch_.marker_count != layout_.count()) {
    if (!logged_[static_cast<std::size_t>(MarkerInputFault::kLayoutMismatch)]) {
      format_address(sender, from, sizeof from);
      std::snprintf(where, sizeof where, "%u markers from %s, layout has %zu", scratch_.marker_count, from,
                    layout_.count());
    }
    count_fault(MarkerInputFault::kLayoutMismatch, 1, where);
    return false;
  }
  if (info.implausible > 0) {
    if (!logged_[static_cast<std::size_t>(MarkerInputFault::kImplausibleMarker)]) detail(size);
    count_fault(MarkerInputFault::kImplausibleMarker, info.implausible, where);
    bump_relaxed(faults_[static_cast<std::size_t>(MarkerInputFault::kImplausibleDatagram)]);
    // Nothing plausible in it: garbage behind a valid CRC, not a frame.
    if (scratch_.valid.none()) return false;
  }
  if (info.occluded > 0) bump_relaxed(occluded_, info.occluded);

  // Widen the 32-bit sequence: the signed step from the last one, so a wrap (or a late
  // datagram) moves the 64-bit sequence by the right amount.
  const std::uint32_t step = info.sequence - static_cast<std::uint32_t>(last_sequence_);
  last_sequence_ =
      seen_any_
          ? last_sequence_ + static_cast<std::uint64_t>(static_cast<std::int64_t>(static_cast<std::int32_t>(step)))
          : info.sequence;
  seen_any_ = true;
  scratch_.sequence = last_sequence_;
  scratch_.capture_time_ns = arrival_ns;
  out = scratch_;
  bump_relaxed(frames_, 1);
  return true;
}

void UdpMarkerSource::count_fault(MarkerInputFault fault, std::uint64_t occurrences, const char* detail) noexcept {
  const auto kind = static_cast<std::size_t>(fault);
  bump_relaxed(faults_[kind], occurrences);
  if (log_ == nullptr || logged_[kind]) return;
  logged_[kind] = true;
  char line[384];
  std::snprintf(line, sizeof line, "udp marker source on %s: %s (%s); further ones counted, not logged", bound_text_,
                describe(fault), detail);
  log_(line);
}

SourceCounters UdpMarkerSource::counters() const noexcept {
  SourceCounters c;
  c.frames = frames_.load(std::memory_order_relaxed);
  for (std::size_t kind = 0; kind < kMarkerInputFaultKinds; ++kind) {
    const auto fault = static_cast<MarkerInputFault>(kind);
    if (fault == MarkerInputFault::kImplausibleMarker || fault == MarkerInputFault::kReceiveError) continue;
    c.bad_input += faults_[kind].load(std::memory_order_relaxed);
  }
  c.disconnects = 0;  // a bound socket has no link to lose
  return c;
}

std::uint64_t UdpMarkerSource::fault_count(MarkerInputFault fault) const noexcept {
  return faults_[static_cast<std::size_t>(fault)].load(std::memory_order_relaxed);
}

}  // namespace kata::net
