#pragma once
// Port: where pose packets go (the external display over UDP or serial, or a test).
// Written from one thread: the output thread, or control itself for a sink that never
// blocks (ControlLoopOptions::send_on_control). A failing link is counted, never thrown; the
// sink tries to recover (reopen) on its own schedule without blocking the caller long.
#include <cstdint>
#include <span>

namespace kata {

struct SinkCounters {
  std::uint64_t packets = 0;      // packets written whole
  std::uint64_t failures = 0;     // packets lost to a link error
  std::uint64_t reopens = 0;      // successful reopenings after a failure
  std::uint64_t queue_drops = 0;  // packets lost to a full queue before the link (QueuedSink)
};

class PoseSink {
 public:
  virtual ~PoseSink() = default;
  // One encoded pose packet (docs/protocol.md, 48 bytes). True when written whole.
  // No allocation after open.
  virtual bool send(std::span<const std::uint8_t> packet) noexcept = 0;
  virtual SinkCounters counters() const noexcept = 0;
  // True when send() returns at once whatever the link does (a datagram sent with
  // MSG_DONTWAIT, a write to a line opened O_NONBLOCK: it goes or fails, counted): the
  // control thread may then call it itself, right after the step, with no hand-off.
  virtual bool never_blocks() const noexcept { return false; }
  // The next send() carries the pose of a frame whose step ended at step_end_ns (the
  // loop's clock; -1: not a fresh frame's, nothing to time). A sink that times its own
  // writes (SinkFanout per sink, QueuedSink on its writer) measures step end -> written
  // from it; the rest ignore it. Applies to that one send only.
  virtual void mark_step_end(std::int64_t step_end_ns) noexcept { (void)step_end_ns; }
};

}  // namespace kata
