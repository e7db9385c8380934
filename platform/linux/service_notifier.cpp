#include "platform/linux/service_notifier.hpp"

#include <cstddef>
#include <cstdio>
#include <cstdlib>

#include <syslog.h>
#include <systemd/sd-daemon.h>
#include <systemd/sd-journal.h>

namespace kata {

ServiceNotifier::ServiceNotifier() noexcept {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  enabled_ = socket != nullptr && socket[0] != '\0';
  std::uint64_t usec = 0;
  // > 0: a watchdog is asked of this process (WATCHDOG_PID, when set, names it).
  if (enabled_ && sd_watchdog_enabled(0, &usec) > 0) watchdog_ns_ = static_cast<std::int64_t>(usec) * 1000;
}

void ServiceNotifier::send(const char* first, const char* status) noexcept {
  if (!enabled_) return;
  // One datagram carrying both assignments. A status is cut at 400 bytes (systemctl
  // shows one line) and loses its newlines, which would start another assignment.
  char line[401] = {};
  if (status != nullptr) {
    std::size_t i = 0;
    for (; i + 1 < sizeof line && status[i] != '\0'; ++i) line[i] = status[i] == '\n' ? ' ' : status[i];
    line[i] = '\0';
  }
  char message[512];
  if (status == nullptr) {
    std::snprintf(message, sizeof message, "%s", first);
  } else if (first[0] == '\0') {
    std::snprintf(message, sizeof message, "STATUS=%s", line);
  } else {
    std::snprintf(message, sizeof message, "%s\nSTATUS=%s", first, line);
  }
  if (sd_notify(0, message) < 0) failures_.fetch_add(1, std::memory_order_relaxed);
}

void ServiceNotifier::ready(const char* status) noexcept { send("READY=1", status); }
void ServiceNotifier::watchdog() noexcept { send("WATCHDOG=1", nullptr); }
void ServiceNotifier::status(const char* line) noexcept { send("", line); }
void ServiceNotifier::stopping(const char* status) noexcept { send("STOPPING=1", status); }

}  // namespace kata

namespace kata {

bool journal_info(const char* line) noexcept {
  return sd_journal_send("MESSAGE=%s", line, "PRIORITY=%i", LOG_INFO, "SYSLOG_IDENTIFIER=kata", nullptr) >= 0;
}

}  // namespace kata
