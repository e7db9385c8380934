#include "engine/loop/periodic_timer.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "engine/loop/latency_histogram.hpp"

namespace kata {
namespace {

constexpr std::int64_t kPeriod = 33'333'333;  // 30 Hz

TEST(DeadlineSchedule, RejectsANonPositivePeriod) {
  EXPECT_THROW(DeadlineSchedule(0, 0), std::invalid_argument);
  EXPECT_THROW(DeadlineSchedule(0, -5), std::invalid_argument);
}

TEST(DeadlineSchedule, OnTimeWakeUpsAdvanceByOnePeriodFromTheDeadlineNotTheWakeUp) {
  DeadlineSchedule schedule(1000, kPeriod);
  const PeriodWake first = schedule.on_wake(1000 + 250'000);  // 250 us late
  EXPECT_EQ(first.deadline_ns, 1000);
  EXPECT_EQ(first.lateness_ns, 250'000);
  EXPECT_EQ(first.skipped, 0u);
  // Absolute deadlines: the lateness does not drift the schedule.
  EXPECT_EQ(schedule.deadline_ns(), 1000 + kPeriod);
  schedule.on_wake(1000 + kPeriod);
  EXPECT_EQ(schedule.deadline_ns(), 1000 + 2 * kPeriod);
  EXPECT_EQ(schedule.periods(), 2u);
  EXPECT_EQ(schedule.missed_periods(), 0u);
}

TEST(DeadlineSchedule, ALateWakeUpSkipsAndCountsTheMissedPeriodsInsteadOfBursting) {
  DeadlineSchedule schedule(0, kPeriod);
  // Woke 3.5 periods late: deadlines 1, 2, 3 have passed during the lateness.
  const PeriodWake wake = schedule.on_wake(3 * kPeriod + kPeriod / 2);
  EXPECT_EQ(wake.deadline_ns, 0);
  EXPECT_EQ(wake.skipped, 3u);
  // The next deadline is the first one still ahead, on the original grid.
  EXPECT_EQ(schedule.deadline_ns(), 4 * kPeriod);
  EXPECT_GT(schedule.deadline_ns(), wake.wake_ns);
  EXPECT_EQ(schedule.missed_periods(), 3u);
  EXPECT_EQ(schedule.periods(), 1u);
}

TEST(DeadlineSchedule, ExactlyOnePeriodLateSkipsThatDeadline) {
  DeadlineSchedule schedule(0, kPeriod);
  const PeriodWake wake = schedule.on_wake(kPeriod);
  EXPECT_EQ(wake.skipped, 1u);
  EXPECT_EQ(schedule.deadline_ns(), 2 * kPeriod);
}

TEST(DeadlineSchedule, AnEarlyWakeUpServesItsDeadlineOnce) {
  DeadlineSchedule schedule(kPeriod, kPeriod);
  const PeriodWake wake = schedule.on_wake(kPeriod - 10);
  EXPECT_EQ(wake.lateness_ns, -10);
  EXPECT_EQ(wake.skipped, 0u);
  EXPECT_EQ(schedule.deadline_ns(), 2 * kPeriod);
}

TEST(DeadlineSchedule, ServedPlusMissedEqualsDeadlinesElapsed) {
  DeadlineSchedule schedule(0, 1000);
  // Wake-ups with assorted lateness, each at or after its deadline.
  const std::int64_t lateness[] = {0, 10, 999, 1000, 2500, 0, 7, 12'345, 1};
  for (std::int64_t late : lateness) schedule.on_wake(schedule.deadline_ns() + late);
  // The next deadline's index on the grid is the number of deadlines dealt with.
  EXPECT_EQ(schedule.periods() + schedule.missed_periods(), static_cast<std::uint64_t>(schedule.deadline_ns() / 1000));
  EXPECT_EQ(schedule.missed_periods(), 0u + 0 + 0 + 1 + 2 + 0 + 0 + 12 + 0);
}

TEST(LatencyHistogram, BinsByMicrosecondAndCountsOverflowAndEarly) {
  LatencyHistogram histogram(100);
  EXPECT_THROW(LatencyHistogram(0), std::invalid_argument);
  EXPECT_EQ(histogram.percentile_us(0.5), 0);
  histogram.record(0);
  histogram.record(999);
  histogram.record(1000);
  histogram.record(99'999);
  histogram.record(100'000);    // overflow
  histogram.record(5'000'000);  // overflow
  histogram.record(-3);         // early
  EXPECT_EQ(histogram.count(), 7u);
  EXPECT_EQ(histogram.bin(0), 3u);  // 0, 999 and the early one
  EXPECT_EQ(histogram.bin(1), 1u);
  EXPECT_EQ(histogram.bin(99), 1u);
  EXPECT_EQ(histogram.bin(100), 0u);  // out of range reads as empty
  EXPECT_EQ(histogram.overflow(), 2u);
  EXPECT_EQ(histogram.early(), 1u);
  EXPECT_EQ(histogram.max_ns(), 5'000'000);
  EXPECT_EQ(histogram.min_ns(), -3);
}

TEST(LatencyHistogram, PercentilesComeFromTheBins) {
  LatencyHistogram histogram(1000);
  for (int i = 0; i < 90; ++i) histogram.record(20'500);  // 20 us
  for (int i = 0; i < 9; ++i) histogram.record(400'000);  // 400 us
  histogram.record(3'000'000);                            // 3 ms: overflow
  EXPECT_EQ(histogram.percentile_us(0.5), 20);
  EXPECT_EQ(histogram.percentile_us(0.9), 20);
  EXPECT_EQ(histogram.percentile_us(0.95), 400);
  EXPECT_EQ(histogram.percentile_us(0.99), 400);
  EXPECT_EQ(histogram.percentile_us(1.0), 3000);  // in the overflow: the maximum
  histogram.reset();
  EXPECT_EQ(histogram.count(), 0u);
  EXPECT_EQ(histogram.bin(20), 0u);
  EXPECT_EQ(histogram.mean_ns(), 0.0);
}

TEST(LatencyHistogram, MeanIsExactAndP999SeesTheRareTail) {
  LatencyHistogram histogram(1000);
  for (int i = 0; i < 998; ++i) histogram.record(10'000);  // 10 us
  histogram.record(700'000);                               // 700 us: the 999th sample
  histogram.record(900'000);                               // 900 us: the 1000th
  const LatencyHistogram::Summary s = histogram.summary();
  EXPECT_EQ(s.count, 1000u);
  EXPECT_EQ(s.overflow, 0u);
  EXPECT_EQ(s.min_ns, 10'000);
  EXPECT_EQ(s.max_ns, 900'000);
  EXPECT_DOUBLE_EQ(s.mean_ns, (998.0 * 10'000 + 700'000 + 900'000) / 1000.0);
  EXPECT_EQ(s.p50_us, 10);
  EXPECT_EQ(s.p99_us, 10);
  EXPECT_EQ(s.p999_us, 700);  // rank 999 of 1000
  EXPECT_EQ(histogram.percentile_us(1.0), 900);
}

}  // namespace
}  // namespace kata
