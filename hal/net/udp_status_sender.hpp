#pragma once
// Status lines over UDP: one text datagram (no terminator) per line to HOST:PORT, from
// a socket bound to a configured local address (loopback by default), so the status
// leaves only through the interface the installation chose. Sent non-blocking; a
// failed send is counted, never thrown. Not for the frame path (housekeeping sends).
#include <atomic>
#include <cstdint>
#include <string>

#include "hal/net/endpoint.hpp"

namespace kata::net {

class UdpStatusSender {
 public:
  // bind_address: a numeric or resolvable local address without port ("" = the
  // loopback address of the destination's family). Throws std::invalid_argument /
  // std::runtime_error naming the spec when resolving, opening or binding fails (e.g.
  // the address is not this host's, or the destination cannot be reached from it).
  UdpStatusSender(const HostPort& destination, const std::string& bind_address);
  ~UdpStatusSender();
  UdpStatusSender(const UdpStatusSender&) = delete;
  UdpStatusSender& operator=(const UdpStatusSender&) = delete;

  bool send(const char* line) noexcept;
  std::uint64_t failures() const noexcept { return failures_.load(std::memory_order_relaxed); }
  // The local address the socket is bound to, "ADDR:PORT".
  const char* local_address() const noexcept { return local_text_; }

 private:
  int fd_ = -1;
  ResolvedAddress destination_;
  char local_text_[64] = {};
  std::atomic<std::uint64_t> failures_{0};
};

}  // namespace kata::net
