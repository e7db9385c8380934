#pragma once
// A latency distribution in 1-microsecond bins (cyclictest's histogram): the wake-up
// lateness of a periodic loop, and each stage of a frame's way through the engine.
// Allocated and touched once at construction; record() is allocation-free and lock-free.
// On request it also keeps the first samples in the order they came (kata bench
// resamples its windows from them to put an interval on its ratios).
//
// Threads: one writer (the loop's thread) calls record(); any thread may read the
// figures at the same time (each bin is a relaxed atomic, so a reader sees every
// sample at most a moment late, never a torn value).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "engine/loop/counters.hpp"

namespace kata {

class LatencyHistogram {
 public:
  // bins >= 1: bin b counts latencies in [b, b + 1) microseconds; anything at or beyond
  // `bins` microseconds is counted as overflow. The first kept_samples samples are also
  // kept as recorded (0: none). Throws std::invalid_argument for 0 bins.
  explicit LatencyHistogram(std::size_t bins, std::size_t kept_samples = 0);

  // One sample, nanoseconds. A negative latency (woken before the deadline: a clock
  // that does not keep its promise) is counted in early() and in bin 0.
  void record(std::int64_t latency_ns) noexcept;

  std::size_t bin_count() const noexcept { return bins_; }
  std::uint64_t bin(std::size_t index) const noexcept;
  std::uint64_t count() const noexcept;     // samples recorded
  std::uint64_t overflow() const noexcept;  // samples >= bin_count() us
  std::uint64_t early() const noexcept;     // samples < 0
  std::int64_t max_ns() const noexcept;     // largest sample; 0 before any
  std::int64_t min_ns() const noexcept;     // smallest sample; 0 before any
  double mean_ns() const noexcept;          // exact mean of the samples (not binned); 0 before any

  // The smallest whole microsecond value u such that at least fraction p (0..1) of the
  // samples are below u + 1 us; max_ns() / 1000 when that falls in the overflow; 0 when
  // empty. p50 and p99 of a stats line, p99.9 of kata bench.
  std::int64_t percentile_us(double p) const noexcept;

  // Every figure a report quotes, read in one go.
  struct Summary {
    std::uint64_t count = 0;
    std::uint64_t overflow = 0;
    std::int64_t min_ns = 0, max_ns = 0;
    double mean_ns = 0.0;
    std::int64_t p50_us = 0, p99_us = 0, p999_us = 0;
  };
  Summary summary() const noexcept;

  // The samples kept so far, ns, in the order recorded: the first
  // min(count(), kept_capacity()) of them. Safe to read while the writer records: a
  // sample is published before the count that includes it.
  std::span<const std::int64_t> kept_samples() const noexcept;
  std::size_t kept_capacity() const noexcept { return kept_capacity_; }

  void reset() noexcept;  // writer thread only

 private:
  std::size_t bins_;
  std::unique_ptr<std::atomic<std::uint64_t>[]> counts_;
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::uint64_t> overflow_{0};
  std::atomic<std::uint64_t> early_{0};
  std::atomic<std::int64_t> max_ns_{0};
  std::atomic<std::int64_t> min_ns_{0};
  std::atomic<std::int64_t> sum_ns_{0};  // 2^63 ns is 292 years of latency: no overflow
  std::size_t kept_capacity_;
  std::unique_ptr<std::int64_t[]> kept_;
  std::atomic<std::size_t> kept_count_{0};
};

}  // namespace kata
