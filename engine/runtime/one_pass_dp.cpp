#include "engine/runtime/one_pass_dp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace kata {

OnePassDp::OnePassDp(const Tables& tables, int lag) : distances_(tables) {
  if (lag < 0 || lag > kMaxLag) {
    throw std::invalid_argument("One Pass DP: lag " + std::to_string(lag) + " frames is outside 0.." +
                                std::to_string(kMaxLag));
  }
  lag_ = static_cast<std::size_t>(lag);
  const std::size_t cells = distances_.total_frames();
  candidate_of_.resize(cells);
  for (std::size_t c = 0; c < distances_.candidates(); ++c) {
    for (std::size_t j = 0; j < distances_.frames(c); ++j) {
      candidate_of_[distances_.first_frame(c) + j] = static_cast<std::uint16_t>(c);
    }
  }
  previous_.assign(cells, 0.0f);
  current_.assign(cells, 0.0f);
  back_pointer_.assign((lag_ + 1) * cells, 0);
  distance_ring_.assign((lag_ + 1) * cells, 0.0f);
}

void OnePassDp::reset() noexcept {
  frames_seen_ = 0;
  last_ = Recognition{};
}

Recognition OnePassDp::step(std::span<const double> coordinates) noexcept {
  if (!distances_.compute(coordinates)) return last_;
  const std::span<const float> d_raw = distances_.distances();
  const std::size_t cells = d_raw.size();
  // A reference frame that shares no valid marker with the input gets the worst
  // distance of this frame: no evidence for it, none against the others.
  const float worst = distances_.largest_finite_distance();
  if (worst < 0.0f) return last_;  // nothing comparable in this frame

  const std::size_t row = frames_seen_ % (lag_ + 1);
  float* d = &distance_ring_[row * cells];
  std::uint32_t* from = &back_pointer_[row * cells];
  const auto distance = [&](std::size_t f) {
    return d_raw[f] < std::numeric_limits<float>::infinity() ? d_raw[f] : worst;
  };
  // The recurrence, and the distance kept for the trace-back. Costs are taken relative
  // to the previous frame's minimum (which changes no decision), so they stay bounded
  // however long the sequence runs.
  if (frames_seen_ == 0) {
    for (std::size_t f = 0; f < cells; ++f) {
      d[f] = distance(f);
      current_[f] = d[f];
      from[f] = static_cast<std::uint32_t>(f);
    }
  } else {
    // The best pattern end of the previous frame: where every pattern start may come from.
    std::size_t best_end = distances_.first_frame(0) + distances_.frames(0) - 1;
    for (std::size_t c = 1; c < distances_.candidates(); ++c) {
      const std::size_t end = distances_.first_frame(c) + distances_.frames(c) - 1;
      if (previous_[end] < previous_[best_end]) best_end = end;
    }
    const float shift = previous_minimum_;
    const float entry = previous_[best_end];
    for (std::size_t c = 0; c < distances_.candidates(); ++c) {
      const std::size_t first = distances_.first_frame(c);
      const std::size_t frames = distances_.frames(c);
      const std::uint32_t base = static_cast<std::uint32_t>(first);
      const float* before = &previous_[first];
      float* cost = &current_[first];
      float* dist = &d[first];
      std::uint32_t* pred = &from[first];
      // Pattern start: stay on it, or enter from the best pattern end (ties: stay).
      const bool enter = entry < before[0];
      dist[0] = distance(first);
      cost[0] = dist[0] + ((enter ? entry : before[0]) - shift);
      pred[0] = enter ? static_cast<std::uint32_t>(best_end) : base;
      // Inside: ties prefer the diagonal (one reference frame per input frame), then
      // staying. From frame 2 on without a branch, so the compiler vectorises it.
      if (frames > 1) {
        const bool stay = before[1] < before[0];
        dist[1] = distance(first + 1);
        cost[1] = dist[1] + ((stay ? before[1] : before[0]) - shift);
        pred[1] = stay ? base + 1 : base;
      }
      for (std::size_t j = 2; j < frames; ++j) {
        const std::uint32_t at = base + static_cast<std::uint32_t>(j);
        float p = before[j - 1];
        std::uint32_t q = at - 1;
        const bool stay = before[j] < p;
        p = stay ? before[j] : p;
        q = stay ? at : q;
        const bool skip = before[j - 2] < p;
        p = skip ? before[j - 2] : p;
        q = skip ? at - 2 : q;
        dist[j] = distance(first + j);
        cost[j] = dist[j] + (p - shift);
        pred[j] = q;
      }
    }
  }
  // The best cell: the first of the smallest cost, as a vectorised minimum and then its
  // position.
  float minimum = std::numeric_limits<float>::infinity();
#pragma omp simd reduction(min : minimum)
  for (std::size_t f = 0; f < cells; ++f) minimum = std::min(minimum, current_[f]);
  std::size_t best = 0;
  while (best + 1 < cells && !(current_[best] == minimum)) ++best;
  previous_minimum_ = current_[best];
  previous_.swap(current_);
  ++frames_seen_;

  // Trace-back: as many frames as the lag, or as there is history.
  const std::size_t steps = std::min(lag_, frames_seen_ - 1);
  std::size_t cell = best;
  std::size_t frame = frames_seen_ - 1;  // input frame index (since reset) of `cell`
  for (std::size_t s = 0; s < steps; ++s, --frame) cell = back_pointer_[(frame % (lag_ + 1)) * cells + cell];
  const std::size_t candidate = candidate_of_[cell];
  last_.valid = true;
  last_.primitive = distances_.candidate(candidate);
  last_.reference_frame = static_cast<std::uint32_t>(cell - distances_.first_frame(candidate));
  last_.distance = distance_ring_[(frame % (lag_ + 1)) * cells + cell];
  return last_;
}

}  // namespace kata
