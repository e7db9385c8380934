#pragma once
// kata run's one-line health report (docs/service.md, "The status line"): every
// --stats seconds housekeeping formats the loop's stats line (format_stats_line, the
// one stats mechanism) and hands it here; this adds the mode and the device state in
// front and sends the whole line to the --status destination (stderr, the journal or
// a UDP datagram) and, under systemd, as the unit's STATUS=.
//
//   status: mode run | source receiving | sink ok | stats: frames in 300 stepped ...
//   status: mode play (visitor tables) | source receiving | sink ok | control accepted 1 rejected 0 | stats: ...
//
// mode     what the engine is doing: "run" (the plain frame step) until a mode source
//          is set (kata run --kiosk: attract, calibrate (PHASE motion N), play (OUTCOME)).
// extra    only when an extra source is set: kata run's control port counts.
// source   "waiting for the ReActor 1209:0001" while the source says its device or
//          server is absent (MocapSource::waiting_for: not yet plugged in at start, or
//          unplugged), else "receiving" when frames arrived since the last line,
//          "silent" otherwise (a quiet sender, a replay that ended).
// sink     "ok", or "failing" when packets were lost to the link since the last line;
//          with a sink source set (kata run with several sinks), what it says instead:
//          "failing (osc:HOST:PORT)" names the sinks that lost packets.
// Threads: report() is housekeeping's (one thread); set_mode_source/set_extra_source before start.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "engine/loop/control_loop.hpp"
#include "platform/linux/service_notifier.hpp"

namespace kata::net {
class UdpStatusSender;
}

namespace kata::cli {

// "stderr" | "journal" | "udp:HOST:PORT"; throws std::invalid_argument naming the spec.
struct StatusDestination {
  enum class Kind { kStderr, kJournal, kUdp } kind = Kind::kStderr;
  std::string host;  // udp only
  std::uint16_t port = 0;
};
StatusDestination parse_status_destination(const std::string& spec);

// The name of the current mode; called on the housekeeping thread only, must read what
// it reports thread-safely and return a string that stays valid until its next call
// (a static one, or a buffer the source owns).
using ModeSource = std::function<const char*()>;

class StatusReporter {
 public:
  // bind_address: the UDP destination's local address ("" = loopback). Opens the UDP
  // socket now (throws as UdpStatusSender does).
  // `source` (may be null) is asked what it waits for (MocapSource::waiting_for).
  StatusReporter(const StatusDestination& destination, const std::string& bind_address, ControlLoop& loop,
                 ServiceNotifier& notifier, const MocapSource* source = nullptr);
  ~StatusReporter();
  StatusReporter(const StatusReporter&) = delete;
  StatusReporter& operator=(const StatusReporter&) = delete;

  void set_mode_source(ModeSource mode) { mode_ = std::move(mode); }
  // The sink field's text (same contract as the mode source); by default from the loop's counts.
  void set_sink_source(ModeSource sink) { sink_ = std::move(sink); }
  // A field after sink's (same contract as the mode source); none by default.
  void set_extra_source(ModeSource extra) { extra_ = std::move(extra); }

  // The whole line for one stats line (no newline); updates the deltas "receiving"
  // and "failing" are judged by.
  std::size_t compose(const char* stats_line, char* out, std::size_t size) noexcept;
  // compose + send to the destination + STATUS= to the service manager.
  void report(const char* stats_line) noexcept;

  // housekeeping's StatsLineFn is a plain function: this one forwards to the reporter
  // made active (one per process; nullptr: none).
  static void activate(StatusReporter* reporter) noexcept;
  static void emit_to_active(const char* stats_line) noexcept;

  const char* local_address() const noexcept;  // UDP only, else ""

 private:
  StatusDestination destination_;
  ControlLoop& loop_;
  ServiceNotifier& notifier_;
  const MocapSource* source_;
  char source_text_[96] = {};
  std::unique_ptr<net::UdpStatusSender> udp_;
  ModeSource mode_;
  ModeSource extra_;
  ModeSource sink_;
  std::uint64_t last_frames_in_ = 0;
  std::uint64_t last_sink_failures_ = 0;
};

}  // namespace kata::cli
