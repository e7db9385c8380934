#pragma once
// How far a ratio of two loops' latency percentiles can be trusted. kata bench runs the
// engine and the bare loop in alternating windows and quotes engine p99 / bare p99.
// With a few hundred wake-ups per loop, p99 is the 5th-10th worst one, and on a shared
// machine where those fall is luck: the bare loop compared with itself (kata bench
// --a-a) gives p99 ratios from 0.46 to 3.7 over 60 s runs (docs/benchmarks.md). So the
// ratio comes with an interval: a bootstrap over the windows, each loop's windows drawn
// with replacement (a window is the unit, not a wake-up, since the machine's slow
// spells last longer than one period), the ratio computed on every draw, and the
// central `confidence` part of the ratios it gave.
//
// Offline: after the run, allocates, never on the frame path.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace kata {

// Samples [begin, end) of one loop's kept samples were recorded in one window.
struct SampleWindow {
  std::size_t begin = 0, end = 0;
};

// One loop's kept samples (ns, in order) and its windows over them.
struct WindowedSamples {
  std::span<const std::int64_t> samples_ns;
  std::span<const SampleWindow> windows;
};

// The rule of LatencyHistogram::percentile_us on raw samples: the smallest whole
// microsecond u such that at least fraction p of the samples are below u + 1 us
// (negative samples count as 0). 0 for no samples. Sorts a copy in `scratch`.
std::int64_t sample_percentile_us(std::span<const std::int64_t> samples_ns, double p,
                                  std::vector<std::int64_t>& scratch);

// The ratio kata bench quotes: (a + 0.5) / (b + 0.5), in whole microseconds, so that a
// platform that wakes within a microsecond still gives a finite figure.
double lateness_ratio(std::int64_t a_us, std::int64_t b_us) noexcept;

struct RatioInterval {
  double low = 0.0;
  double high = 0.0;
  std::size_t resamples = 0;
};

// The bootstrap interval of lateness_ratio(percentile p of a, percentile p of b) at
// `confidence` (in (0, 1)), over `resamples` draws from a fixed seed (the same data give
// the same interval). Empty when either loop has fewer than two windows with samples,
// or a window lies outside its loop's samples. Throws std::invalid_argument for p
// outside [0, 1], confidence outside (0, 1) or no resamples.
std::optional<RatioInterval> bootstrap_ratio_interval(const WindowedSamples& a, const WindowedSamples& b, double p,
                                                      double confidence, std::size_t resamples,
                                                      std::uint64_t seed = 0x6b617461);

}  // namespace kata
