#pragma once
// Software debouncing of a push button, as pure logic on timestamps: the debounced
// state follows the raw level only once that level has held, unchanged, for settle_ns.
// A bounce (the raw level flipping back within settle_ns) restarts the wait, so
// contact chatter never reaches the caller. Times come from the caller (the injected
// Clock), so a test drives it with SimulatedClock. Not thread-safe: one caller.
#include <cstdint>

namespace kata {

class ButtonDebouncer {
 public:
  explicit ButtonDebouncer(std::int64_t settle_ns, bool initial_state = false) noexcept
      : settle_ns_(settle_ns < 0 ? 0 : settle_ns), stable_(initial_state), candidate_(initial_state) {}

  // One raw sample taken at now_ns (non-decreasing between calls); returns the
  // debounced state after it.
  bool update(bool raw, std::int64_t now_ns) noexcept {
    if (!started_ || raw != candidate_) {
      candidate_ = raw;
      candidate_since_ns_ = now_ns;
      started_ = true;
    }
    if (candidate_ != stable_ && now_ns - candidate_since_ns_ >= settle_ns_) {
      stable_ = candidate_;
      ++changes_;
    }
    return stable_;
  }

  bool state() const noexcept { return stable_; }
  std::uint64_t changes() const noexcept { return changes_; }  // debounced transitions so far

 private:
  std::int64_t settle_ns_;
  bool stable_;
  bool candidate_;
  bool started_ = false;
  std::int64_t candidate_since_ns_ = 0;
  std::uint64_t changes_ = 0;
};

}  // namespace kata
