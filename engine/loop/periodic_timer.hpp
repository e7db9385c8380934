#pragma once
// The periodic loop's timing (cyclictest's scheme): sleep to absolute deadlines,
// next = deadline + period; when a wake-up comes a period or more late, the deadlines
// that have passed are skipped and counted instead of being served back to back
// (no burst of catch-up periods). Wake-up minus deadline goes into a preallocated
// LatencyHistogram.
//
// DeadlineSchedule is the arithmetic alone (no clock); PeriodicTimer drives it with the
// injected Clock port, so a simulated clock runs the same code deterministically in a
// test, and platform/linux's MonotonicClock makes it clock_nanosleep(TIMER_ABSTIME).
// Neither allocates after construction; both are used from one thread.
#include <cstdint>

#include "engine/loop/latency_histogram.hpp"
#include "engine/ports/clock.hpp"

namespace kata {

// The fastest a kata loop runs: a period of 100 us.
inline constexpr double kMaxLoopRateHz = 10000.0;

// The period of a loop running rate_hz times a second, rounded to the nanosecond.
// Throws std::invalid_argument unless rate_hz is in (0, kMaxLoopRateHz].
std::int64_t period_ns_for_rate(double rate_hz);

// What one wake-up of the loop served.
struct PeriodWake {
  std::int64_t deadline_ns = 0;  // the deadline this period belongs to
  std::int64_t wake_ns = 0;      // when the loop actually woke
  std::int64_t lateness_ns = 0;  // wake_ns - deadline_ns (negative only for a broken clock)
  std::uint64_t skipped = 0;     // deadlines that passed during this wake-up's lateness
};

class DeadlineSchedule {
 public:
  // period_ns > 0 (throws std::invalid_argument otherwise).
  DeadlineSchedule(std::int64_t first_deadline_ns, std::int64_t period_ns);

  std::int64_t deadline_ns() const noexcept { return deadline_ns_; }
  std::int64_t period_ns() const noexcept { return period_ns_; }

  // The loop woke at wake_ns for deadline_ns(). Serves that deadline and moves on to the
  // first deadline strictly after wake_ns, counting the ones in between as missed.
  // Invariant: periods() + missed_periods() = deadlines elapsed since the first.
  PeriodWake on_wake(std::int64_t wake_ns) noexcept;

  std::uint64_t periods() const noexcept { return periods_; }                // deadlines served
  std::uint64_t missed_periods() const noexcept { return missed_periods_; }  // deadlines skipped

 private:
  std::int64_t deadline_ns_;
  std::int64_t period_ns_;
  std::uint64_t periods_ = 0;
  std::uint64_t missed_periods_ = 0;
};

class PeriodicTimer {
 public:
  // clock and histogram must outlive the timer. The first deadline is one period after
  // the clock's time at construction, or whatever restart() says.
  PeriodicTimer(Clock& clock, std::int64_t period_ns, LatencyHistogram& latency);

  // Starts the schedule afresh: first deadline at first_deadline_ns, counters
  // from zero (the histogram is the caller's to reset).
  void restart(std::int64_t first_deadline_ns) noexcept;

  // Sleeps until the next deadline, records the wake-up latency and advances.
  PeriodWake wait_next() noexcept;

  const DeadlineSchedule& schedule() const noexcept { return schedule_; }

 private:
  Clock& clock_;
  LatencyHistogram& latency_;
  DeadlineSchedule schedule_;
};

}  // namespace kata
