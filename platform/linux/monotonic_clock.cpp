#include "platform/linux/monotonic_clock.hpp"

#include <cerrno>
#include <ctime>

namespace kata {

namespace {

constexpr std::int64_t kNsPerSecond = 1'000'000'000;

std::int64_t read_clock(clockid_t id) noexcept {
  timespec now{};
  // Neither clock can fail with a valid pointer; there is nothing to report.
  clock_gettime(id, &now);
  return static_cast<std::int64_t>(now.tv_sec) * kNsPerSecond + now.tv_nsec;
}

void sleep_until_on(clockid_t id, std::int64_t deadline_ns) noexcept {
  if (deadline_ns < 0) return;
  timespec deadline{};
  deadline.tv_sec = static_cast<time_t>(deadline_ns / kNsPerSecond);
  deadline.tv_nsec = static_cast<long>(deadline_ns % kNsPerSecond);
  // clock_nanosleep returns the error number (it does not set errno). With an absolute
  // deadline a retry after EINTR simply sleeps the remainder.
  int rc = 0;
  do {
    rc = clock_nanosleep(id, TIMER_ABSTIME, &deadline, nullptr);
  } while (rc == EINTR);
}

}  // namespace

std::int64_t MonotonicClock::now_ns() noexcept { return read_clock(CLOCK_MONOTONIC); }
void MonotonicClock::sleep_until(std::int64_t deadline_ns) noexcept { sleep_until_on(CLOCK_MONOTONIC, deadline_ns); }

std::int64_t WallClock::now_ns() noexcept { return read_clock(CLOCK_REALTIME); }
void WallClock::sleep_until(std::int64_t deadline_ns) noexcept { sleep_until_on(CLOCK_REALTIME, deadline_ns); }

}  // namespace kata
