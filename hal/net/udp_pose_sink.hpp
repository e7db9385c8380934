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
  // Resolves and opens; throws std::runtime_error / std::invalid_argument saying what failed.
  explicit UdpPoseSink(const HostPort& destination, LinkLogFn log = log_link_to_stderr);
  ~UdpPoseSink() override;
  UdpPoseSink(const UdpPoseSink&) = delete;
  UdpPoseSink& operator=(const UdpPoseSink&) = delete;

  bool send(std::span<const std::uint8_t> packet) noexcept override;
  bool never_blocks() const noexcept override { return true; }  // non-blocking send or write
  SinkCounters counters() const noexcept override;

 private:
  int fd_ = -1;
  ResolvedAddress destination_;
  char destination_text_[64] = {};
  LinkLogFn log_;
  std::bitset<256> logged_errno_;  // output thread only
  CountsOf<SinkCounters> counts_;  // reopens stay 0: a UDP socket has nothing to reopen
};

}  // namespace kata::net
