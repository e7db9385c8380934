#pragma once
// PoseSink over a serial device (docs/protocol.md): termios raw mode (cfmakeraw, no flow
// control, modem lines ignored), a configurable baud rate, each packet COBS-encoded and
// ended by 0x00, written non-blocking from the output thread.
// Faults are counted and logged once per kind:
//  - the output buffer is full (EAGAIN): the packet is dropped;
//  - a write went out partly: the packet is lost and the next frame starts with an
//    extra 0x00, so the receiver discards the torn frame and stays in sync;
//  - the device vanished (EIO, ENXIO, ENODEV, EBADF, EPIPE: unplugged, hung up): the
//    sink stops writing to it and tries to reopen it at most every reopen_interval_ns
//    (of the injected clock).
// send() runs on the control thread (the sink never blocks, so the loop sends from
// there), and open(), termios set-up and close() of a tty are system calls that can
// wait: a USB adapter's driver talks to the device in them, and close() may drain the
// output. So the sink's own reopener thread (normal scheduler, asleep on a futex while
// nothing is wanted) makes them. send() only decides when an attempt is due (by the
// injected clock), hands it over through one atomic slot with a futex wake, and picks
// up the result at a later call; it never waits for it.
// counters() and faults() may be read from any thread.
#include <pthread.h>

#include <array>
#include <atomic>
#include <bitset>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "engine/loop/counters.hpp"
#include "engine/ports/clock.hpp"
#include "engine/ports/pose_sink.hpp"
#include "engine/protocol/cobs.hpp"
#include "engine/protocol/link_log.hpp"
#include "hal/serial/serial_line.hpp"

namespace kata::serial {

struct SerialSinkOptions {
  std::string device;  // e.g. /dev/ttyUSB0, /dev/serial/by-id/...
  int baud = 115200;
  std::int64_t reopen_interval_ns = 500'000'000;
};

// Faults by kind, beyond SinkCounters; monotonically increasing.
struct SerialSinkFaults {
  std::uint64_t busy = 0;             // output buffer full: packet dropped
  std::uint64_t torn = 0;             // partial writes
  std::uint64_t vanished = 0;         // the device went away (each time)
  std::uint64_t reopen_failures = 0;  // reopen attempts that failed
  std::uint64_t other = 0;            // any other write error, or a packet too large to frame
};

class SerialPoseSink final : public PoseSink {
 public:
  // Largest packet send() frames (a pose packet is 48 bytes).
  static constexpr std::size_t kMaxPacketBytes = 254;

  // Opens and configures the device; throws std::invalid_argument (unsupported baud) or
  // std::runtime_error (cannot open, not a terminal, termios refused), naming the device.
  SerialPoseSink(SerialSinkOptions options, Clock& clock, LinkLogFn log = log_link_to_stderr);
  ~SerialPoseSink() override;
  SerialPoseSink(const SerialPoseSink&) = delete;
  SerialPoseSink& operator=(const SerialPoseSink&) = delete;

  bool send(std::span<const std::uint8_t> packet) noexcept override;
  bool never_blocks() const noexcept override { return true; }  // non-blocking send or write
  SinkCounters counters() const noexcept override;
  SerialSinkFaults faults() const noexcept;
  // True while the device is open (false between a vanish and a successful reopen).
  bool connected() const noexcept { return connected_.load(std::memory_order_relaxed); }
  // True while the reopener thread is making an attempt (or closing a vanished device);
  // its result waits for the next send().
  bool reopen_in_flight() const noexcept { return slot_.load(std::memory_order_acquire) == kRequested; }

 private:
  enum class Fault : std::uint8_t { kBusy, kTorn, kVanished, kReopenFailed, kReopened, kOther, kTooLarge };
  // The hand-over slot between send() and the reopener thread: send() moves it from
  // kIdle to kRequested, the reopener from kRequested to kDone, send() from kDone back
  // to kIdle; the destructor sets kStop. The request and result fields below belong to
  // whoever the slot says holds it, and the release/acquire on the slot hands them over.
  static constexpr std::uint32_t kIdle = 0, kRequested = 1, kDone = 2, kStop = 3;

  // Opens and configures; on failure returns a line with fd -1. No exceptions.
  OpenedLine open_device() const noexcept;
  void lose_device(int error) noexcept;
  // While the device is gone: picks up a finished attempt, requests a due one.
  void reopen_when_due() noexcept;
  void run_reopener() noexcept;  // the reopener thread
  void note(Fault fault, int error) noexcept;

  SerialSinkOptions options_;
  Clock& clock_;
  LinkLogFn log_;
  int fd_ = -1;    // send()'s; -1 while the device is gone
  int error_ = 0;  // errno of the last failed open_device step
  const char* failed_step_ = "";
  std::int64_t next_reopen_ns_ = 0;
  // The request (send() writes it before kRequested) and the result (the reopener
  // writes it before kDone).
  int close_fd_ = -1;         // a vanished device's descriptor, to close first
  bool open_wanted_ = false;  // then try to open the device
  OpenedLine opened_;
  std::atomic<std::uint32_t> slot_{kIdle};
  bool resync_needed_ = false;
  // A leading resync delimiter + the encoding + the trailing delimiter.
  std::array<std::uint8_t, 1 + cobs_max_encoded_size(kMaxPacketBytes) + 1> frame_{};
  std::bitset<8> logged_;  // output thread only
  std::atomic<bool> connected_{false};
  CountsOf<SinkCounters> counts_;
  CountsOf<SerialSinkFaults> faults_;
  // Last: started once everything it reads exists. A pthread, for its small stack: the
  // run's mlockall would otherwise lock a default stack of 8 MiB for it.
  pthread_t reopener_{};
};

}  // namespace kata::serial
