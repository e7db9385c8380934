#include "platform/linux/monotonic_clock.hpp"

#include <cerrno>
#include <ctime>

namespace kata {

namespace {
constexpr std::int64_t kNsPerSecond = 1'000'000'000;
}

std::int64_t MonotonicClock::now_ns() noexcept {
  timespec now{};
  // CLOCK_MONOTONIC cannot fail with a valid pointer; there is nothing to report.
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * kNsPerSecond + now.tv_nsec;
}

void MonotonicClock::sleep_until(std::int64_t deadline_ns) noexcept {
  if (deadline_ns < 0) return;
  timespec deadline{};
  deadline.tv_sec = static_cast<time_t>(deadline_ns / kNsPerSecond);
  deadline.tv_nsec = static_cast<long>(deadline_ns % kNsPerSecond);
  // clock_nanosleep returns the error number (it does not set errno). With an absolute
  // deadline a retry after EINTR simply sleeps the remainder.
  int rc = 0;
  do {
    rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr);
  } while (rc == EINTR);
}

}  // namespace kata
