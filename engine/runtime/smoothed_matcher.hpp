#pragma once
// kata's recogniser (kSmoothed): the instant matcher's speed without its noise-driven
// flicker. It keeps what makes One Pass DP robust and drops what makes it slow:
//  - Kept: the path grammar. A path runs monotonically through one reference pattern
//    (j' in [j-2, j], local time warping) and enters a pattern only at its start, from
//    the end of a pattern. A noisy frame that happens to lie near the middle of another
//    motion's pattern cannot pull the decision there: that pattern's paths carry the
//    history of frames that did not match it.
//  - Dropped: the trace-back lag. The decision is the primitive of the best path
//    ending at the current frame, so a switch that the distances show is recognised at
//    once. And the cost of a path is not the sum of its distances since the start but
//    an exponentially forgotten mean,
//      E(i, j, n) = (1 - a) d(i, j, n) + a min over the predecessors of E(i-1, ., .),
//    so that a long history does not have to be outweighed before a switch shows
//    (memory about 1 / (1 - a) frames; a = 0.95: about 20 frames, 0.67 s at 30 Hz).
//    Noise independent from frame to frame averages out over that memory; a real switch
//    moves the distances by hundreds of millimetres and wins within a frame.
//  - Optional hysteresis: the recognised motion changes only when another motion's
//    best cost undercuts the current one's by switch_margin_mm (default 0).
// Within the recognised motion the primitive of its best path is reported.
#include <cstdint>
#include <vector>

#include "engine/runtime/recogniser.hpp"
#include "engine/runtime/reference_distances.hpp"

namespace kata {

class SmoothedMatcher final : public Recogniser {
 public:
  // memory: a in [0, 1); switch_margin_mm finite, >= 0. Throws std::invalid_argument
  // otherwise.
  SmoothedMatcher(const Tables& tables, float memory, float switch_margin_mm);
  std::string_view name() const override { return "smoothed"; }
  void reset() noexcept override;
  Recognition step(std::span<const double> coordinates) noexcept override;

 private:
  ReferenceDistances distances_;
  float memory_;
  float switch_margin_mm_;
  std::vector<float> previous_, current_;  // E(i-1, ., .) and E(i, ., .), flat reference frames
  std::vector<float> candidate_cost_;      // min over j of E(i, j, n), per candidate
  std::vector<std::uint32_t> candidate_best_frame_;
  bool started_ = false;
  Recognition last_;
};

}  // namespace kata
