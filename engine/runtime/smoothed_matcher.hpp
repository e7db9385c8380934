#pragma once
// kata's recogniser (kSmoothed): the instant matcher's speed without its noise-driven
// flicker. Two mechanisms, each aimed at one cause of a spurious switch:
//  1. Per primitive, a short-memory matching cost with local time warping:
//       E(i, j, n) = (1 - a) d(i, j, n) + a min over j' in [j-2, j] of E(i-1, j', n)
//     an exponentially weighted mean of d along the best monotone path through the
//     reference pattern (effective window 1 / (1 - a) frames; a = 0.5: about two).
//     Sensor noise is independent from frame to frame, the match of a real movement is
//     not: averaging along the warped path shrinks the noise of the cost by about
//     sqrt((1 - a) / (1 + a)) (0.58 at a = 0.5) while a real switch, whose distances
//     diverge by hundreds of millimetres within a frame or two, still shows at once.
//     Unlike One Pass DP no path has to finish a pattern before another may start, and
//     nothing is decided by trace-back, so there is no built-in lag.
//  2. Hysteresis between motions: the recognised motion changes only when another
//     motion's best cost undercuts the current one by `switch_margin_mm`. Near-ties
//     (rest poses shared by two motions, noise around them) keep the decision; a real
//     switch clears the margin within a frame.
// Within the recognised motion the primitive with the lowest cost is reported.
#include <cstdint>
#include <vector>

#include "engine/runtime/recogniser.hpp"
#include "engine/runtime/reference_distances.hpp"

namespace kata {

class SmoothedMatcher final : public Recogniser {
 public:
  // memory: a in [0, 1); switch_margin_mm >= 0. Throws std::invalid_argument otherwise.
  SmoothedMatcher(const Tables& tables, float memory, float switch_margin_mm);
  std::string_view name() const override { return "smoothed"; }
  void reset() noexcept override;
  Recognition step(std::span<const double> coordinates) noexcept override;

 private:
  ReferenceDistances distances_;
  float memory_;
  float switch_margin_mm_;
  std::size_t motions_ = 0;
  std::vector<float> previous_, current_;  // E(i-1, ., .) and E(i, ., .), flat reference frames
  std::vector<float> candidate_cost_;      // min over j of E(i, j, n), per candidate
  std::vector<std::uint32_t> candidate_best_frame_;
  bool started_ = false;
  Recognition last_;
};

}  // namespace kata
