#pragma once
// A kata::MocapSource that plays frames on an injected clock: from a Recording (its
// frames converted once, at construction) or from a generator callback, paced at the
// given rate (frame i is due at start + i / rate), with scripted gaps (frames that never
// arrive, optionally counted as bad input, as a corrupt packet would be). Each frame
// delivered carries the clock's time at delivery as capture time and its index on the
// pacing grid as sequence number (so a gap shows as a jump, as with a real device).
// Used from one thread (the acquisition thread, or the test).
#include <cstdint>
#include <functional>
#include <vector>

#include "engine/core/frame.hpp"
#include "engine/core/recording.hpp"
#include "engine/ports/clock.hpp"
#include "engine/ports/mocap_source.hpp"

namespace kata {

// Frames first_frame .. first_frame + frame_count - 1 (on the pacing grid, counting
// loops) are withheld.
struct FrameGap {
  std::uint64_t first_frame = 0;
  std::uint64_t frame_count = 0;
  bool bad_input = false;  // true: each withheld frame counts as a rejected packet
};

struct SimulatedSourceOptions {
  bool loop = false;           // start again after the last frame instead of ending
  std::vector<FrameGap> gaps;  // copied at construction
  // When frame 0 is due on the clock; unset (the default): the clock's time at
  // construction.
  std::int64_t start_ns = kStartNow;
  static constexpr std::int64_t kStartNow = INT64_MIN;
};

class SimulatedSource final : public MocapSource {
 public:
  // Fills `out`'s positions, valid bits and marker_count for frame `index`; returns
  // false when there is no such frame (the source ends). Must not allocate.
  using Generator = std::function<bool(std::uint64_t index, Frame& out)>;

  // Plays `recording` at its own rate. Throws std::invalid_argument for a recording with
  // no frames, no rate, or more markers than a Frame holds.
  SimulatedSource(const Recording& recording, Clock& clock, SimulatedSourceOptions options = {});
  // Plays the generator's frames at rate_hz (> 0). options.loop is ignored: the
  // generator decides when the frames end.
  SimulatedSource(MarkerLayout layout, double rate_hz, Generator generator, Clock& clock,
                  SimulatedSourceOptions options = {});

  const MarkerLayout& layout() const noexcept override { return layout_; }
  SourceStatus next_frame(Frame& out, std::int64_t timeout_ns) noexcept override;
  SourceCounters counters() const noexcept override { return counters_; }

  // When the next frame (delivered or withheld) is due on the clock.
  std::int64_t next_due_ns() const noexcept;

 private:
  const FrameGap* gap_at(std::uint64_t index) const noexcept;
  bool fill(std::uint64_t index, Frame& out) noexcept;

  MarkerLayout layout_;
  double rate_hz_;
  Clock& clock_;
  SimulatedSourceOptions options_;
  std::vector<Frame> frames_;  // recording mode
  Generator generator_;        // generator mode
  std::int64_t start_ns_;
  std::uint64_t next_index_ = 0;
  bool ended_ = false;
  SourceCounters counters_;
};

}  // namespace kata
