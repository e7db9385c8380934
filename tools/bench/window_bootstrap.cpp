#include "tools/bench/window_bootstrap.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace kata {

namespace {

std::int64_t whole_us(std::int64_t ns) { return ns < 0 ? 0 : ns / 1000; }

// sample_percentile_us's rule on values it may reorder (no copy).
std::int64_t percentile_us_in_place(std::vector<std::int64_t>& values, double p) {
  if (values.empty()) return 0;
  p = std::clamp(p, 0.0, 1.0);
  // The rank LatencyHistogram::percentile_us takes, 1-based, at least 1.
  auto rank = static_cast<std::size_t>(p * static_cast<double>(values.size()) + 0.999999);
  rank = std::clamp<std::size_t>(rank, 1, values.size());
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank - 1), values.end());
  return whole_us(values[rank - 1]);
}

// The windows that hold samples; empty when any window lies outside the samples.
std::vector<SampleWindow> usable_windows(const WindowedSamples& loop) {
  std::vector<SampleWindow> usable;
  for (const SampleWindow& w : loop.windows) {
    if (w.begin > w.end || w.end > loop.samples_ns.size()) return {};
    if (w.end > w.begin) usable.push_back(w);
  }
  return usable;
}

// One draw: as many windows as the loop has, with replacement, their samples pooled.
std::int64_t resampled_percentile(const WindowedSamples& loop, const std::vector<SampleWindow>& windows, double p,
                                  std::mt19937_64& rng, std::vector<std::int64_t>& pooled) {
  std::uniform_int_distribution<std::size_t> pick(0, windows.size() - 1);
  pooled.clear();
  for (std::size_t k = 0; k < windows.size(); ++k) {
    const SampleWindow& w = windows[pick(rng)];
    pooled.insert(pooled.end(), loop.samples_ns.begin() + static_cast<std::ptrdiff_t>(w.begin),
                  loop.samples_ns.begin() + static_cast<std::ptrdiff_t>(w.end));
  }
  return percentile_us_in_place(pooled, p);
}

}  // namespace

std::int64_t sample_percentile_us(std::span<const std::int64_t> samples_ns, double p,
                                  std::vector<std::int64_t>& scratch) {
  scratch.assign(samples_ns.begin(), samples_ns.end());
  return percentile_us_in_place(scratch, p);
}

double lateness_ratio(std::int64_t a_us, std::int64_t b_us) noexcept {
  return (static_cast<double>(a_us) + 0.5) / (static_cast<double>(b_us) + 0.5);
}

std::optional<RatioInterval> bootstrap_ratio_interval(const WindowedSamples& a, const WindowedSamples& b, double p,
                                                      double confidence, std::size_t resamples, std::uint64_t seed) {
  if (!(p >= 0.0 && p <= 1.0))
    throw std::invalid_argument("bootstrap: percentile " + std::to_string(p) + " is outside [0, 1]");
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument("bootstrap: confidence " + std::to_string(confidence) + " is outside (0, 1)");
  }
  if (resamples == 0) throw std::invalid_argument("bootstrap: at least one resample is needed");
  const std::vector<SampleWindow> windows_a = usable_windows(a), windows_b = usable_windows(b);
  if (windows_a.size() < 2 || windows_b.size() < 2) return std::nullopt;

  std::mt19937_64 rng(seed);
  std::vector<std::int64_t> pooled;
  std::vector<double> ratios(resamples);
  for (double& ratio : ratios) {
    const std::int64_t pa = resampled_percentile(a, windows_a, p, rng, pooled);
    const std::int64_t pb = resampled_percentile(b, windows_b, p, rng, pooled);
    ratio = lateness_ratio(pa, pb);
  }
  std::sort(ratios.begin(), ratios.end());
  // The central part: the order statistics at (1 - c) / 2 and (1 + c) / 2.
  const auto at = [&](double q) {
    const auto index = static_cast<std::size_t>(std::floor(q * static_cast<double>(resamples - 1) + 0.5));
    return ratios[std::min(index, resamples - 1)];
  };
  return RatioInterval{at((1.0 - confidence) / 2.0), at((1.0 + confidence) / 2.0), resamples};
}

}  // namespace kata
