#include "engine/runtime/smoothed_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace kata {

SmoothedMatcher::SmoothedMatcher(const Tables& tables, float memory, float switch_margin_mm)
    : distances_(tables), memory_(memory), switch_margin_mm_(switch_margin_mm) {
  if (!(memory >= 0.0f && memory < 1.0f)) {
    throw std::invalid_argument("smoothed recogniser: memory " + std::to_string(memory) + " is outside [0, 1)");
  }
  if (!(switch_margin_mm >= 0.0f && std::isfinite(switch_margin_mm))) {
    throw std::invalid_argument("smoothed recogniser: switch margin " + std::to_string(switch_margin_mm) +
                                " mm is not a finite value >= 0");
  }
  previous_.assign(distances_.total_frames(), 0.0f);
  current_.assign(distances_.total_frames(), 0.0f);
  candidate_cost_.assign(distances_.candidates(), 0.0f);
  candidate_best_frame_.assign(distances_.candidates(), 0);
}

void SmoothedMatcher::reset() noexcept {
  started_ = false;
  last_ = Recognition{};
}

Recognition SmoothedMatcher::step(std::span<const double> coordinates) noexcept {
  if (!distances_.compute(coordinates)) return last_;
  const std::span<const float> d_raw = distances_.distances();
  const float worst = distances_.largest_finite_distance();
  if (worst < 0.0f) return last_;  // nothing comparable in this frame
  const float fresh = 1.0f - memory_;

  // The best pattern end of the previous frame: as in One Pass DP, a pattern may be
  // entered at its start from the end of any pattern, and only there.
  std::size_t best_end = distances_.first_frame(0) + distances_.frames(0) - 1;
  for (std::size_t c = 1; c < distances_.candidates(); ++c) {
    const std::size_t end = distances_.first_frame(c) + distances_.frames(c) - 1;
    if (previous_[end] < previous_[best_end]) best_end = end;
  }
  const float entry = previous_[best_end];
  const float memory = memory_;  // a local: the stores below cannot alias it
  constexpr float kInfinity = std::numeric_limits<float>::infinity();
  for (std::size_t c = 0; c < distances_.candidates(); ++c) {
    const std::size_t frames = distances_.frames(c);
    const float* d = &d_raw[distances_.first_frame(c)];
    const float* before = &previous_[distances_.first_frame(c)];
    float* e = &current_[distances_.first_frame(c)];
    // No shared marker: the worst distance of the frame, as in One Pass DP.
    const auto distance = [&](std::size_t j) { return d[j] < kInfinity ? d[j] : worst; };
    if (!started_) {
      for (std::size_t j = 0; j < frames; ++j) e[j] = distance(j);
    } else {
      // Frames 0 and 1 have fewer predecessors; the loop from 2 on has no branch and
      // reads only the previous frame's costs, so the compiler vectorises it.
      e[0] = fresh * distance(0) + memory * std::min(before[0], entry);
      if (frames > 1) e[1] = fresh * distance(1) + memory * std::min(before[1], before[0]);
      for (std::size_t j = 2; j < frames; ++j) {
        e[j] = fresh * distance(j) + memory * std::min(std::min(before[j], before[j - 1]), before[j - 2]);
      }
    }
    // The candidate's best frame: the first of its smallest cost. The minimum as a
    // vectorised reduction, then its first position (no chain of compare-and-select).
    float best = kInfinity;
#pragma omp simd reduction(min : best)
    for (std::size_t j = 0; j < frames; ++j) best = std::min(best, e[j]);
    std::uint32_t best_frame = 0;
    while (best_frame + 1 < frames && !(e[best_frame] == best)) ++best_frame;
    candidate_cost_[c] = best;
    candidate_best_frame_[c] = best_frame;
  }
  previous_.swap(current_);
  started_ = true;

  // The best candidate overall, and the best one of the motion recognised so far.
  std::size_t best = 0;
  for (std::size_t c = 1; c < candidate_cost_.size(); ++c) {
    if (candidate_cost_[c] < candidate_cost_[best]) best = c;
  }
  std::size_t chosen = best;
  if (last_.valid && distances_.candidate(best).motion != last_.primitive.motion) {
    std::size_t best_of_current = candidate_cost_.size();
    for (std::size_t c = 0; c < candidate_cost_.size(); ++c) {
      if (distances_.candidate(c).motion != last_.primitive.motion) continue;
      if (best_of_current == candidate_cost_.size() || candidate_cost_[c] < candidate_cost_[best_of_current]) {
        best_of_current = c;
      }
    }
    if (candidate_cost_[best] + switch_margin_mm_ >= candidate_cost_[best_of_current]) chosen = best_of_current;
  }
  const std::size_t frame = distances_.first_frame(chosen) + candidate_best_frame_[chosen];
  last_.valid = true;
  last_.primitive = distances_.candidate(chosen);
  last_.reference_frame = candidate_best_frame_[chosen];
  last_.distance = d_raw[frame] < std::numeric_limits<float>::infinity() ? d_raw[frame] : worst;
  return last_;
}

}  // namespace kata
