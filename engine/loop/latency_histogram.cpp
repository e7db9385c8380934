#include "engine/loop/latency_histogram.hpp"

#include <stdexcept>

namespace kata {

LatencyHistogram::LatencyHistogram(std::size_t bins, std::size_t kept_samples)
    : bins_(bins), kept_capacity_(kept_samples) {
  if (bins == 0) throw std::invalid_argument("LatencyHistogram: at least one bin is needed");
  counts_ = std::make_unique<std::atomic<std::uint64_t>[]>(bins);
  if (kept_samples > 0) kept_ = std::make_unique<std::int64_t[]>(kept_samples);  // value-initialised: touched
  // Writing every bin now faults its pages in before the loop starts (with mlockall
  // they then stay resident), so the first late sample costs no page fault.
  reset();
}

void LatencyHistogram::record(std::int64_t latency_ns) noexcept {
  const std::uint64_t previous = count_.load(std::memory_order_relaxed);
  if (previous == 0 || latency_ns > max_ns_.load(std::memory_order_relaxed)) {
    max_ns_.store(latency_ns, std::memory_order_relaxed);
  }
  if (previous == 0 || latency_ns < min_ns_.load(std::memory_order_relaxed)) {
    min_ns_.store(latency_ns, std::memory_order_relaxed);
  }
  if (latency_ns < 0) {
    bump_relaxed(early_);
    bump_relaxed(counts_[0]);
  } else if (static_cast<std::uint64_t>(latency_ns / 1000) >= bins_) {
    bump_relaxed(overflow_);
  } else {
    bump_relaxed(counts_[static_cast<std::size_t>(latency_ns / 1000)]);
  }
  sum_ns_.store(sum_ns_.load(std::memory_order_relaxed) + latency_ns, std::memory_order_relaxed);
  count_.store(previous + 1, std::memory_order_relaxed);
  const std::size_t kept = kept_count_.load(std::memory_order_relaxed);
  if (kept < kept_capacity_) {
    kept_[kept] = latency_ns;
    kept_count_.store(kept + 1, std::memory_order_release);
  }
}

std::span<const std::int64_t> LatencyHistogram::kept_samples() const noexcept {
  return {kept_.get(), kept_count_.load(std::memory_order_acquire)};
}

std::uint64_t LatencyHistogram::bin(std::size_t index) const noexcept {
  return index < bins_ ? counts_[index].load(std::memory_order_relaxed) : 0;
}
std::uint64_t LatencyHistogram::count() const noexcept { return count_.load(std::memory_order_relaxed); }
std::uint64_t LatencyHistogram::overflow() const noexcept { return overflow_.load(std::memory_order_relaxed); }
std::uint64_t LatencyHistogram::early() const noexcept { return early_.load(std::memory_order_relaxed); }
std::int64_t LatencyHistogram::max_ns() const noexcept { return max_ns_.load(std::memory_order_relaxed); }
std::int64_t LatencyHistogram::min_ns() const noexcept { return min_ns_.load(std::memory_order_relaxed); }

double LatencyHistogram::mean_ns() const noexcept {
  const std::uint64_t total = count();
  return total == 0 ? 0.0 : static_cast<double>(sum_ns_.load(std::memory_order_relaxed)) / static_cast<double>(total);
}

LatencyHistogram::Summary LatencyHistogram::summary() const noexcept {
  Summary s;
  s.count = count();
  s.overflow = overflow();
  s.min_ns = min_ns();
  s.max_ns = max_ns();
  s.mean_ns = mean_ns();
  s.p50_us = percentile_us(0.50);
  s.p99_us = percentile_us(0.99);
  s.p999_us = percentile_us(0.999);
  return s;
}

std::int64_t LatencyHistogram::percentile_us(double p) const noexcept {
  const std::uint64_t total = count();
  if (total == 0) return 0;
  if (p < 0.0) p = 0.0;
  if (p > 1.0) p = 1.0;
  // The rank of the sample that p names, 1-based, at least 1.
  std::uint64_t rank = static_cast<std::uint64_t>(p * static_cast<double>(total) + 0.999999);
  if (rank == 0) rank = 1;
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < bins_; ++b) {
    seen += counts_[b].load(std::memory_order_relaxed);
    if (seen >= rank) return static_cast<std::int64_t>(b);
  }
  return max_ns() / 1000;
}

void LatencyHistogram::reset() noexcept {
  for (std::size_t b = 0; b < bins_; ++b) counts_[b].store(0, std::memory_order_relaxed);
  count_.store(0, std::memory_order_relaxed);
  overflow_.store(0, std::memory_order_relaxed);
  early_.store(0, std::memory_order_relaxed);
  max_ns_.store(0, std::memory_order_relaxed);
  min_ns_.store(0, std::memory_order_relaxed);
  sum_ns_.store(0, std::memory_order_relaxed);
  kept_count_.store(0, std::memory_order_relaxed);
}

}  // namespace kata
