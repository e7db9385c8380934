#pragma once
// The kiosk's control port as `kata run` wires it: the key file, HMAC-SHA256 on it and
// the UDP receiver, built from one options struct (docs/control.md).
//
// For the integrator (the configuration key names are suggestions; the service owns them):
//   ControlPortOptions o;
//   o.receiver.bind = net::parse_bind_spec("127.0.0.1:7010");        // config: control.bind
//   o.receiver.peers = {net::parse_control_peer("127.0.0.1")};        // config: control.peers
//   o.receiver.freshness_window_ns = 30'000'000'000;                  // config: control.window_s
//   o.key_path = "/etc/kata/control.key";                             // config: control.key
//   ControlPort port(o, net::deliver_to_queue(kiosk_commands));       // load time: may throw
//   ... on the housekeeping thread: port.receiver().wait_and_poll(100'000'000);
//   ... in the status line: port.receiver().counters()
// The constructor throws std::runtime_error / std::invalid_argument naming the key file
// or the bad option (kata's main prints it and exits 1). After it, the receiver's rules
// hold (hal/net/udp_control_receiver.hpp): its poll belongs to one non-real-time
// thread; the delivery's consumer is the control thread.
#include <string>

#include "hal/crypto/hmac_sha256.hpp"
#include "hal/net/udp_control_receiver.hpp"
#include "platform/linux/monotonic_clock.hpp"

namespace kata::cli {

struct ControlPortOptions {
  net::ControlReceiverOptions receiver;  // bind, peers, freshness window, log
  std::string key_path;                  // the key file (hal/crypto/control_key.hpp)
};

class ControlPort {
 public:
  ControlPort(const ControlPortOptions& options, net::ControlDelivery delivery);
  ControlPort(const ControlPort&) = delete;
  ControlPort& operator=(const ControlPort&) = delete;

  net::UdpControlReceiver& receiver() noexcept { return receiver_; }
  const net::UdpControlReceiver& receiver() const noexcept { return receiver_; }

 private:
  HmacSha256 mac_;  // holds its own copy of the key (in OpenSSL's context); the file's bytes are wiped
  // The receiver's clocks where the options name none (before receiver_: it keeps them).
  WallClock wall_clock_;
  MonotonicClock monotonic_clock_;
  net::UdpControlReceiver receiver_;
};

}  // namespace kata::cli
