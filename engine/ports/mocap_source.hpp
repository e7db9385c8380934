#pragma once
// Port: a source of live marker frames (ReActor over USB, UDP datagrams, a replayed
// file, a simulation). Opened before the loop starts; read from the acquisition thread
// only. Bad input is counted, never thrown: the source goes on with the next frame.
#include <cstdint>

#include "engine/core/frame.hpp"

namespace kata {

enum class SourceStatus {
  kFrame,    // `out` holds a new frame
  kTimeout,  // nothing arrived within the timeout (keep calling)
  kEnd,      // the source is exhausted (a replay that does not loop); stop reading
};

// Counters a source keeps for the stats line; monotonically increasing.
struct SourceCounters {
  std::uint64_t frames = 0;       // frames delivered
  std::uint64_t bad_input = 0;    // packets/bytes rejected (sync, length, CRC, magic, count)
  std::uint64_t disconnects = 0;  // device lost (a reconnect follows when possible)
};

class MocapSource {
 public:
  virtual ~MocapSource() = default;
  // The labels of the markers a frame carries, in frame order; fixed once open.
  virtual const MarkerLayout& layout() const noexcept = 0;
  // Waits at most timeout_ns for the next frame. A delivered frame carries the capture
  // time (the engine's monotonic ns at arrival) and the source's sequence number.
  // No allocation after open.
  virtual SourceStatus next_frame(Frame& out, std::int64_t timeout_ns) noexcept = 0;
  virtual SourceCounters counters() const noexcept = 0;
  // The frames per second the source delivers when it knows (a file's, a capture
  // server's); 0 when it does not (a datagram stream). For recording what it delivers.
  virtual double rate_hz() const noexcept { return 0.0; }
  // What the source is waiting for while its device or server is absent ("the ReActor
  // 1209:0001": not yet plugged in, or unplugged), or nullptr while it has it (or has
  // nothing to wait for). Any thread; the text lives as long as the source. kata run's
  // status line says "source waiting for ..." with it.
  virtual const char* waiting_for() const noexcept { return nullptr; }
};

}  // namespace kata
