#include "tools/bench/loopback_receiver.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>

#include "engine/protocol/pose_packet.hpp"
#include "hal/net/endpoint.hpp"

namespace kata::cli {

LoopbackReceiver::LoopbackReceiver() {
  // Room for seconds of packets at any rate, so a receiver held off by the scheduler
  // does not lose what the engine sent (the sink is what is measured, not this end).
  const net::BoundUdp socket = net::bind_udp(net::resolve_udp({"127.0.0.1", 0}, true), "bench receiver",
                                             {.nonblocking = false, .receive_buffer_bytes = 8 * 1024 * 1024});
  fd_ = socket.fd;
  port_ = socket.port;
}

LoopbackReceiver::~LoopbackReceiver() {
  stop();
  ::close(fd_);
}

void LoopbackReceiver::start() {
  thread_ = std::thread([this] { run(); });
}

void LoopbackReceiver::stop() {
  stop_.store(true, std::memory_order_relaxed);
  if (thread_.joinable()) thread_.join();
}

void LoopbackReceiver::take(const std::uint8_t* data, std::size_t size) noexcept {
  PosePacket packet;
  if (decoder_.decode_datagram(std::span<const std::uint8_t>(data, size), packet) != PoseDecodeError::kNone) return;
  if (!seen_any_) first_sequence_ = packet.sequence;
  seen_any_ = true;
}

void LoopbackReceiver::run() noexcept {
  std::array<std::uint8_t, 512> buffer{};
  for (;;) {
    const bool stopping = stop_.load(std::memory_order_relaxed);
    pollfd p{fd_, POLLIN, 0};
    // After stop, only what is already queued is read (timeout 0).
    const int ready = ::poll(&p, 1, stopping ? 0 : 20);
    if (ready <= 0) {
      if (stopping) return;
      continue;
    }
    for (;;) {
      const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT | MSG_TRUNC);
      if (n < 0) break;
      // MSG_TRUNC returns the datagram's real size; one longer than the buffer is
      // longer than a packet too, and decodes as kLong from the buffer's length.
      const auto size = static_cast<std::size_t>(n);
      take(buffer.data(), size < buffer.size() ? size : buffer.size());
    }
  }
}

ReceiverCounts LoopbackReceiver::counts() const noexcept {
  const PoseStreamCounters& decoded = decoder_.counters();
  ReceiverCounts c;
  c.packets = decoded.packets;
  c.bad = decoded.rejected_total();
  c.gaps = decoded.missing + first_sequence_;
  c.out_of_order = decoded.out_of_order;
  return c;
}

}  // namespace kata::cli
