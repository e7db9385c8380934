#include "engine/runtime/smoothed_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace kata {

SmoothedMatcher::SmoothedMatcher(const Tables& tables, float memory, float switch_margin_mm)
    : distances_(tables), memory_(memory), switch_margin_mm_(switch_margin_mm), motions_(tables.motions.size()) {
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
  float worst = -1.0f;
  for (float v : d_raw) {
    if (v < std::numeric_limits<float>::infinity()) worst = std::max(worst, v);
  }
  if (worst < 0.0f) return last_;  // nothing comparable in this frame
  const float fresh = 1.0f - memory_;

  for (std::size_t c = 0; c < distances_.candidates(); ++c) {
    const std::size_t first = distances_.first_frame(c);
    const std::size_t frames = distances_.frames(c);
    float best = std::numeric_limits<float>::infinity();
    std::uint32_t best_frame = 0;
    for (std::size_t j = 0; j < frames; ++j) {
      const std::size_t f = first + j;
      // No shared marker: the worst distance of the frame, as in One Pass DP.
      const float d = d_raw[f] < std::numeric_limits<float>::infinity() ? d_raw[f] : worst;
      float e = d;
      if (started_) {
        float before = previous_[f];
        if (j >= 1) before = std::min(before, previous_[f - 1]);
        if (j >= 2) before = std::min(before, previous_[f - 2]);
        e = fresh * d + memory_ * before;
      }
      current_[f] = e;
      if (e < best) {
        best = e;
        best_frame = static_cast<std::uint32_t>(j);
      }
    }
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
