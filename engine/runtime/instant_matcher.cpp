#include "engine/runtime/instant_matcher.hpp"

#include <limits>

namespace kata {

InstantMatcher::InstantMatcher(const Tables& tables) : distances_(tables) {}

void InstantMatcher::reset() noexcept { last_ = Recognition{}; }

Recognition InstantMatcher::step(std::span<const double> coordinates) noexcept {
  if (!distances_.compute(coordinates)) return last_;
  const std::span<const float> d = distances_.distances();
  float best = std::numeric_limits<float>::infinity();
  std::size_t best_candidate = 0, best_frame = 0;
  for (std::size_t c = 0; c < distances_.candidates(); ++c) {
    const std::size_t first = distances_.first_frame(c);
    for (std::size_t j = 0; j < distances_.frames(c); ++j) {
      // Strictly smaller: ties go to the first candidate, a deterministic choice.
      if (d[first + j] < best) {
        best = d[first + j];
        best_candidate = c;
        best_frame = j;
      }
    }
  }
  // No reference frame shares a valid marker with this frame: nothing to decide on.
  if (!(best < std::numeric_limits<float>::infinity())) return last_;
  last_.valid = true;
  last_.primitive = distances_.candidate(best_candidate);
  last_.reference_frame = static_cast<std::uint32_t>(best_frame);
  last_.distance = best;
  return last_;
}

}  // namespace kata
