#pragma once
// Whether the control loop is healthy, the condition under which `kata run` keeps the
// service manager's watchdog fed (docs/service.md). Pure logic over successive
// LoopStats snapshots; the caller (a supervising, non-real-time thread) takes one every
// window and asks.
//
// Healthy over a window (the time between two evaluations) means all of:
//   - the run is still going (control has not finished: a replay that ended, --frames
//     reached or a stop asked for are not healthy, there is nothing left to watch);
//   - control periods advance: at least one period was served in the window;
//   - no sustained missed periods: paced, the periods served are at least half the
//     periods the rate asks for in the window (so more than half the deadlines
//     skipped over a whole window is unhealthy; a single late wake-up of a few ms,
//     this machine's worst, costs one or two periods and is not). Unpaced runs have no
//     deadlines: one served period is enough.
// The first evaluation compares with the snapshot given to start().
#include <cstdint>

#include "engine/loop/control_loop.hpp"

namespace kata {

struct LoopHealthVerdict {
  bool healthy = false;
  std::uint64_t periods_served = 0;    // in the window
  std::uint64_t periods_expected = 0;  // rate x window (0 unpaced)
  std::uint64_t periods_missed = 0;    // the loop's own missed-period count, in the window
  std::int64_t window_ns = 0;
  const char* reason = "";  // why unhealthy ("" when healthy): a static string
};

class LoopHealth {
 public:
  // rate_hz <= 0: unpaced (no deadlines).
  explicit LoopHealth(double rate_hz) noexcept : rate_hz_(rate_hz) {}

  // The snapshot the first window starts from.
  void start(const LoopStats& stats, std::int64_t now_ns) noexcept;
  // Ends the current window at now_ns and judges it; the next window starts here.
  LoopHealthVerdict evaluate(const LoopStats& stats, bool control_done, std::int64_t now_ns) noexcept;

 private:
  double rate_hz_;
  std::uint64_t last_periods_ = 0;
  std::uint64_t last_missed_ = 0;
  std::int64_t last_ns_ = 0;
};

// "healthy: 30 of 30 periods in 1.00 s" / "unhealthy (periods stalled): 3 of 60 ..."
// into out (always terminated); never allocates.
void format_health(const LoopHealthVerdict& verdict, char* out, std::size_t size) noexcept;

}  // namespace kata
