#pragma once
// The kiosk's control port: signed control datagrams (engine/protocol/control_datagram,
// docs/control.md) received on a bound UDP address, checked, and the accepted commands
// handed to the control thread.
//
// A datagram is accepted only when, in this order (the first failure is its rejection):
//   1. its source address is one of the configured peers (and its port, when the peer
//      names one)                                                   else kUnknownPeer
//   2. it is 48 bytes of version 1 "KCTL"                           else kMalformed
//   3. its HMAC-SHA256 tag is right under the key                   else kBadMac
//   4. its reserved field is 0 and its command a KioskCommand       else kMalformed / kUnknownCommand
//   5. its counter is greater than the high-water mark: the last accepted counter, and
//      at first the receiver's CLOCK_REALTIME at construction       else kReplayed
//   6. its counter is within freshness_window of the receiver's CLOCK_REALTIME, either
//      way                                                          else kStale
// An accepted datagram raises the high-water mark to its counter and its command goes
// to the delivery function; a full consumer counts kDeliveryDropped. A rejected one
// changes nothing but its counter. The peer check comes first, so a stranger's flood
// costs no HMAC computation.
//
// Threads and time: poll()/wait_and_poll() run on one non-real-time thread (kata run's
// housekeeping thread), never on the frame path; counters() from any thread. After the
// constructor nothing allocates, throws or locks; the socket is non-blocking and
// poll() reads at most max_datagrams_per_poll datagrams, so a flood cannot hold its
// thread. Rejections are logged at most one line per kind per log_interval_ns (the
// line says how many of that kind came since the previous one), accepted commands
// likewise, so a flood cannot fill the journal; the counters carry every event.
//
// Wiring: hal/ may not include platform/, so the key and its HMAC come in as a
// ControlMac. tools/run/control_port.hpp does the whole composition (key file ->
// HmacSha256 -> this receiver) from one options struct; kata run should use that, with
// a delivery into the kiosk's command queue (deliver_to_queue), and call
// wait_and_poll() on its housekeeping thread.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <sys/socket.h>

#include "engine/loop/counters.hpp"
#include "engine/loop/spsc_queue.hpp"
#include "engine/ports/clock.hpp"
#include "engine/protocol/control_datagram.hpp"
#include "engine/protocol/kiosk_command.hpp"
#include "engine/protocol/link_log.hpp"
#include "hal/net/endpoint.hpp"

namespace kata::net {

// Who may send commands: a numeric IPv4 or IPv6 address (names are refused: what a
// name resolves to can change under the receiver), and a port, or 0 for any port.
struct ControlPeer {
  std::string address;
  std::uint16_t port = 0;
};

// "ADDR", "ADDR:PORT", "IPV6", "[IPV6]" or "[IPV6]:PORT", e.g. "127.0.0.1",
// "10.0.0.5:7001", "::1", "[fe80::1]:7001". Throws std::invalid_argument naming the
// spec when the address is not numeric or the port not 1..65535.
ControlPeer parse_control_peer(std::string_view spec);

struct ControlReceiverOptions {
  // The address and port to bind; loopback by default. Port 0 asks the system for a
  // free one (tests; bound_port() says which).
  HostPort bind{"127.0.0.1", 0};
  // At least one; by default only this host (IPv4 and IPv6 loopback, any port).
  std::vector<ControlPeer> peers{{"127.0.0.1", 0}, {"::1", 0}};
  // How far a counter may be from the receiver's CLOCK_REALTIME, either way: bounds
  // how late a withheld datagram can be delivered and the clock skew tolerated.
  std::int64_t freshness_window_ns = 30'000'000'000;
  // Rate limit of the log: at most one line per kind per interval.
  std::int64_t log_interval_ns = 10'000'000'000;
  // Datagrams read per poll() at most (the rest wait in the socket buffer).
  std::size_t max_datagrams_per_poll = 64;
  // The time base of the counters: a Clock whose now_ns() is CLOCK_REALTIME ns
  // (platform/linux's WallClock; tests inject one). Required; must outlive the receiver.
  Clock* wall_clock = nullptr;
  // The log's intervals: a monotonic Clock (MonotonicClock). Required, likewise.
  Clock* monotonic_clock = nullptr;
  LinkLogFn log = log_link_to_stderr;
};

// Where accepted commands go: deliver(context, command) is called on the polling
// thread; it returns false when the command could not be taken (counted as
// kDeliveryDropped). Must not block.
struct ControlDelivery {
  bool (*deliver)(void* context, KioskCommand command) noexcept = nullptr;
  void* context = nullptr;
};

// Pushes into `queue` (drop-newest when full: counted by the queue and the receiver).
// The queue must outlive the receiver; the receiver's thread is its only producer.
ControlDelivery deliver_to_queue(SpscQueue<KioskCommand>& queue) noexcept;

enum class ControlRejection : std::uint8_t {
  kUnknownPeer,     // source address (or port) not among the peers
  kMalformed,       // not a 48-byte version 1 KCTL datagram (short, long, bad magic or version), or reserved bits set
  kBadMac,          // tag missing, wrong or made with another key: unsigned or forged
  kUnknownCommand,  // authentic, but the command byte is no KioskCommand
  kReplayed,        // counter not above the high-water mark (a repeat, an older datagram, or one from before the start)
  kStale,  // counter outside the freshness window of the receiver's clock (withheld, or the sender's clock is off)
  kDeliveryDropped,  // accepted, but the consumer was full
  kReceiveError,     // recvfrom/ppoll failed
};
inline constexpr std::size_t kControlRejectionKinds = 8;
const char* describe(ControlRejection rejection) noexcept;

struct ControlReceiverCounters {
  std::uint64_t accepted = 0;                                    // commands delivered
  std::array<std::uint64_t, kControlRejectionKinds> rejected{};  // by ControlRejection
  std::uint64_t high_water = 0;  // counter of the last accepted datagram (the start time before any)
};

class UdpControlReceiver {
 public:
  // Resolves the peers, binds (non-blocking). Throws std::invalid_argument for bad
  // options (no peers, a non-numeric peer, a window or interval <= 0, no delivery)
  // and std::runtime_error when the socket cannot be bound, each saying what.
  // `mac` holds the key and must outlive the receiver; the receiver's thread is its
  // only user.
  UdpControlReceiver(const ControlReceiverOptions& options, ControlMac& mac, ControlDelivery delivery);
  ~UdpControlReceiver();
  UdpControlReceiver(const UdpControlReceiver&) = delete;
  UdpControlReceiver& operator=(const UdpControlReceiver&) = delete;

  // Handles the datagrams waiting, without blocking; returns how many were accepted.
  std::size_t poll() noexcept;
  // Waits up to timeout_ns (CLOCK_MONOTONIC, whatever the injected clocks) for a
  // datagram, then poll(). Returns how many were accepted.
  std::size_t wait_and_poll(std::int64_t timeout_ns) noexcept;

  ControlReceiverCounters counters() const noexcept;
  std::uint64_t rejected(ControlRejection kind) const noexcept;
  // The socket, for a caller that waits on several descriptors (readable = call poll()).
  int fd() const noexcept { return fd_; }
  std::uint16_t bound_port() const noexcept { return bound_port_; }

 private:
  struct ResolvedPeer {
    int family = 0;                          // AF_INET or AF_INET6
    std::array<std::uint8_t, 16> address{};  // 4 bytes used for IPv4
    std::uint16_t port = 0;                  // host order; 0 = any
  };
  // One log slot per rejection kind and one for accepted commands.
  static constexpr std::size_t kLogSlots = kControlRejectionKinds + 1;
  static constexpr std::size_t kAcceptedSlot = kControlRejectionKinds;

  void handle(std::size_t size, const sockaddr_storage& sender) noexcept;
  bool is_peer(const sockaddr_storage& sender) const noexcept;
  void reject(ControlRejection kind, std::size_t size, const sockaddr_storage& sender, const char* detail) noexcept;
  // Logs `what` for `slot` when its interval has passed (or it is the first).
  void log_event(std::size_t slot, const char* what) noexcept;
  void flush_suppressed() noexcept;
  std::int64_t wall_now() noexcept;
  std::int64_t monotonic_now() noexcept;

  int fd_ = -1;
  ControlMac& mac_;
  ControlDelivery delivery_;
  std::vector<ResolvedPeer> peers_;
  std::int64_t freshness_window_ns_;
  std::int64_t log_interval_ns_;
  std::size_t max_datagrams_per_poll_;
  Clock* wall_clock_;
  Clock* monotonic_clock_;
  LinkLogFn log_;
  std::uint16_t bound_port_ = 0;
  char bound_text_[64] = {};
  // One byte more than a datagram, so that a longer one is seen as such (with MSG_TRUNC).
  std::array<std::uint8_t, kControlDatagramBytes + 1> buffer_{};

  // Polling thread only.
  std::uint64_t high_water_ = 0;
  std::array<std::int64_t, kLogSlots> last_logged_ns_{};
  std::array<bool, kLogSlots> logged_once_{};
  std::array<std::uint64_t, kLogSlots> suppressed_{};

  // Written by the polling thread, read by any.
  std::atomic<std::uint64_t> accepted_{0};
  std::atomic<std::uint64_t> high_water_seen_{0};
  std::array<std::atomic<std::uint64_t>, kControlRejectionKinds> rejected_{};
};

}  // namespace kata::net
