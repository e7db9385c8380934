// The watchdog's health rule (engine/loop/loop_health.hpp) over stats snapshots as the
// control loop's counters would move: steady periods, a short burst of missed
// deadlines, a stall, sustained overload, the end of the run, an unpaced run.
#include "engine/loop/loop_health.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace kata {
namespace {

constexpr std::int64_t kSecond = 1'000'000'000;

LoopStats with(std::uint64_t periods, std::uint64_t missed) {
  LoopStats s;
  s.periods = periods;
  s.missed_periods = missed;
  return s;
}

TEST(LoopHealth, SteadyPeriodsAreHealthy) {
  LoopHealth health(30.0);
  health.start(with(10, 0), 0);
  const LoopHealthVerdict v = health.evaluate(with(40, 0), false, kSecond);
  EXPECT_TRUE(v.healthy);
  EXPECT_EQ(v.periods_served, 30u);
  EXPECT_EQ(v.periods_expected, 30u);
  EXPECT_STREQ(v.reason, "");
}

TEST(LoopHealth, AFewMissedPeriodsAreNotSustained) {
  // A late wake-up skips a deadline or two; even ten of 30 in one window are tolerated.
  LoopHealth health(30.0);
  health.start(with(0, 0), 0);
  const LoopHealthVerdict v = health.evaluate(with(20, 10), false, kSecond);
  EXPECT_TRUE(v.healthy);
  EXPECT_EQ(v.periods_missed, 10u);
}

TEST(LoopHealth, SustainedMissedPeriodsAreUnhealthy) {
  LoopHealth health(30.0);
  health.start(with(0, 0), 0);
  const LoopHealthVerdict v = health.evaluate(with(14, 16), false, kSecond);  // 14 < 30 / 2
  EXPECT_FALSE(v.healthy);
  EXPECT_STREQ(v.reason, "sustained missed periods");
  // The next window starts where this one ended: recovered, healthy again.
  EXPECT_TRUE(health.evaluate(with(44, 16), false, 2 * kSecond).healthy);
}

TEST(LoopHealth, AStallIsUnhealthyWhateverTheRate) {
  LoopHealth paced(30.0);
  paced.start(with(100, 0), 0);
  const LoopHealthVerdict v = paced.evaluate(with(100, 0), false, kSecond / 2);
  EXPECT_FALSE(v.healthy);
  EXPECT_STREQ(v.reason, "control periods stalled");

  LoopHealth unpaced(0.0);
  unpaced.start(with(100, 0), 0);
  EXPECT_FALSE(unpaced.evaluate(with(100, 0), false, kSecond).healthy);
  EXPECT_TRUE(unpaced.evaluate(with(101, 0), false, 2 * kSecond).healthy);  // no deadlines: one period is enough
}

TEST(LoopHealth, TheEndOfTheRunIsNotHealthy) {
  LoopHealth health(30.0);
  health.start(with(0, 0), 0);
  const LoopHealthVerdict v = health.evaluate(with(30, 0), true, kSecond);
  EXPECT_FALSE(v.healthy);
  EXPECT_STREQ(v.reason, "the run has ended");
}

TEST(LoopHealth, AFrozenProcessIsUnhealthyOnItsFirstWindowBack) {
  // The process stopped for 2 s (SIGSTOP, a VM freeze) after 5 periods of its window:
  // the window that spans the freeze served 5 of 75 expected.
  LoopHealth health(30.0);
  health.start(with(0, 0), 0);
  const LoopHealthVerdict v = health.evaluate(with(5, 0), false, 2 * kSecond + kSecond / 2);
  EXPECT_FALSE(v.healthy);
  EXPECT_EQ(v.periods_expected, 75u);
}

TEST(LoopHealth, FormatsBothVerdicts) {
  LoopHealth health(30.0);
  health.start(with(0, 0), 0);
  char text[160];
  format_health(health.evaluate(with(30, 0), false, kSecond), text, sizeof text);
  EXPECT_STREQ(text, "healthy: 30 periods of 30 expected in 1.00 s");
  format_health(health.evaluate(with(31, 5), false, 2 * kSecond), text, sizeof text);
  EXPECT_STREQ(text, "unhealthy (sustained missed periods): 1 periods of 30 expected, 5 missed in 1.00 s");
  char tiny[8];
  format_health(health.evaluate(with(31, 5), false, 3 * kSecond), tiny, sizeof tiny);
  EXPECT_EQ(std::strlen(tiny), 7u);
}

}  // namespace
}  // namespace kata
