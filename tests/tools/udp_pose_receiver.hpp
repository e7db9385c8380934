#pragma once
// The receiving end of a UDP pose link for the `kata run` tests: every datagram sent
// to it decoded (CRC checked) by the project's decoder, on a thread of its own.
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstddef>
#include <atomic>
#include <cstdint>
#include <span>
#include <thread>
#include <vector>

#include "engine/protocol/pose_packet.hpp"
#include "engine/protocol/pose_stream.hpp"

namespace kata::test {

// A UDP receiver on 127.0.0.1, on a port of the system's choosing, with a receive
// buffer large enough for a whole run (so a busy test machine loses nothing here).
class UdpPoseReceiver {
 public:
  UdpPoseReceiver() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    const int bytes = 8 << 20;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { receive(); });
  }
  ~UdpPoseReceiver() {
    stop();
    ::close(fd_);
  }
  std::uint16_t port() const { return port_; }
  // Waits until nothing arrived for a while, then returns everything decoded.
  std::vector<PosePacket> finish() {
    stop();
    return packets_;
  }
  const PoseStreamCounters& counters() const { return decoder_.counters(); }
  // Packets decoded so far that carry a new frame (flag bit 3 clear). Any thread.
  std::size_t new_frame_packets() const { return new_frame_packets_.load(); }

 private:
  void stop() {
    if (!thread_.joinable()) return;
    done_.store(true);
    thread_.join();
  }
  void receive() {
    std::array<std::uint8_t, 2048> buffer{};
    int idle_ms = 0;
    while (!done_.load() || idle_ms < 500) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) {
        idle_ms += 50;
        continue;
      }
      idle_ms = 0;
      const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), 0);
      if (n < 0) continue;
      PosePacket packet;
      if (decoder_.decode_datagram(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)), packet) ==
          PoseDecodeError::kNone) {
        packets_.push_back(packet);
        if ((packet.flags & kPoseNoInput) == 0) new_frame_packets_.fetch_add(1);
      }
    }
  }

  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> done_{false};
  std::atomic<std::size_t> new_frame_packets_{0};
  PoseStreamDecoder decoder_;
  std::vector<PosePacket> packets_;
  std::thread thread_;
};

}  // namespace kata::test
