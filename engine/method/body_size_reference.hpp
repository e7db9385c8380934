#pragma once
// Training's choice of the body-size pairs, and the body-size measure of a recorded
// take (docs/method.md section 6, "Body size"); the run time's calibration they feed
// is engine/runtime/user_coordinates.hpp. Offline (allocates).
#include <span>
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/runtime/user_coordinates.hpp"
#include "engine/tables/tables.hpp"

namespace kata {

struct BodySizeReference {
  std::vector<SizePair> pairs;   // 1..kMaxSizePairs, most rigid first
  double reference_size_mm = 0;  // the sum of the pairs' reference lengths
  // True when no two markers keep their distance over the takes (a sparse set) and the
  // pairs are instead those that hold still over every calibration: the measure then
  // assumes the visitor stands for the calibration as the training users did.
  bool from_standing_pose = false;
};

// Training: the size pairs of these takes (one marker layout; each pair seen in half
// of every take's frames), at most kMaxSizePairs, most rigid first and no marker in
// more than two of them (so the pairs spread over the body); each pair's reference
// length is the mean over takes of its median length in the take's calibration
// frames. Without any such pair (a sparse set), the pairs whose distance holds within
// kMaxSizePairVariation over each take's calibration frames serve instead
// (from_standing_pose). Throws std::invalid_argument when the takes are empty, of other
// layouts, or have no size pair of either kind. Offline (allocates).
BodySizeReference choose_body_size_reference(const std::vector<const Recording*>& takes);

// The measure over the first kCalibrationSeconds of a take (all of it when shorter);
// NaN when it fails. Offline (allocates).
double body_size_mm(const Recording& take, std::span<const SizePair> pairs, double reference_size_mm);
double body_size_mm(const Recording& take, const Tables& tables);

}  // namespace kata
