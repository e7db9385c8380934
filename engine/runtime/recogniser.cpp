#include "engine/runtime/recogniser.hpp"

#include "engine/runtime/instant_matcher.hpp"

namespace kata {

std::unique_ptr<Recogniser> make_recogniser(const Tables& tables, const RecogniserParams& params) {
  switch (params.kind) {
    case RecogniserKind::kInstant:
      return std::make_unique<InstantMatcher>(tables);
    case RecogniserKind::kOnePassDp:
    case RecogniserKind::kSmoothed:
      // TEMPORARY (first commit of the recognisers): One Pass DP and the smoothed
      // recogniser are not written yet; until they are, every kind gets the instant
      // matcher so that the frame step can be built against this function.
      return std::make_unique<InstantMatcher>(tables);
  }
  return std::make_unique<InstantMatcher>(tables);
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
