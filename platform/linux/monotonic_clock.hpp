#pragma once
// The real kata::Clock: CLOCK_MONOTONIC, and sleeping to absolute deadlines with
// clock_nanosleep(TIMER_ABSTIME), so a late wake-up never pushes later deadlines back.
// Stateless: one instance may be shared by every thread.
#include <cstdint>

#include "engine/ports/clock.hpp"

namespace kata {

class MonotonicClock final : public Clock {
 public:
  std::int64_t now_ns() noexcept override;
  // Retries when a signal handler interrupts the sleep (EINTR), so it never returns
  // before the deadline; returns at once for a deadline in the past.
  void sleep_until(std::int64_t deadline_ns) noexcept override;
};

}  // namespace kata
