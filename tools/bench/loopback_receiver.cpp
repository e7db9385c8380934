#include "tools/bench/loopback_receiver.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>

#include "engine/protocol/pose_packet.hpp"
#include "hal/net/endpoint.hpp"

namespace kata::cli {
namespace {

[[noreturn]] void throw_pty_error(const char* what) {
  throw std::runtime_error(std::string("bench receiver: ") + what + ": " + std::strerror(errno));
}

// Raw mode: no line discipline between kata's bytes and the decoder (no echo, no
// newline translation, no 0x03 as a signal), as on a real serial line set up by the sink.
void make_raw(int fd) {
  termios t{};
  if (::tcgetattr(fd, &t) != 0) throw_pty_error("tcgetattr on the pty");
  ::cfmakeraw(&t);
  if (::tcsetattr(fd, TCSANOW, &t) != 0) throw_pty_error("tcsetattr on the pty");
}

}  // namespace

LoopbackReceiver::LoopbackReceiver(ReceiverLink link) : link_(link) {
  if (link == ReceiverLink::kUdp) {
    // Room for seconds of packets at any rate, so a receiver held off by the scheduler
    // does not lose what the engine sent (the sink is what is measured, not this end).
    const net::BoundUdp socket = net::bind_udp(net::resolve_udp({"127.0.0.1", 0}, true), "bench receiver",
                                               {.nonblocking = false, .receive_buffer_bytes = 8 * 1024 * 1024});
    fd_ = socket.fd;
    sink_spec_ = "udp:127.0.0.1:" + std::to_string(socket.port);
    return;
  }
  fd_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (fd_ < 0) throw_pty_error("posix_openpt");
  try {
    if (::grantpt(fd_) != 0) throw_pty_error("grantpt");
    if (::unlockpt(fd_) != 0) throw_pty_error("unlockpt");
    const char* name = ::ptsname(fd_);
    if (name == nullptr) throw_pty_error("ptsname");
    const std::string slave = name;
    make_raw(fd_);
    pty_slave_ = ::open(slave.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (pty_slave_ < 0) throw_pty_error(("open " + slave).c_str());
    make_raw(pty_slave_);
    sink_spec_ = "serial:" + slave;
  } catch (...) {
    if (pty_slave_ >= 0) ::close(pty_slave_);
    ::close(fd_);
    throw;
  }
}

LoopbackReceiver::~LoopbackReceiver() {
  stop();
  if (pty_slave_ >= 0) ::close(pty_slave_);
  ::close(fd_);
}

void LoopbackReceiver::start() {
  thread_ = std::thread([this] { run(); });
}

void LoopbackReceiver::stop() {
  stop_.store(true, std::memory_order_relaxed);
  if (thread_.joinable()) thread_.join();
}

void LoopbackReceiver::take(const PosePacket& packet) noexcept {
  if (!seen_any_) first_sequence_ = packet.sequence;
  seen_any_ = true;
}

void LoopbackReceiver::read_ready() noexcept {
  std::array<std::uint8_t, 512> buffer{};
  for (;;) {
    if (link_ == ReceiverLink::kUdp) {
      const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT | MSG_TRUNC);
      if (n < 0) return;
      // MSG_TRUNC returns the datagram's real size; one longer than the buffer is
      // longer than a packet too, and decodes as kLong from the buffer's length.
      const auto size = static_cast<std::size_t>(n) < buffer.size() ? static_cast<std::size_t>(n) : buffer.size();
      PosePacket packet;
      if (decoder_.decode_datagram(std::span<const std::uint8_t>(buffer.data(), size), packet) ==
          PoseDecodeError::kNone) {
        take(packet);
      }
    } else {
      // The master is blocking: look before reading, so that nothing here waits.
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 0) <= 0 || (p.revents & POLLIN) == 0) return;
      const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
      if (n <= 0) return;
      decoder_.feed_stream(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)),
                           [this](const PosePacket& packet) { take(packet); });
    }
  }
}

void LoopbackReceiver::run() noexcept {
  for (;;) {
    const bool stopping = stop_.load(std::memory_order_relaxed);
    pollfd p{fd_, POLLIN, 0};
    // After stop, only what is already queued is read (timeout 0).
    const int ready = ::poll(&p, 1, stopping ? 0 : 20);
    if (ready <= 0) {
      if (stopping) return;
      continue;
    }
    read_ready();
  }
}

ReceiverCounts LoopbackReceiver::counts() const noexcept {
  const PoseStreamCounters& decoded = decoder_.counters();
  ReceiverCounts c;
  c.packets = decoded.packets;
  c.bad = decoded.rejected_total() + decoded.framing_errors;
  c.gaps = decoded.missing + first_sequence_;
  c.out_of_order = decoded.out_of_order;
  return c;
}

}  // namespace kata::cli
