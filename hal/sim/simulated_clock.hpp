#pragma once
// A kata::Clock whose time moves only when told: advance() by the test, or
// sleep_until(), which jumps straight to the deadline (plus any scripted oversleep, to
// play a scheduling spike). The real loop code then runs deterministically, period by
// period, at any speed (style lesson 2: simulation owns time).
// Threads: one thread drives time (sleep_until/advance); any thread may read now_ns().
#include <atomic>
#include <cstdint>

#include "engine/ports/clock.hpp"

namespace kata {

class SimulatedClock final : public Clock {
 public:
  explicit SimulatedClock(std::int64_t start_ns = 0) noexcept : now_ns_(start_ns) {}

  std::int64_t now_ns() noexcept override { return now_ns_.load(std::memory_order_acquire); }
  // Jumps to deadline_ns when it is ahead (a past deadline leaves time alone), then adds
  // the oversleep scripted by oversleep_next(), if any.
  void sleep_until(std::int64_t deadline_ns) noexcept override;

  // Moves time forward by delta_ns (>= 0; a negative delta is ignored: time is monotonic).
  void advance(std::int64_t delta_ns) noexcept;
  // The next sleep_until() wakes late by late_ns (one-shot).
  void oversleep_next(std::int64_t late_ns) noexcept { oversleep_ns_.store(late_ns, std::memory_order_relaxed); }

  std::uint64_t sleeps() const noexcept { return sleeps_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::int64_t> now_ns_;
  std::atomic<std::int64_t> oversleep_ns_{0};
  std::atomic<std::uint64_t> sleeps_{0};
};

}  // namespace kata
