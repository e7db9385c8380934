#pragma once
// The service manager's notification protocol (sd_notify, libsystemd): READY=1 once the
// engine runs, WATCHDOG=1 keep-alives, STATUS= lines, STOPPING=1 at the end. Under a
// unit with Type=notify systemd sets NOTIFY_SOCKET (and WATCHDOG_USEC with WatchdogSec=);
// without NOTIFY_SOCKET every call is a no-op, so `kata run` in a terminal is unchanged.
//
// Threads: every method may be called from any thread (each notification is one
// datagram on a fresh socket inside libsystemd). Not for the frame path: a call makes
// system calls; the control loop never calls it (cmd_run's supervising main thread and
// housekeeping do). Failures of the manager's socket are counted, never thrown.
#include <atomic>
#include <cstdint>

namespace kata {

class ServiceNotifier {
 public:
  // Reads the environment once (NOTIFY_SOCKET, WATCHDOG_USEC/WATCHDOG_PID through
  // sd_watchdog_enabled). The environment is left as it is, so children would inherit
  // it; kata starts none.
  ServiceNotifier() noexcept;

  // True when a service manager listens (NOTIFY_SOCKET set).
  bool enabled() const noexcept { return enabled_; }
  // The manager's watchdog timeout (WatchdogSec), 0 when no watchdog is asked for.
  std::int64_t watchdog_timeout_ns() const noexcept { return watchdog_ns_; }

  void ready(const char* status) noexcept;     // READY=1 and STATUS=
  void watchdog() noexcept;                    // WATCHDOG=1
  void status(const char* line) noexcept;      // STATUS=<line>
  void stopping(const char* status) noexcept;  // STOPPING=1 and STATUS=

  // Notifications the manager's socket refused (sd_notify < 0).
  std::uint64_t failures() const noexcept { return failures_.load(std::memory_order_relaxed); }

 private:
  void send(const char* first, const char* status) noexcept;

  bool enabled_ = false;
  std::int64_t watchdog_ns_ = 0;
  std::atomic<std::uint64_t> failures_{0};
};

}  // namespace kata

namespace kata {

// One line to the systemd journal at priority info (sd_journal_print), with kata's
// SYSLOG_IDENTIFIER; without a journal (no /run/systemd/journal/socket) the line is
// lost and false returned. Any thread; not for the frame path.
bool journal_info(const char* line) noexcept;

}  // namespace kata
