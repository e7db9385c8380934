#pragma once
// The far end of the sink `kata bench` measures, on this machine: either a UDP socket on
// 127.0.0.1 (a port the system picks) for a udp: sink, or a pseudo-terminal pair for a
// serial: sink (kata writes to the slave, as to a serial line; this end reads the
// master). A thread decodes every packet with the project's pose-stream decoder (CRC
// checked, sequence gaps and reordering counted, as a display counts them): whole
// datagrams on UDP, COBS frames on the pty.
//
// Its thread runs on the normal scheduler and never allocates once started (a fixed
// receive buffer, the decoder's fixed counters), so the bench's allocation count covers it.
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "engine/protocol/pose_stream.hpp"

namespace kata::cli {

// Which sink the receiver is the far end of.
enum class ReceiverLink : std::uint8_t { kUdp, kSerialPty };

struct ReceiverCounts {
  std::uint64_t packets = 0;       // pose packets that decoded
  std::uint64_t bad = 0;           // datagrams or frames that did not (size, magic, CRC, COBS, ...)
  std::uint64_t gaps = 0;          // sequence numbers skipped (packets lost on the way),
                                   // counted from 0 (the engine numbers its packets from 0)
  std::uint64_t out_of_order = 0;  // packets whose sequence was below the one expected
};

class LoopbackReceiver {
 public:
  // Binds the socket or opens the pty pair (raw); throws std::runtime_error naming what failed.
  explicit LoopbackReceiver(ReceiverLink link = ReceiverLink::kUdp);
  ~LoopbackReceiver();  // stops
  LoopbackReceiver(const LoopbackReceiver&) = delete;
  LoopbackReceiver& operator=(const LoopbackReceiver&) = delete;

  // The sink to give the engine, as kata run's --sink: udp:127.0.0.1:PORT or serial:/dev/pts/N.
  const std::string& sink_spec() const noexcept { return sink_spec_; }
  void start();  // the receiving thread
  // Reads what is still queued on the socket or the pty, then ends the thread.
  void stop();
  // After stop() (the decoder's counters belong to the receiving thread until then).
  ReceiverCounts counts() const noexcept;

 private:
  void run() noexcept;
  void read_ready() noexcept;  // everything readable now, without waiting
  void take(const PosePacket& packet) noexcept;

  ReceiverLink link_;
  int fd_ = -1;         // the socket, or the pty's master
  int pty_slave_ = -1;  // held open so that the master never reads a hang-up while kata has the slave closed
  std::string sink_spec_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  // Receiving thread only until stop().
  PoseStreamDecoder decoder_;
  bool seen_any_ = false;
  std::uint32_t first_sequence_ = 0;  // packets before it were lost too
};

}  // namespace kata::cli
