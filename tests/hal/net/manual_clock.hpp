#pragma once
// A Clock the test sets by hand (engine/ports/clock.hpp): capture times and reopen
// schedules become exact. sleep_until jumps to the deadline. Any thread. With a tick,
// every reading also moves it on by that much, so that a deadline is a count of
// readings (a loop's timeout then does not depend on how fast this machine runs it).
#include <atomic>
#include <cstdint>

#include "engine/ports/clock.hpp"

namespace kata::test {

class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::int64_t start_ns = 1'000'000'000, std::int64_t tick_per_reading_ns = 0)
      : now_(start_ns), tick_(tick_per_reading_ns) {}
  std::int64_t now_ns() noexcept override { return now_.fetch_add(tick_); }
  void sleep_until(std::int64_t deadline_ns) noexcept override {
    if (deadline_ns > now_.load()) now_.store(deadline_ns);
  }
  void set(std::int64_t ns) { now_.store(ns); }
  void advance(std::int64_t ns) { now_.fetch_add(ns); }

 private:
  std::atomic<std::int64_t> now_;
  const std::int64_t tick_;
};

}  // namespace kata::test
