#pragma once
// Offline evaluation of trained tables on a user take that training did not see: how
// far the actor frame retrieved from the regression lies from the actor frame the take
// truly corresponds to (an alignment, or a synthetic user's ground truth). Retrieval
// here is the paper's baseline (the nearest index, method 7), and the primitive is the
// true one: recognition and the P/Q rule are the run time's.
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/tables/tables.hpp"

namespace kata {

struct RetrievalScore {
  std::size_t frames = 0;   // user frames scored (their true frame lies in a moving primitive)
  double median_error = 0;  // |retrieved - true| actor frames
  double p90_error = 0;
  std::vector<double> errors;  // per scored frame
};

// truth[u] = actor frame of user frame u (fractional, < 0 for none). Frames whose true
// actor frame lies in no moving primitive, or whose selected markers are invalid, are
// not scored. Throws std::invalid_argument when the take's markers are not the tables'.
RetrievalScore score_retrieval(const Tables& tables, std::size_t motion, const Recording& take,
                               const std::vector<double>& truth);

// The actor frame whose objective is nearest y inside a primitive (by binary search in
// by_objective), the paper's earlier rule.
std::uint32_t nearest_index_frame(const PrimitiveTable& primitive, double y);

// y^ of the full regression of a primitive for root-relative candidate coordinates
// (3 per user marker); NaN when a selected coordinate is missing.
double estimate_objective(const PrimitiveTable& primitive, const Eigen::VectorXd& coordinates);

}  // namespace kata
