#pragma once
// One Pass DP (Ney 1984, connected word recognition), the baseline of method section 8.
// Every primitive's reference pattern is a "word"; D(i, j, n) is the cost of the best
// path that ends at input frame i in reference frame j of primitive n:
//   inside a pattern    D(i, j, n) = d(i, j, n) + min over j' in [j-2, j] of D(i-1, j', n)
//   at a pattern start  D(i, 0, n) = d(i, 0, n) + min(D(i-1, 0, n), min over r of D(i-1, J_r - 1, r))
// (d as in reference_distances.hpp). The first frame after reset may start anywhere in
// any pattern (the user was already moving). The decision is made by trace-back: from
// the best cell at frame i, back-pointers are followed `lag` frames to the cell the
// best path occupied at frame i - lag; its primitive is the recognition. So a switch is
// seen `lag` frames late at the earliest (the paper: 3 frames).
//
// Iterative over arrays sized at construction: two cost rows (previous, current) over
// every reference frame, and a ring of lag + 1 rows of back-pointers and distances.
// Costs are taken relative to the previous frame's minimum (which changes no
// decision), so they stay small however long the sequence runs.
#include <cstdint>
#include <vector>

#include "engine/runtime/recogniser.hpp"
#include "engine/runtime/reference_distances.hpp"

namespace kata {

class OnePassDp final : public Recogniser {
 public:
  // lag: frames between the input and the trace-back decision, 0..kMaxLag. Throws
  // std::invalid_argument outside that range.
  static constexpr int kMaxLag = 120;
  OnePassDp(const Tables& tables, int lag);
  std::string_view name() const override { return "one_pass_dp"; }
  void reset() noexcept override;
  Recognition step(std::span<const double> coordinates) noexcept override;

 private:
  ReferenceDistances distances_;
  std::size_t lag_;
  std::vector<std::uint16_t> candidate_of_;  // flat reference frame -> candidate
  std::vector<float> previous_, current_;    // D(i-1, ., .) and D(i, ., .)
  // Ring of lag + 1 rows indexed by input frame modulo lag + 1: the flat cell each cell
  // came from at the frame before, and the distance d of each cell at that frame.
  std::vector<std::uint32_t> back_pointer_;
  std::vector<float> distance_ring_;
  float previous_minimum_ = 0.0f;  // the minimum of previous_
  std::size_t frames_seen_ = 0;    // valid input frames since reset
  Recognition last_;
};

}  // namespace kata
