#pragma once
// PoseSink over UDP: one pose packet per datagram to HOST:PORT (IPv4 or IPv6), sent
// with a non-blocking sendto from the output thread. A failed send (buffer full, no
// route, ...) is counted and logged once per kind of error (errno); the sink never
// blocks or throws once open. counters() may be read from any thread.
#include <atomic>
#include <bitset>
#include <cstdint>
#include <span>
#include <string>

#include "engine/loop/counters.hpp"
#include "engine/ports/pose_sink.hpp"
#include "engine/protocol/link_log.hpp"
#include "hal/net/endpoint.hpp"

namespace kata::net {

class UdpPoseSink final : public PoseSink {
 public:
  // How a datagram nobody receives shows.
  enum class Refusals {
    kUnseen,   // sendto on an unconnected socket: a closed port is invisible (the display may come later)
    kCounted,  // the socket connect()ed to the destination: the kernel reports the ICMP "port
               // unreachable" of a datagram on the next send (ECONNREFUSED), counted as a failure;
               // so a receiver that is gone shows as failures, about every other packet
  };
  // Resolves and opens; throws std::runtime_error / std::invalid_argument saying what failed.
  // `name` starts its log lines ("udp sink", "osc sink").
  explicit UdpPoseSink(const HostPort& destination, LinkLogFn log = log_link_to_stderr,
                       Refusals refusals = Refusals::kUnseen, const char* name = "udp sink");
  ~UdpPoseSink() override;
  UdpPoseSink(const UdpPoseSink&) = delete;
  UdpPoseSink& operator=(const UdpPoseSink&) = delete;

  bool send(std::span<const std::uint8_t> packet) noexcept override;
  bool never_blocks() const noexcept override { return true; }  // non-blocking send or write
  SinkCounters counters() const noexcept override;

 private:
  int fd_ = -1;
  bool connected_ = false;
  ResolvedAddress destination_;
  char destination_text_[64] = {};
  const char* name_;
  LinkLogFn log_;
  std::bitset<256> logged_errno_;  // output thread only
  CountsOf<SinkCounters> counts_;  // reopens stay 0: a UDP socket has nothing to reopen
};

}  // namespace kata::net
