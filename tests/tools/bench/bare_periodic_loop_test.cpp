// The bare periodic loop kata bench compares the control loop with: deadlines on the
// simulated clock, so every figure is exact.
#include "tools/bench/bare_periodic_loop.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>

#include "hal/sim/simulated_clock.hpp"

namespace kata {
namespace {

constexpr std::int64_t kPeriodNs = 33'333'333;  // 30 Hz, as the loop rounds it

TEST(BarePeriodicLoop, SleepsToEachDeadlineOfTheWindowAndRecordsItsLateness) {
  SimulatedClock clock(1'000'000'000);
  BarePeriodicLoop bare(clock, 30.0, 1000);
  EXPECT_THROW(BarePeriodicLoop(clock, 0.0, 1000), std::invalid_argument);
  const std::int64_t start = clock.now_ns();
  EXPECT_EQ(bare.run_until(start + 10 * kPeriodNs + 1), 10u);
  EXPECT_EQ(clock.now_ns(), start + 10 * kPeriodNs);  // woke exactly at the last deadline
  EXPECT_EQ(bare.lateness().count(), 10u);
  EXPECT_EQ(bare.lateness().max_ns(), 0);
  // One wake-up 1.5 periods late: its lateness is recorded and the passed deadline skipped.
  clock.oversleep_next(kPeriodNs * 3 / 2);
  EXPECT_EQ(bare.run_until(clock.now_ns() + 10 * kPeriodNs + 1), 9u);
  EXPECT_EQ(bare.missed_periods(), 1u);
  EXPECT_EQ(bare.periods(), 19u);
  EXPECT_EQ(bare.lateness().max_ns(), kPeriodNs * 3 / 2);
}

}  // namespace
}  // namespace kata
