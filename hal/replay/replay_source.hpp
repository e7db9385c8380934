#pragma once
// A kata::MocapSource playing a recording file (any format read_recording reads) as if
// it were live: for `kata run --source replay:FILE`, for demos and for end-to-end tests.
//
// What a caller may rely on:
// - Everything happens at construction: the file is read, resampled to the requested
//   rate, reduced to the requested labels in that order (the tables' user markers) and
//   converted to Frames. next_frame() then only copies a preallocated Frame: no
//   allocation, no exception, no lock, no system call beyond the clock's sleep.
// - Pacing kOwnRate: frame i (counting across loops) is due at t0 + i / rate on the
//   injected clock, t0 being the clock's time at the first next_frame() call; a frame
//   is delivered when due (next_frame sleeps on the clock, never beyond its timeout).
//   Pacing kPulledByLoop: no timing of its own; every call delivers the next frame at
//   once, so a loop that pulls one frame per period plays the file at the loop's rate.
// - Each frame's capture time is the clock's now_ns() at delivery; its sequence is its
//   index counting loops (0, 1, 2, ...).
// - Without looping, next_frame() returns kEnd after the last frame (and forever after).
// - counters() may be read from any thread (relaxed atomics); the rest is for the
//   acquisition thread (or the control thread, in kPulledByLoop).
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/frame.hpp"
#include "engine/core/recording.hpp"
#include "engine/io/read_recording.hpp"
#include "engine/ports/clock.hpp"
#include "engine/ports/mocap_source.hpp"

namespace kata {

enum class ReplayPacing {
  kOwnRate,       // at the (resampled) recording's rate, on the clock
  kPulledByLoop,  // as fast as the loop pulls: one frame per call
};

struct ReplayOptions {
  std::optional<double> rate_hz;  // resample to this rate (Hz, > 0); unset: the file's rate
  ReplayPacing pacing = ReplayPacing::kOwnRate;
  bool loop = false;  // start again after the last frame instead of ending
  ReadOptions read;   // skeleton for AMC, BVH unit, ...
};

class ReplaySource final : public MocapSource {
 public:
  // Reads `path`. Throws InputError (std::runtime_error) for a file that does not read,
  // std::invalid_argument naming the file for a recording without frames, a bad rate, a
  // label of `labels` the recording lacks (listing those it has) or more labels than a
  // Frame holds. Empty `labels`: every marker of the file, in its order. `clock` must
  // outlive the source.
  ReplaySource(const std::string& path, const std::vector<std::string>& labels, Clock& clock,
               const ReplayOptions& options = {});
  // The same from a recording in memory; `name` stands for the file in messages.
  ReplaySource(const Recording& recording, const std::string& name, const std::vector<std::string>& labels,
               Clock& clock, const ReplayOptions& options = {});

  const MarkerLayout& layout() const noexcept override { return layout_; }
  SourceStatus next_frame(Frame& out, std::int64_t timeout_ns) noexcept override;
  SourceCounters counters() const noexcept override;

  std::size_t frame_count() const noexcept { return frames_.size(); }  // one pass
  double rate_hz() const noexcept override { return rate_hz_; }        // after resampling

 private:
  MarkerLayout layout_;
  double rate_hz_ = 0.0;
  ReplayOptions options_;
  Clock& clock_;
  std::vector<Frame> frames_;
  std::uint64_t next_index_ = 0;  // counting loops
  bool started_ = false;
  std::int64_t start_ns_ = 0;
  std::atomic<std::uint64_t> delivered_{0};
};

}  // namespace kata
