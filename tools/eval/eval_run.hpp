#pragma once
// The evaluation `kata eval` runs, as a library so that tests measure through the same
// code: the frame step run over recordings played one after another, as the engine
// would run it (one step per frame at the tables' rate, no reset between plays), once
// for every recogniser x retrieval rule, scored against what is known to be true.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/runtime/frame_step.hpp"
#include "engine/runtime/pose_output.hpp"
#include "engine/runtime/recognition_metrics.hpp"
#include "engine/tables/tables.hpp"

namespace kata::cli {

inline constexpr std::array<RecogniserKind, 3> kEvalRecognisers = {RecogniserKind::kInstant, RecogniserKind::kOnePassDp,
                                                                   RecogniserKind::kSmoothed};
inline constexpr std::array<RetrieverKind, 3> kEvalRetrievers = {RetrieverKind::kNearest, RetrieverKind::kPq,
                                                                 RetrieverKind::kPredicted};

// One recording played to the step.
struct EvalPlay {
  std::string name;  // for reports: the file
  // At the tables' rate, with exactly the tables' user markers in their order
  // (prepare_play makes it so).
  Recording recording;
  int motion = -1;  // the true motion (index into Tables::motions), -1 unknown
  // Per frame of `recording`: the true actor frame (fractional, at the tables' rate) of
  // `motion`; < 0 where none. Empty: no ground truth.
  std::vector<double> truth;
};

// The recording resampled to the tables' rate and reduced to the tables' user markers,
// matched by label. Throws std::invalid_argument "<name>: no marker 'L' ..." naming the
// first user marker of the tables the recording lacks.
// `look_for`: the recording's names for the tables' user markers, one each (a
// --marker-map applied: tools/run/marker_map); empty: the tables' own names.
Recording prepare_play(const Tables& tables, const Recording& recording, const std::string& name,
                       const std::vector<std::string>& look_for = {});

// A truth series as `kata synth --truth` writes it (per frame of a user recording at
// rate_hz, the actor frame at rate_hz too: the synthetic user has the actor's rate),
// brought to the tables' rate: frames resampled by linear interpolation (a frame between
// a known and an unknown one is unknown), actor frame numbers scaled by
// tables_rate_hz / rate_hz. `frames`: the length of the resampled recording.
std::vector<double> resample_truth(const std::vector<double>& truth, double rate_hz, double tables_rate_hz,
                                   std::size_t frames);

// Parses the truth `kata synth --truth` writes: the header `user_frame,actor_frame` (or
// `frame,actor_frame`, the same columns, as the HDM05 truth files name them), then
// one row per frame, user frames 0, 1, 2, ... in order, actor frame a number (-1: none).
// Throws InputError naming the file and line.
std::vector<double> parse_truth(std::string_view text, const std::string& file);
std::vector<double> read_truth(const std::string& path);

struct EvalParams {
  FrameStepParams selected;  // the pair whose outputs are kept (the CSV) and timed
  double noise_mm = 0.0;     // Gaussian noise added to every valid coordinate (sd, mm)
  std::uint32_t seed = 1;    // of the noise; the same noise for every run
  // FrameStep::set_coordinate_scale; 0 = calibrate as the engine does: the frame step
  // measures the body size over its first kCalibrationSeconds of input.
  double coordinate_scale = 0.0;
  // Each play starts with a reset step (FrameStep::reset: a new visitor, calibrated
  // again unless the scale is given), as a truth that starts at the take's first frame
  // assumes; false: the plays follow one another as one visitor's.
  bool reset_each_play = false;
};

// Marker jump between consecutive output frames: for two consecutive input frames whose
// outputs are both valid and of the same motion, the mean over the actor markers valid
// in both actor frames of the distance each moved (mm). A backward jump: the same motion
// and primitive, and an actor frame below the previous one. The jumps where the
// recognised primitive changes (the recogniser's doing, not the retrieval rule's) are
// included in mean and max, and are also left out of the *_within_primitive maximum.
struct ContinuityScore {
  std::size_t pairs = 0;
  double mean_jump_mm = 0.0;
  double max_jump_mm = 0.0;
  std::size_t backward_jumps = 0;
  double max_jump_within_primitive_mm = 0.0;
  std::size_t primitive_changes = 0;  // pairs whose primitive differs
};

// Over every frame with a true actor frame (the whole take, rests included), what the
// display shows against the truth:
//  - frame error: |output actor frame - true actor frame|;
//  - pose error: actor_pose_distance_mm (engine/tables/actor_pose.hpp) between the
//    actor frame shown and the true one: the mean marker distance, each pose centred on
//    the mean of its markers (mm); two frames that look alike count as alike, which a
//    frame difference does not (every rest frame looks like the others).
// A frame counts as shown once the step has shown anything (held outputs included);
// frames where the output is of another motion, or where nothing was shown yet, are
// counted apart, not scored.
struct FrameErrorScore {
  std::size_t frames = 0;
  double median = 0.0, p90 = 0.0, max = 0.0;                          // frame error, frames
  double pose_median_mm = 0.0, pose_p90_mm = 0.0, pose_max_mm = 0.0;  // pose error
  std::size_t wrong_motion_frames = 0;
  std::size_t no_output_frames = 0;
  std::vector<double> errors;          // per scored frame, in frame order
  std::vector<double> pose_errors_mm;  // per scored frame whose poses share a valid marker
};

struct ComputeTime {
  double p50_us = 0.0, p99_us = 0.0, max_us = 0.0;  // steady clock around step()
};

struct EvalRun {
  RecogniserKind recogniser{};
  RetrieverKind retriever{};
  ContinuityScore continuity;
  std::optional<FrameErrorScore> frame_error;  // when truth is given
  ComputeTime compute;
  std::uint64_t allocations = 0;  // inside step() over the run
};

struct EvalReport {
  std::size_t frames = 0;
  std::vector<std::size_t> play_first_frame;  // per play
  std::vector<int> true_motion;               // per frame, -1 unknown
  std::vector<double> truth;                  // per frame, < 0 unknown; empty without truth
  // runs[recogniser][retriever], in the order of kEvalRecognisers / kEvalRetrievers.
  std::array<std::array<EvalRun, 3>, 3> runs;
  // Per recogniser (with the selected retrieval rule), when every frame's true motion
  // is known: engine/runtime/recognition_metrics.hpp's scores, its switch windows
  // taken from the noise-free input.
  std::optional<std::array<RecognitionScore, 3>> recognition;
  std::vector<PoseOutput> outputs;     // per frame, of the selected pair
  std::vector<StepEvidence> evidence;  // per frame, of the selected pair: what its step weighed
  // false: this build cannot count every allocation (a sanitizer build counts operator
  // new alone), so the runs' allocations are not reported.
  bool allocations_counted = false;
  double body_size_mm = 0.0;      // the steps' calibration (NaN: failed, or --scale given)
  double coordinate_scale = 1.0;  // the factor the steps applied after calibration

  const EvalRun& run(RecogniserKind recogniser, RetrieverKind retriever) const;
  const EvalRun& selected(const EvalParams& params) const;
};

// Runs the nine recogniser x retriever pairs over the plays in order; each frame step
// calibrates the body size on its first second of input as the engine does (unless
// params.coordinate_scale is given). Throws std::invalid_argument for plays that do not
// fit the tables (prepare_play not applied, a truth of the wrong length, a motion out of
// range).
EvalReport evaluate(const Tables& tables, const std::vector<EvalPlay>& plays, const EvalParams& params);

// The selected pair alone over the plays, each frame given to a fresh step exactly as
// evaluate() gives it (the same input, noise and calibration), for what needs the
// outputs but no scores (`kata render`). Throws as evaluate() for plays that do not fit.
struct StepOutputs {
  std::vector<PoseOutput> outputs;     // per frame of the plays, in order
  std::vector<StepEvidence> evidence;  // per frame, what the step weighed (FrameStep::evidence)
  double body_size_mm = 0.0;           // NaN: calibration failed, or the scale was given
  double coordinate_scale = 1.0;
};
StepOutputs run_selected_step(const Tables& tables, const std::vector<EvalPlay>& plays, const EvalParams& params);

std::size_t recogniser_index(RecogniserKind kind);
std::size_t retriever_index(RetrieverKind kind);

}  // namespace kata::cli
