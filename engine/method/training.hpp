#pragma once
// Training (method sections 5-6, offline): for each motion, segment the actor, choose
// each primitive's objective variable, pair the user's frames with the actor's (sync
// or DTW), select the user's coordinates that predict the objective by stepwise
// regression, and fit every subset of them for occlusions. The result is a Tables
// (engine/tables) that the run time loads, and a report: the paper's Table 1 plus the
// predictive R^2 on takes left out.
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/method/alignment.hpp"
#include "engine/method/objective.hpp"
#include "engine/method/regression.hpp"
#include "engine/method/segmentation.hpp"
#include "engine/tables/tables.hpp"

namespace kata {

enum class PairingProtocol {
  kSync,  // the user imitated the playing actor: same clock, estimated reaction lag
  kDtw,   // independent recordings, aligned by dynamic time warping
};

// A primitive gets at least two variables (the paper advises 2-4): with one, the
// occlusion of its marker would leave the run time no subset regression to fall back on.
inline StepwiseParams training_stepwise_defaults() {
  StepwiseParams p;
  p.min_variables = 2;
  p.cross_take_selection = true;
  return p;
}

inline DtwParams training_dtw_defaults() {
  DtwParams p;
  p.path = DtwPath::kPose;
  p.match_amplitude = true;  // for kPhase
  return p;
}

struct TrainingParams {
  SegmentationParams segmentation;
  ObjectiveParams objective;
  StepwiseParams stepwise = training_stepwise_defaults();
  PairingProtocol pairing = PairingProtocol::kDtw;
  double max_lag_s = 0.6;  // sync: the longest reaction lag considered
  // Pairing by the phase of the motion, not by equal direction changes: users imitate
  // with a smaller range of motion (DtwParams::match_amplitude).
  DtwParams dtw = training_dtw_defaults();
  int alignment_window = 5;  // smoothing of the series the alignment compares (its calibration)
  // A coordinate missing in more than this fraction of a primitive's samples is not a
  // candidate; samples missing any remaining candidate are dropped.
  double max_missing_fraction = 0.1;
  // The user takes' marker grouping (a plan's `groups`); nullopt: the built-in set that
  // fits their labels. The actor's is always the built-in one that fits.
  std::optional<GroupSet> user_groups;
};

// Why training refused (TrainingError::reason): what `kata train --matrix` counts.
enum class TrainingRefusal {
  kDifferentMotion,    // the motion check: a user take does not show the actor's motion
  kCannotAlign,        // a take too short to align, or without the groups alignment needs
  kNoMovingPrimitive,  // the actor recording has no stroke that survives MDPP
  kNoRegression,       // no user coordinate predicts a primitive's objective
  kNoBodySize,         // a user take's calibration second measures no body size
  kBadInput,           // layouts, rates, counts: the recordings cannot be trained together
};
const char* refusal_name(TrainingRefusal reason);  // "different motion", ...

class TrainingError : public std::runtime_error {
 public:
  TrainingError(TrainingRefusal reason, const std::string& what) : std::runtime_error(what), reason_(reason) {}
  TrainingRefusal reason() const { return reason_; }

 private:
  TrainingRefusal reason_;
};

struct TrainingMotion {
  std::string name;
  Recording actor;               // at the training rate
  std::vector<Recording> users;  // takes of the user(s), at the training rate, one layout
};

struct PrimitiveReport {
  std::size_t start = 0, end = 0;  // actor frames
  std::string defining_group, objective_group, objective_how;
  double objective_range_mm = 0, objective_monotonicity = 0;
  std::vector<std::string> variables;  // e.g. "RFIN.y"
  double r2 = 0, adjusted_r2 = 0, residual_sd = 0;
  // Mean over takes of the R^2 on a take left out of training (NaN with one take).
  double predictive_r2 = std::numeric_limits<double>::quiet_NaN();
  std::size_t samples = 0, candidates = 0, screened_in = 0;
  // Frames of the neighbours on each side whose pairs were added because the user
  // frames paired with the primitive itself were too few to fit on (0: none needed).
  std::size_t widened_by = 0;
  // The recognition pattern: user frames reference_user_frames of user take
  // reference_take, in order (PrimitiveTable::reference holds their coordinates and
  // reference_actor_frames the actor frames they were paired with).
  std::size_t reference_take = 0;
  std::vector<std::size_t> reference_user_frames;
  std::vector<std::string> steps;
};

struct MotionReport {
  std::string name;
  std::size_t actor_frames = 0;
  std::vector<std::size_t> split_points;
  std::vector<double> alignment_cost;        // per user take
  std::vector<MotionEvidence> motion_check;  // per user take: the evidence of the motion check
  std::vector<double> lag_frames;            // per user take (sync)
  std::vector<PrimitiveReport> primitives;
};

// How training read the user's markers (docs/method.md section 2.1).
struct UserMarkerReport {
  std::string grouping;                  // the set's name: a built-in one, "plan", or "found" (from the data)
  GroupSet groups;                       // the parts as training resolved them, by the users' labels
  std::vector<std::string> parts;        // the parts present
  std::string root;                      // the part whose mean is the coordinates' origin
  std::size_t size_pairs = 0;            // the body size's pairs
  bool size_from_standing_pose = false;  // no rigid pair: the pairs held while standing (BodySizeReference)
};

struct TrainingResult {
  Tables tables;
  std::vector<MotionReport> motions;
  UserMarkerReport user;
};

// Throws TrainingError, whose reason() says why and whose message says what, which
// motion and which take.
TrainingResult train(const std::vector<TrainingMotion>& motions, const TrainingParams& params);

// The candidates of one user frame: every user marker's coordinates relative to the
// root (mean of the root markers) times `scale` (coordinate_scale of the take's body
// size), [marker * 3 + axis], mm; NaN where the marker or the root is invalid. The
// Recording form of engine/runtime/user_coordinates.hpp's, which the run time calls.
void root_relative_coordinates(const Recording& user, std::size_t frame, const std::vector<std::size_t>& root_markers,
                               Eigen::Ref<Eigen::VectorXd> out, double scale = 1.0);

// root_markers as the u16 indices Tables and the calibration take.
std::vector<std::uint16_t> as_marker_indices(const std::vector<std::size_t>& markers);

}  // namespace kata
