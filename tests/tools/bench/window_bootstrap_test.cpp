// The interval kata bench puts on its jitter ratios: the kept samples it is computed
// from, the percentile rule it shares with the histogram, and what the bootstrap gives
// on loops whose answer is known.
#include "tools/bench/window_bootstrap.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <vector>

#include "engine/loop/latency_histogram.hpp"

namespace kata {
namespace {

TEST(LatencyHistogramKeptSamples, KeepsTheFirstSamplesInOrderAndNoMore) {
  LatencyHistogram histogram(100, 3);
  EXPECT_EQ(histogram.kept_capacity(), 3u);
  EXPECT_TRUE(histogram.kept_samples().empty());
  for (std::int64_t ns : {5'000, -20, 7'500, 900'000, 1'000}) histogram.record(ns);
  EXPECT_EQ(histogram.count(), 5u);
  ASSERT_EQ(histogram.kept_samples().size(), 3u);
  EXPECT_EQ(histogram.kept_samples()[0], 5'000);
  EXPECT_EQ(histogram.kept_samples()[1], -20);
  EXPECT_EQ(histogram.kept_samples()[2], 7'500);
  histogram.reset();
  EXPECT_TRUE(histogram.kept_samples().empty());
  EXPECT_TRUE(LatencyHistogram(10).kept_samples().empty());
}

TEST(WindowBootstrap, SamplePercentileFollowsTheHistogramsRule) {
  std::mt19937_64 rng(1);
  std::lognormal_distribution<double> lateness(4.3, 0.8);  // us: a wake-up distribution's shape
  LatencyHistogram histogram(100'000, 5000);
  std::vector<std::int64_t> samples;
  for (int k = 0; k < 5000; ++k) {
    const auto ns = static_cast<std::int64_t>(lateness(rng) * 1000.0);
    samples.push_back(ns);
    histogram.record(ns);
  }
  histogram.record(-300);  // early: bin 0 in both
  samples.push_back(-300);
  std::vector<std::int64_t> scratch;
  for (double p : {0.0, 0.01, 0.5, 0.9, 0.99, 0.999, 1.0}) {
    EXPECT_EQ(sample_percentile_us(samples, p, scratch), histogram.percentile_us(p)) << "p " << p;
  }
  EXPECT_EQ(sample_percentile_us({}, 0.5, scratch), 0);
}

TEST(WindowBootstrap, RatioIsOfTheBinMidpoints) {
  EXPECT_DOUBLE_EQ(lateness_ratio(99, 99), 1.0);
  EXPECT_DOUBLE_EQ(lateness_ratio(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(lateness_ratio(1, 0), 3.0);
}

// Windows of `per_window` samples each, drawn from lateness * scale.
struct Loop {
  std::vector<std::int64_t> samples;
  std::vector<SampleWindow> windows;
  WindowedSamples view() const { return {samples, windows}; }
};
Loop make_loop(std::mt19937_64& rng, std::size_t windows, std::size_t per_window, double scale) {
  std::lognormal_distribution<double> lateness(4.3, 0.8);
  Loop loop;
  for (std::size_t w = 0; w < windows; ++w) {
    const std::size_t first = loop.samples.size();
    for (std::size_t k = 0; k < per_window; ++k) {
      loop.samples.push_back(static_cast<std::int64_t>(lateness(rng) * 1000.0 * scale));
    }
    loop.windows.push_back({first, loop.samples.size()});
  }
  return loop;
}

TEST(WindowBootstrap, TheIntervalHoldsTheTrueRatioAndNarrowsWithMoreData) {
  std::mt19937_64 rng(7);
  // The same distribution: the true p99 ratio is 1. Then one loop 1.5x later.
  const Loop a_short = make_loop(rng, 15, 60, 1.0), b_short = make_loop(rng, 15, 60, 1.0);
  const Loop a_long = make_loop(rng, 150, 60, 1.0), b_long = make_loop(rng, 150, 60, 1.0);
  const Loop slower = make_loop(rng, 150, 60, 1.5);
  const auto short_run = bootstrap_ratio_interval(a_short.view(), b_short.view(), 0.99, 0.95, 1000);
  const auto long_run = bootstrap_ratio_interval(a_long.view(), b_long.view(), 0.99, 0.95, 1000);
  const auto shifted = bootstrap_ratio_interval(slower.view(), b_long.view(), 0.99, 0.95, 1000);
  ASSERT_TRUE(short_run && long_run && shifted);
  EXPECT_EQ(short_run->resamples, 1000u);
  EXPECT_LT(short_run->low, 1.0);
  EXPECT_GT(short_run->high, 1.0);
  EXPECT_LT(long_run->low, 1.0);
  EXPECT_GT(long_run->high, 1.0);
  EXPECT_LT(long_run->high - long_run->low, short_run->high - short_run->low);
  EXPECT_LT(shifted->low, 1.5);
  EXPECT_GT(shifted->high, 1.5);
  EXPECT_GT(shifted->low, 1.0);  // a 1.5x tail over 9000 wake-ups is told from none
  // Deterministic: the same data and seed give the same interval.
  const auto again = bootstrap_ratio_interval(a_short.view(), b_short.view(), 0.99, 0.95, 1000);
  EXPECT_EQ(again->low, short_run->low);
  EXPECT_EQ(again->high, short_run->high);
}

TEST(WindowBootstrap, TooFewWindowsOrAWindowOutsideTheSamplesGiveNoInterval) {
  std::mt19937_64 rng(3);
  const Loop two = make_loop(rng, 2, 10, 1.0);
  Loop one = make_loop(rng, 1, 10, 1.0);
  one.windows.push_back({10, 10});  // empty: does not count
  EXPECT_TRUE(bootstrap_ratio_interval(two.view(), two.view(), 0.99, 0.95, 10).has_value());
  EXPECT_FALSE(bootstrap_ratio_interval(one.view(), two.view(), 0.99, 0.95, 10).has_value());
  Loop outside = two;
  outside.windows.push_back({15, 25});
  EXPECT_FALSE(bootstrap_ratio_interval(outside.view(), two.view(), 0.99, 0.95, 10).has_value());
  EXPECT_THROW(bootstrap_ratio_interval(two.view(), two.view(), 1.5, 0.95, 10), std::invalid_argument);
  EXPECT_THROW(bootstrap_ratio_interval(two.view(), two.view(), 0.99, 1.0, 10), std::invalid_argument);
  EXPECT_THROW(bootstrap_ratio_interval(two.view(), two.view(), 0.99, 0.95, 0), std::invalid_argument);
}

}  // namespace
}  // namespace kata
