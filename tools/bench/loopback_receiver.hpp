#pragma once
// The far end of `kata bench`'s UDP sink: a socket on 127.0.0.1 (a port the system
// picks) and a thread that decodes every datagram with the project's pose-stream
// decoder (CRC checked, sequence gaps and reordering counted, as a display counts them).
//
// Its thread runs on the normal scheduler and never allocates once started (a fixed
// receive buffer, the decoder's fixed counters), so the bench's allocation count covers it.
#include <atomic>
#include <cstdint>
#include <thread>

#include "engine/protocol/pose_stream.hpp"

namespace kata::cli {

struct ReceiverCounts {
  std::uint64_t packets = 0;       // datagrams that decoded as pose packets
  std::uint64_t bad = 0;           // datagrams that did not (size, magic, CRC, ...)
  std::uint64_t gaps = 0;          // sequence numbers skipped (packets lost on the way),
                                   // counted from 0 (the engine numbers its packets from 0)
  std::uint64_t out_of_order = 0;  // packets whose sequence was below the one expected
};

class LoopbackReceiver {
 public:
  // Binds; throws std::runtime_error naming what failed.
  LoopbackReceiver();
  ~LoopbackReceiver();  // stops
  LoopbackReceiver(const LoopbackReceiver&) = delete;
  LoopbackReceiver& operator=(const LoopbackReceiver&) = delete;

  std::uint16_t port() const noexcept { return port_; }
  void start();  // the receiving thread
  // Reads what is still queued on the socket, then ends the thread.
  void stop();
  // After stop() (the decoder's counters belong to the receiving thread until then).
  ReceiverCounts counts() const noexcept;

 private:
  void run() noexcept;
  void take(const std::uint8_t* data, std::size_t size) noexcept;

  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  // Receiving thread only until stop().
  PoseStreamDecoder decoder_;
  bool seen_any_ = false;
  std::uint32_t first_sequence_ = 0;  // packets before it were lost too
};

}  // namespace kata::cli
