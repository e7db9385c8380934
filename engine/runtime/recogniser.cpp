#include "engine/runtime/recogniser.hpp"

#include <stdexcept>
#include <string>

#include "engine/runtime/instant_matcher.hpp"
#include "engine/runtime/one_pass_dp.hpp"
#include "engine/runtime/smoothed_matcher.hpp"

namespace kata {

std::unique_ptr<Recogniser> make_recogniser(const Tables& tables, const RecogniserParams& params) {
  switch (params.kind) {
    case RecogniserKind::kInstant: return std::make_unique<InstantMatcher>(tables);
    case RecogniserKind::kOnePassDp: return std::make_unique<OnePassDp>(tables, params.one_pass_dp_lag);
    case RecogniserKind::kSmoothed:
      return std::make_unique<SmoothedMatcher>(tables, params.smoothed_memory, params.smoothed_switch_margin_mm,
                                               params.smoothed_velocity_horizon_s);
  }
  throw std::invalid_argument("make_recogniser: unknown recogniser kind " +
                              std::to_string(static_cast<int>(params.kind)));
}

std::string_view to_string(RecogniserKind kind) {
  switch (kind) {
    case RecogniserKind::kInstant: return "instant";
    case RecogniserKind::kOnePassDp: return "one_pass_dp";
    case RecogniserKind::kSmoothed: return "smoothed";
  }
  return "unknown";
}

}  // namespace kata
