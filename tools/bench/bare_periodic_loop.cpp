#include "tools/bench/bare_periodic_loop.hpp"

namespace kata {

BarePeriodicLoop::BarePeriodicLoop(Clock& clock, double rate_hz, std::size_t latency_bins_us, std::size_t kept_samples)
    : clock_(clock), lateness_(latency_bins_us, kept_samples), timer_(clock, period_ns_for_rate(rate_hz), lateness_) {}

std::uint64_t BarePeriodicLoop::run_until(std::int64_t end_ns) noexcept {
  timer_.restart(clock_.now_ns() + timer_.schedule().period_ns());
  std::uint64_t served = 0;
  while (timer_.schedule().deadline_ns() < end_ns) {
    const PeriodWake wake = timer_.wait_next();
    ++served;
    periods_.store(periods_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    if (wake.skipped != 0) {
      missed_periods_.store(missed_periods_.load(std::memory_order_relaxed) + wake.skipped, std::memory_order_relaxed);
    }
  }
  return served;
}

}  // namespace kata
