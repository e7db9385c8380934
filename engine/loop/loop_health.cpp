#include "engine/loop/loop_health.hpp"

#include <cinttypes>
#include <cstdio>

namespace kata {

void LoopHealth::start(const LoopStats& stats, std::int64_t now_ns) noexcept {
  last_periods_ = stats.periods;
  last_missed_ = stats.missed_periods;
  last_ns_ = now_ns;
}

LoopHealthVerdict LoopHealth::evaluate(const LoopStats& stats, bool control_done, std::int64_t now_ns) noexcept {
  LoopHealthVerdict v;
  v.window_ns = now_ns - last_ns_;
  v.periods_served = stats.periods - last_periods_;
  v.periods_missed = stats.missed_periods - last_missed_;
  if (rate_hz_ > 0.0 && v.window_ns > 0) {
    v.periods_expected = static_cast<std::uint64_t>(rate_hz_ * static_cast<double>(v.window_ns) * 1e-9);
  }
  start(stats, now_ns);
  if (control_done) {
    v.reason = "the run has ended";
  } else if (v.periods_served == 0) {
    v.reason = "control periods stalled";
  } else if (v.periods_served * 2 < v.periods_expected) {
    v.reason = "sustained missed periods";
  } else {
    v.healthy = true;
  }
  return v;
}

void format_health(const LoopHealthVerdict& v, char* out, std::size_t size) noexcept {
  if (size == 0) return;
  if (v.healthy) {
    std::snprintf(out, size, "healthy: %" PRIu64 " periods of %" PRIu64 " expected in %.2f s", v.periods_served,
                  v.periods_expected, static_cast<double>(v.window_ns) * 1e-9);
  } else {
    std::snprintf(out, size,
                  "unhealthy (%s): %" PRIu64 " periods of %" PRIu64 " expected, %" PRIu64 " missed in %.2f s", v.reason,
                  v.periods_served, v.periods_expected, v.periods_missed, static_cast<double>(v.window_ns) * 1e-9);
  }
}

}  // namespace kata
