#pragma once
// What the control-port tests share: a key, datagrams signed with it (also ones no honest
// sender makes: unknown codes, reserved bits), a UDP sender bound to a chosen loopback
// address, and a pump that polls the receiver until it has handled what was sent.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/protocol/control_datagram.hpp"
#include "engine/protocol/little_endian.hpp"
#include "hal/crypto/hmac_sha256.hpp"
#include "hal/net/udp_control_receiver.hpp"

namespace kata::test {

inline std::vector<std::uint8_t> test_key(std::uint8_t salt = 0) {
  std::vector<std::uint8_t> key(32);
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(0xA0 + i + salt);
  return key;
}

using ControlBytes = std::array<std::uint8_t, kControlDatagramBytes>;

// A datagram with any command byte and reserved field, tagged with `mac`.
inline ControlBytes signed_datagram(ControlMac& mac, std::uint8_t code, std::uint64_t counter,
                                    std::uint16_t reserved = 0) {
  ControlBytes bytes{};
  EXPECT_TRUE(encode_control_datagram({KioskCommand::kStartSession, counter}, mac, bytes));
  bytes[5] = code;
  wire::put_u16(bytes.data() + 6, reserved);
  EXPECT_TRUE(mac.compute(std::span(bytes).first<kControlMacOffset>(),
                          std::span(bytes).subspan<kControlMacOffset, kControlMacBytes>()));
  return bytes;
}

class LoopbackSender {
 public:
  // Bound to `address` (e.g. "127.0.0.2") and `port` (0: any).
  explicit LoopbackSender(const char* address = "127.0.0.1", std::uint16_t port = 0) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in from{};
    from.sin_family = AF_INET;
    from.sin_port = htons(port);
    ::inet_pton(AF_INET, address, &from.sin_addr);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<const sockaddr*>(&from), sizeof from), 0) << address;
    socklen_t length = sizeof from;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&from), &length);
    port_ = ntohs(from.sin_port);
  }
  ~LoopbackSender() { ::close(fd_); }
  LoopbackSender(const LoopbackSender&) = delete;
  LoopbackSender& operator=(const LoopbackSender&) = delete;

  void send(std::span<const std::uint8_t> bytes, std::uint16_t to_port) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(to_port);
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(bytes.size()));
  }
  std::uint16_t port() const { return port_; }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

inline std::uint64_t events_of(const net::ControlReceiverCounters& c) {
  std::uint64_t total = c.accepted;
  for (const std::uint64_t n : c.rejected) total += n;
  return total;
}

// Polls until the receiver has handled `events` datagrams in all (accepted or refused),
// or 5 s of real time passed; loopback delivers in microseconds.
inline void pump_until(net::UdpControlReceiver& receiver, std::uint64_t events) {
  timespec start{};
  ::clock_gettime(CLOCK_MONOTONIC, &start);
  for (;;) {
    receiver.wait_and_poll(50'000'000);
    if (events_of(receiver.counters()) >= events) return;
    timespec now{};
    ::clock_gettime(CLOCK_MONOTONIC, &now);
    if (now.tv_sec - start.tv_sec > 5) {
      ADD_FAILURE() << "the receiver handled " << events_of(receiver.counters()) << " datagrams, not " << events;
      return;
    }
  }
}

}  // namespace kata::test
