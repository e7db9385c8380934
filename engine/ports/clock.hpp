#pragma once
// Port: the engine's monotonic time. The loop never reads the system clock directly,
// so a test drives it with simulated time (platform/ has the real one, hal/sim a
// simulated one).
#include <cstdint>

namespace kata {

class Clock {
 public:
  virtual ~Clock() = default;
  // Monotonic nanoseconds (CLOCK_MONOTONIC for the real clock). Any thread.
  virtual std::int64_t now_ns() noexcept = 0;
  // Sleeps until now_ns() >= deadline_ns (absolute; returns at once when past).
  virtual void sleep_until(std::int64_t deadline_ns) noexcept = 0;
};

}  // namespace kata
