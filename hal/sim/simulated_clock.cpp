#include "hal/sim/simulated_clock.hpp"

namespace kata {

void SimulatedClock::sleep_until(std::int64_t deadline_ns) noexcept {
  std::int64_t wake = now_ns_.load(std::memory_order_relaxed);
  if (deadline_ns > wake) wake = deadline_ns;
  wake += oversleep_ns_.exchange(0, std::memory_order_relaxed);
  now_ns_.store(wake, std::memory_order_release);
  sleeps_.fetch_add(1, std::memory_order_relaxed);
}

void SimulatedClock::advance(std::int64_t delta_ns) noexcept {
  if (delta_ns <= 0) return;
  now_ns_.fetch_add(delta_ns, std::memory_order_acq_rel);
}

}  // namespace kata
