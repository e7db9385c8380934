#pragma once
// The paper's recogniser (equation 2): the primitive whose reference pattern holds the
// frame nearest to the current input, n = argmin over n of (min over j of d_n(i, j)),
// with d as in reference_distances.hpp. No history: a switch is seen at once, and so is
// every noise-driven flicker between primitives with similar frames.
#include "engine/runtime/recogniser.hpp"
#include "engine/runtime/reference_distances.hpp"

namespace kata {

class InstantMatcher final : public Recogniser {
 public:
  explicit InstantMatcher(const Tables& tables);
  std::string_view name() const override { return "instant"; }
  void reset() noexcept override;
  Recognition step(std::span<const double> coordinates) noexcept override;

 private:
  ReferenceDistances distances_;
  Recognition last_;
};

}  // namespace kata
