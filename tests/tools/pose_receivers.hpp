#pragma once
// The receiving ends of the pose links for the `kata run` and control-loop tests: what
// kata sends over UDP (one packet per datagram) or over a serial line (a pty pair:
// COBS-framed stream) is decoded, CRC checked, by the project's decoder on a thread of
// the receiver's own. Pose packets and move-event packets are kept apart.
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "engine/protocol/pose_packet.hpp"
#include "engine/protocol/pose_stream.hpp"
#include "tests/support/loopback_udp.hpp"

namespace kata::test {

// The thread both receivers share: polls one descriptor, decodes what it reads, and
// once asked to stop keeps reading until nothing has arrived for 500 ms (so a run's
// last packets are not lost to the stop).
class PoseReceiverThread {
 public:
  PoseReceiverThread(const PoseReceiverThread&) = delete;
  PoseReceiverThread& operator=(const PoseReceiverThread&) = delete;

  // Waits until nothing arrived for a while, then returns everything decoded.
  std::vector<PosePacket> finish() {
    stop();
    return packets_;
  }
  // After finish(): the move events, each with the number of pose packets received
  // before it (so a test can check it came right after its pose).
  struct ReceivedEvent {
    MoveEventPacket event;
    std::size_t poses_before = 0;
  };
  const std::vector<ReceivedEvent>& events() const { return events_; }
  const PoseStreamCounters& counters() const { return decoder_.counters(); }
  // Packets decoded so far that carry a new frame (flag bit 3 clear). Any thread.
  std::size_t new_frame_packets() const { return new_frame_packets_.load(); }
  // Pose packets decoded so far, of either kind. Any thread.
  std::size_t pose_packets() const { return pose_packets_.load(); }

 protected:
  enum class Framing { kDatagram, kCobsStream };
  PoseReceiverThread() = default;
  ~PoseReceiverThread() { stop(); }
  void start(int fd, Framing framing) {
    thread_ = std::thread([this, fd, framing] { receive(fd, framing); });
  }
  // A derived receiver calls this before closing its descriptors.
  void stop() {
    if (!thread_.joinable()) return;
    done_.store(true);
    thread_.join();
  }

 private:
  void keep(const PosePacket& packet) {
    packets_.push_back(packet);
    pose_packets_.fetch_add(1);
    if ((packet.flags & kPoseNoInput) == 0) new_frame_packets_.fetch_add(1);
  }
  void keep_event(const MoveEventPacket& event) { events_.push_back({event, packets_.size()}); }
  void receive(int fd, Framing framing) {
    std::array<std::uint8_t, 4096> buffer{};
    int idle_ms = 0;
    while (!done_.load() || idle_ms < 500) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0 || (p.revents & POLLIN) == 0) {
        idle_ms += 50;
        continue;
      }
      idle_ms = 0;
      const ssize_t n = ::read(fd, buffer.data(), buffer.size());
      // An empty read ends nothing on a pty; an empty datagram is still a datagram.
      if (n < 0 || (n == 0 && framing == Framing::kCobsStream)) continue;
      const std::span<const std::uint8_t> bytes(buffer.data(), static_cast<std::size_t>(n));
      if (framing == Framing::kDatagram) {
        PosePacket packet;
        MoveEventPacket event;
        switch (decoder_.decode_datagram(bytes, packet, event)) {
          case StreamPacketKind::kPose: keep(packet); break;
          case StreamPacketKind::kMoveEvent: keep_event(event); break;
          case StreamPacketKind::kRejected: break;
        }
      } else {
        decoder_.feed_stream(
            bytes, [this](const PosePacket& packet) { keep(packet); },
            [this](const MoveEventPacket& event) { keep_event(event); });
      }
    }
  }

  std::atomic<bool> done_{false};
  std::atomic<std::size_t> pose_packets_{0};
  std::atomic<std::size_t> new_frame_packets_{0};
  PoseStreamDecoder decoder_;
  std::vector<PosePacket> packets_;
  std::vector<ReceivedEvent> events_;
  std::thread thread_;
};

// A UDP receiver on 127.0.0.1, on a port of the system's choosing, with a receive
// buffer large enough for a whole run (so a busy test machine loses nothing here).
class UdpPoseReceiver : public PoseReceiverThread {
 public:
  UdpPoseReceiver() {
    fd_ = bind_loopback(SOCK_DGRAM, port_);
    const int bytes = 8 << 20;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes);
    start(fd_, Framing::kDatagram);
  }
  ~UdpPoseReceiver() {
    stop();
    ::close(fd_);
  }
  std::uint16_t port() const { return port_; }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

// The far end of a serial link: a pty pair in raw mode, kata writing to the slave.
class PtyPoseReceiver : public PoseReceiverThread {
 public:
  PtyPoseReceiver() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    ::grantpt(master_);
    ::unlockpt(master_);
    slave_path_ = ::ptsname(master_);
    termios t{};
    ::tcgetattr(master_, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(master_, TCSANOW, &t);
    // Holding the slave open keeps the master from reading EIO (hang-up) before kata
    // opens it and after it closes it; raw here too.
    slave_ = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
    ::tcgetattr(slave_, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(slave_, TCSANOW, &t);
    start(master_, Framing::kCobsStream);
  }
  ~PtyPoseReceiver() {
    stop();
    ::close(slave_);
    ::close(master_);
  }
  const std::string& slave_path() const { return slave_path_; }

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
};

}  // namespace kata::test
