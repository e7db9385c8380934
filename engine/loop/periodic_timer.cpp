#include "engine/loop/periodic_timer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace kata {

std::int64_t period_ns_for_rate(double rate_hz) {
  if (!(rate_hz > 0.0) || !(rate_hz <= kMaxLoopRateHz)) {
    throw std::invalid_argument("loop rate must be in (0, " + std::to_string(static_cast<int>(kMaxLoopRateHz)) +
                                "] Hz, not " + std::to_string(rate_hz));
  }
  return static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
}

DeadlineSchedule::DeadlineSchedule(std::int64_t first_deadline_ns, std::int64_t period_ns)
    : deadline_ns_(first_deadline_ns), period_ns_(period_ns) {
  if (period_ns <= 0) throw std::invalid_argument("DeadlineSchedule: the period must be positive");
}

PeriodWake DeadlineSchedule::on_wake(std::int64_t wake_ns) noexcept {
  PeriodWake wake;
  wake.deadline_ns = deadline_ns_;
  wake.wake_ns = wake_ns;
  wake.lateness_ns = wake_ns - deadline_ns_;
  // Whole periods of lateness are deadlines that have already gone by: skip them (a
  // loop that served them now would burst, sending stale work back to back).
  wake.skipped = wake.lateness_ns > 0 ? static_cast<std::uint64_t>(wake.lateness_ns / period_ns_) : 0;
  deadline_ns_ += period_ns_ * static_cast<std::int64_t>(wake.skipped + 1);
  ++periods_;
  missed_periods_ += wake.skipped;
  return wake;
}

PeriodicTimer::PeriodicTimer(Clock& clock, std::int64_t period_ns, LatencyHistogram& latency)
    : clock_(clock), latency_(latency), schedule_(clock.now_ns() + period_ns, period_ns) {}

void PeriodicTimer::restart(std::int64_t first_deadline_ns) noexcept {
  schedule_ = DeadlineSchedule(first_deadline_ns, schedule_.period_ns());
}

PeriodWake PeriodicTimer::wait_next() noexcept {
  clock_.sleep_until(schedule_.deadline_ns());
  const PeriodWake wake = schedule_.on_wake(clock_.now_ns());
  latency_.record(wake.lateness_ns);
  return wake;
}

}  // namespace kata
