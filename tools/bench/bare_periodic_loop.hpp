#pragma once
// The platform's own jitter, as cyclictest sees it: a loop that does nothing but sleep
// to absolute deadlines, with the control loop's PeriodicTimer on the same Clock, and
// record each wake-up's lateness. `kata bench` runs it on the control thread (same
// priority, same rate) in windows alternating with the engine's, so that the ratio of
// the two lateness distributions says what the engine adds to the platform.
//
// What a caller may rely on: everything is allocated in the constructor; run_until()
// neither allocates, throws nor locks. One thread at a time runs it; the histogram
// and counters may be read from any thread (relaxed atomics).
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "engine/loop/latency_histogram.hpp"
#include "engine/loop/periodic_timer.hpp"
#include "engine/ports/clock.hpp"

namespace kata {

class BarePeriodicLoop {
 public:
  // rate_hz in (0, 10000] (std::invalid_argument otherwise); lateness kept in
  // latency_bins_us 1-us bins (>= 1), its first kept_samples samples also in order
  // (LatencyHistogram::kept_samples). clock must outlive the loop.
  BarePeriodicLoop(Clock& clock, double rate_hz, std::size_t latency_bins_us, std::size_t kept_samples = 0);

  // Restarts the deadline grid one period from now and serves every deadline before
  // end_ns (skipping and counting those a late wake-up passed); returns the periods served.
  std::uint64_t run_until(std::int64_t end_ns) noexcept;

  const LatencyHistogram& lateness() const noexcept { return lateness_; }
  std::uint64_t periods() const noexcept { return periods_.load(std::memory_order_relaxed); }
  std::uint64_t missed_periods() const noexcept { return missed_periods_.load(std::memory_order_relaxed); }

 private:
  Clock& clock_;
  LatencyHistogram lateness_;
  PeriodicTimer timer_;
  std::atomic<std::uint64_t> periods_{0};
  std::atomic<std::uint64_t> missed_periods_{0};
};

}  // namespace kata
