#pragma once
// The real kata::Clocks, the one place that reads the system's clocks:
//  - MonotonicClock: CLOCK_MONOTONIC, the engine's time, sleeping to absolute deadlines
//    with clock_nanosleep(TIMER_ABSTIME), so a late wake-up never pushes later
//    deadlines back.
//  - WallClock: CLOCK_REALTIME, for what must agree across machines and restarts (the
//    control datagrams' counter); it may jump, so nothing is timed by it.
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

class WallClock final : public Clock {
 public:
  std::int64_t now_ns() noexcept override;                       // ns since the Unix epoch
  void sleep_until(std::int64_t deadline_ns) noexcept override;  // as MonotonicClock's, on CLOCK_REALTIME
};

}  // namespace kata
