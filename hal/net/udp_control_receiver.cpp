#include "hal/net/udp_control_receiver.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace kata::net {
namespace {

bool push_into_queue(void* context, KioskCommand command) noexcept {
  return static_cast<SpscQueue<KioskCommand>*>(context)->push_or_drop_newest(command);
}

const char* command_name(KioskCommand command) noexcept {
  switch (command) {
    case KioskCommand::kStartSession: return "start";
    case KioskCommand::kAttract: return "attract";
  }
  return "?";
}

// The address of `spec` as a peer: IPv4 or IPv6, numeric only.
bool parse_numeric(const std::string& text, int& family, std::array<std::uint8_t, 16>& bytes) {
  if (::inet_pton(AF_INET, text.c_str(), bytes.data()) == 1) {
    family = AF_INET;
    return true;
  }
  if (::inet_pton(AF_INET6, text.c_str(), bytes.data()) == 1) {
    family = AF_INET6;
    return true;
  }
  return false;
}

}  // namespace

const char* describe(ControlRejection rejection) noexcept {
  switch (rejection) {
    case ControlRejection::kUnknownPeer: return "unknown peer";
    case ControlRejection::kMalformed: return "malformed";
    case ControlRejection::kBadMac: return "bad HMAC (unsigned or forged)";
    case ControlRejection::kUnknownCommand: return "unknown command";
    case ControlRejection::kReplayed:
      return "replayed (counter not above the last accepted one, or from before the start)";
    case ControlRejection::kStale: return "stale (counter outside the freshness window)";
    case ControlRejection::kDeliveryDropped: return "dropped (command queue full)";
    case ControlRejection::kReceiveError: return "receive error";
  }
  return "unknown";
}

ControlPeer parse_control_peer(std::string_view spec) {
  ControlPeer peer;
  std::string_view address = spec;
  std::string_view port_text;
  if (!spec.empty() && spec.front() == '[') {
    const std::size_t close = spec.find(']');
    if (close == std::string_view::npos || (close + 1 < spec.size() && spec[close + 1] != ':') ||
        close + 2 == spec.size()) {
      throw std::invalid_argument("control peer '" + std::string(spec) + "': expected [IPV6] or [IPV6]:PORT");
    }
    address = spec.substr(1, close - 1);
    if (close + 1 < spec.size()) port_text = spec.substr(close + 2);
  } else if (std::count(spec.begin(), spec.end(), ':') == 1) {
    const std::size_t colon = spec.find(':');
    address = spec.substr(0, colon);
    port_text = spec.substr(colon + 1);
  }
  peer.address = std::string(address);
  int family = 0;
  std::array<std::uint8_t, 16> bytes{};
  if (!parse_numeric(peer.address, family, bytes)) {
    throw std::invalid_argument("control peer '" + std::string(spec) + "': '" + peer.address +
                                "' is not a numeric IPv4 or IPv6 address (names are not accepted)");
  }
  if (!port_text.empty() || (!spec.empty() && spec.back() == ':')) {
    unsigned value = 0;
    const auto [end, error] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), value);
    if (port_text.empty() || error != std::errc{} || end != port_text.data() + port_text.size() || value == 0 ||
        value > 65535) {
      throw std::invalid_argument("control peer '" + std::string(spec) + "': port '" + std::string(port_text) +
                                  "' is not 1..65535");
    }
    peer.port = static_cast<std::uint16_t>(value);
  }
  return peer;
}

ControlDelivery deliver_to_queue(SpscQueue<KioskCommand>& queue) noexcept {
  return ControlDelivery{push_into_queue, &queue};
}

UdpControlReceiver::UdpControlReceiver(const ControlReceiverOptions& options, ControlMac& mac, ControlDelivery delivery)
    : mac_(mac),
      delivery_(delivery),
      freshness_window_ns_(options.freshness_window_ns),
      log_interval_ns_(options.log_interval_ns),
      max_datagrams_per_poll_(options.max_datagrams_per_poll),
      wall_clock_(options.wall_clock),
      monotonic_clock_(options.monotonic_clock),
      log_(options.log) {
  if (delivery_.deliver == nullptr) throw std::invalid_argument("control receiver: no delivery for accepted commands");
  if (wall_clock_ == nullptr || monotonic_clock_ == nullptr) {
    throw std::invalid_argument("control receiver: wall_clock and monotonic_clock are required");
  }
  if (options.peers.empty()) {
    throw std::invalid_argument("control receiver: no peers configured: no one could send a command");
  }
  if (freshness_window_ns_ <= 0) throw std::invalid_argument("control receiver: the freshness window must be > 0");
  if (log_interval_ns_ <= 0) throw std::invalid_argument("control receiver: the log interval must be > 0");
  if (max_datagrams_per_poll_ == 0) throw std::invalid_argument("control receiver: max datagrams per poll must be > 0");
  for (const ControlPeer& peer : options.peers) {
    ResolvedPeer resolved;
    if (!parse_numeric(peer.address, resolved.family, resolved.address)) {
      throw std::invalid_argument("control receiver: peer '" + peer.address +
                                  "' is not a numeric IPv4 or IPv6 address (names are not accepted)");
    }
    // An IPv4-mapped IPv6 peer is an IPv4 peer (that is how it arrives on a dual-stack socket).
    if (resolved.family == AF_INET6 &&
        IN6_IS_ADDR_V4MAPPED(reinterpret_cast<const in6_addr*>(resolved.address.data()))) {
      std::memmove(resolved.address.data(), resolved.address.data() + 12, 4);
      resolved.family = AF_INET;
    }
    resolved.port = peer.port;
    peers_.push_back(resolved);
  }

  // The control port's own address is numeric like its peers' (a name could resolve to
  // another interface than the one meant), and empty means loopback, never every interface.
  int bind_family = 0;
  std::array<std::uint8_t, 16> bind_bytes{};
  if (!options.bind.host.empty() && !parse_numeric(options.bind.host, bind_family, bind_bytes)) {
    throw std::invalid_argument("control receiver: bind address '" + options.bind.host +
                                "' is not a numeric IPv4 or IPv6 address (names are not accepted)");
  }
  const ResolvedAddress address = resolve_udp(receiving_address(options.bind), true);
  const BoundUdp socket = bind_udp(address, "control receiver");
  fd_ = socket.fd;
  bound_port_ = socket.port;
  std::memcpy(bound_text_, socket.text, sizeof bound_text_);
  // Freshness across restarts: nothing signed before this instant is accepted, so a
  // datagram captured before a restart cannot be replayed after it.
  const std::int64_t start = wall_now();
  high_water_ = start > 0 ? static_cast<std::uint64_t>(start) : 0;
  high_water_seen_.store(high_water_, std::memory_order_relaxed);
}

UdpControlReceiver::~UdpControlReceiver() {
  if (fd_ >= 0) ::close(fd_);
}

std::int64_t UdpControlReceiver::wall_now() noexcept { return wall_clock_->now_ns(); }

std::int64_t UdpControlReceiver::monotonic_now() noexcept { return monotonic_clock_->now_ns(); }

std::size_t UdpControlReceiver::poll() noexcept {
  const std::uint64_t accepted_before = accepted_.load(std::memory_order_relaxed);
  for (std::size_t i = 0; i < max_datagrams_per_poll_; ++i) {
    sockaddr_storage sender{};
    socklen_t sender_length = sizeof sender;
    // MSG_TRUNC: the result is the datagram's real length, so a longer one is seen as such.
    const ssize_t received = ::recvfrom(fd_, buffer_.data(), buffer_.size(), MSG_DONTWAIT | MSG_TRUNC,
                                        reinterpret_cast<sockaddr*>(&sender), &sender_length);
    if (received >= 0) {
      handle(static_cast<std::size_t>(received), sender);
      continue;
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      reject(ControlRejection::kReceiveError, 0, sender, error_text(errno));
    }
    break;
  }
  flush_suppressed();
  return static_cast<std::size_t>(accepted_.load(std::memory_order_relaxed) - accepted_before);
}

std::size_t UdpControlReceiver::wait_and_poll(std::int64_t timeout_ns) noexcept {
  pollfd wait{fd_, POLLIN, 0};
  const timespec limit = wait_timespec(timeout_ns);
  if (::ppoll(&wait, 1, &limit, nullptr) < 0 && errno != EINTR) {
    sockaddr_storage none{};
    reject(ControlRejection::kReceiveError, 0, none, error_text(errno));
  }
  return poll();
}

bool UdpControlReceiver::is_peer(const sockaddr_storage& sender) const noexcept {
  int family = sender.ss_family;
  const std::uint8_t* address = nullptr;
  std::uint16_t port = 0;
  if (family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&sender);
    address = reinterpret_cast<const std::uint8_t*>(&v4->sin_addr);
    port = ntohs(v4->sin_port);
  } else if (family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&sender);
    address = reinterpret_cast<const std::uint8_t*>(&v6->sin6_addr);
    port = ntohs(v6->sin6_port);
    if (IN6_IS_ADDR_V4MAPPED(&v6->sin6_addr)) {
      family = AF_INET;
      address += 12;
    }
  } else {
    return false;
  }
  const std::size_t bytes = family == AF_INET ? 4 : 16;
  for (const ResolvedPeer& peer : peers_) {
    if (peer.family == family && std::equal(address, address + bytes, peer.address.begin()) &&
        (peer.port == 0 || peer.port == port)) {
      return true;
    }
  }
  return false;
}

void UdpControlReceiver::handle(std::size_t size, const sockaddr_storage& sender) noexcept {
  if (!is_peer(sender)) {
    reject(ControlRejection::kUnknownPeer, size, sender, "");
    return;
  }
  ControlDatagram datagram;
  const std::size_t usable = std::min(size, buffer_.size());  // a longer one decodes as kLong
  const ControlDecodeError error = decode_control_datagram({buffer_.data(), usable}, mac_, datagram);
  switch (error) {
    case ControlDecodeError::kNone: break;
    case ControlDecodeError::kBadMac: reject(ControlRejection::kBadMac, size, sender, ""); return;
    case ControlDecodeError::kUnknownCommand: {
      char detail[32];
      std::snprintf(detail, sizeof detail, "code %u", static_cast<unsigned>(buffer_[5]));
      reject(ControlRejection::kUnknownCommand, size, sender, detail);
      return;
    }
    default: reject(ControlRejection::kMalformed, size, sender, describe(error)); return;
  }
  char detail[96];
  if (datagram.counter <= high_water_) {
    std::snprintf(detail, sizeof detail, "counter %" PRIu64 " <= %" PRIu64, datagram.counter, high_water_);
    reject(ControlRejection::kReplayed, size, sender, detail);
    return;
  }
  // Both ways: a counter far ahead would, once accepted, lock out every honest one
  // until the clock caught up. Counters beyond int64 are beyond any window.
  const std::int64_t now = wall_now();
  const bool in_range = datagram.counter <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  const std::int64_t counter = in_range ? static_cast<std::int64_t>(datagram.counter) : 0;
  if (!in_range || counter < now - freshness_window_ns_ || counter > now + freshness_window_ns_) {
    std::snprintf(detail, sizeof detail, "counter %" PRIu64 " is %+.3f s from the receiver's clock", datagram.counter,
                  in_range ? static_cast<double>(counter - now) * 1e-9 : std::numeric_limits<double>::infinity());
    reject(ControlRejection::kStale, size, sender, detail);
    return;
  }
  high_water_ = datagram.counter;
  high_water_seen_.store(high_water_, std::memory_order_relaxed);
  if (!delivery_.deliver(delivery_.context, datagram.command)) {
    reject(ControlRejection::kDeliveryDropped, size, sender, command_name(datagram.command));
    return;
  }
  bump_relaxed(accepted_);
  char from[64];
  format_address(sender, from, sizeof from);
  char line[160];
  std::snprintf(line, sizeof line, "accepted '%s' from %s (counter %" PRIu64 ")", command_name(datagram.command), from,
                datagram.counter);
  log_event(kAcceptedSlot, line);
}

void UdpControlReceiver::reject(ControlRejection kind, std::size_t size, const sockaddr_storage& sender,
                                const char* detail) noexcept {
  bump_relaxed(rejected_[static_cast<std::size_t>(kind)]);
  char from[64] = "";
  if (sender.ss_family == AF_INET || sender.ss_family == AF_INET6) format_address(sender, from, sizeof from);
  char line[256];
  if (kind == ControlRejection::kReceiveError) {
    std::snprintf(line, sizeof line, "refused: %s (%s)", describe(kind), detail);
  } else {
    std::snprintf(line, sizeof line, "refused %zu-byte datagram from %s: %s%s%s%s", size, from, describe(kind),
                  detail[0] != '\0' ? " (" : "", detail, detail[0] != '\0' ? ")" : "");
  }
  log_event(static_cast<std::size_t>(kind), line);
}

void UdpControlReceiver::log_event(std::size_t slot, const char* what) noexcept {
  const std::int64_t now = monotonic_now();
  if (logged_once_[slot] && now - last_logged_ns_[slot] < log_interval_ns_) {
    ++suppressed_[slot];
    return;
  }
  if (log_ != nullptr) {
    char line[448];
    if (suppressed_[slot] > 0) {
      std::snprintf(line, sizeof line, "control receiver on %s: %s; %" PRIu64 " more like it since the last line",
                    bound_text_, what, suppressed_[slot]);
    } else {
      std::snprintf(line, sizeof line, "control receiver on %s: %s", bound_text_, what);
    }
    log_(line);
  }
  logged_once_[slot] = true;
  last_logged_ns_[slot] = now;
  suppressed_[slot] = 0;
}

void UdpControlReceiver::flush_suppressed() noexcept {
  // Events held back by the rate limit are summed up once their interval is over, so a
  // flood that stops is still reported.
  const std::int64_t now = monotonic_now();
  for (std::size_t slot = 0; slot < kLogSlots; ++slot) {
    if (suppressed_[slot] == 0 || now - last_logged_ns_[slot] < log_interval_ns_) continue;
    if (log_ != nullptr) {
      char line[256];
      std::snprintf(line, sizeof line, "control receiver on %s: %" PRIu64 " more %s in the last %.0f s", bound_text_,
                    suppressed_[slot],
                    slot == kAcceptedSlot ? "accepted commands" : describe(static_cast<ControlRejection>(slot)),
                    static_cast<double>(now - last_logged_ns_[slot]) * 1e-9);
      log_(line);
    }
    last_logged_ns_[slot] = now;
    suppressed_[slot] = 0;
  }
}

ControlReceiverCounters UdpControlReceiver::counters() const noexcept {
  ControlReceiverCounters c;
  c.accepted = accepted_.load(std::memory_order_relaxed);
  for (std::size_t kind = 0; kind < kControlRejectionKinds; ++kind) {
    c.rejected[kind] = rejected_[kind].load(std::memory_order_relaxed);
  }
  c.high_water = high_water_seen_.load(std::memory_order_relaxed);
  return c;
}

std::uint64_t UdpControlReceiver::rejected(ControlRejection kind) const noexcept {
  return rejected_[static_cast<std::size_t>(kind)].load(std::memory_order_relaxed);
}

}  // namespace kata::net
