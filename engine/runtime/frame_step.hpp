#pragma once
// The run-time method (method sections 7-8) for one live frame: normalise as training
// did, recognise the primitive, estimate the objective from the variables that are
// visible (the precomputed subset regression), retrieve the actor frame. Built once from
// loaded tables; step() never allocates, throws, locks or makes a system call.
#include <memory>

#include "engine/core/frame.hpp"
#include "engine/runtime/pose_output.hpp"
#include "engine/runtime/recogniser.hpp"
#include "engine/runtime/retriever.hpp"
#include "engine/tables/tables.hpp"

namespace kata {

struct FrameStepParams {
  RecogniserParams recogniser;
  RetrieverParams retriever;
  // Inside a primitive that the recogniser names, never show an actor frame earlier
  // than the one its matched reference frame stands for, and run ahead of it no faster
  // than it moves, or a frame per step while it stands (docs/method.md section 7, "The
  // pattern as a floor"; kata's, the paper retrieves by the regression alone). Off: the
  // paper's retrieval, for comparing the two.
  bool pattern_floor = true;
};

// What the step weighed at its last frame, beside what it showed (kata eval --out; for
// reading a take frame by frame): the primitive the recogniser named, the actor frame
// its matched reference frame stands for, and the frame the retrieval gave. kNone where
// the step did not get that far (no input, no decision yet), or showed a rest (no
// retrieval).
struct StepEvidence {
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  std::uint32_t recognised_primitive = kNone;
  std::uint32_t pattern_frame = kNone;
  std::uint32_t retrieved_frame = kNone;
};

class FrameStep {
 public:
  // tables must have passed validate_tables (read_tables does) and outlive the step.
  FrameStep(const Tables& tables, const FrameStepParams& params);
  ~FrameStep();
  FrameStep(const FrameStep&) = delete;
  FrameStep& operator=(const FrameStep&) = delete;

  // The tables the step was built from.
  const Tables& tables() const noexcept;

  // Body-size calibration (docs/method.md section 6, "Body size"): the step measures
  // the user's body size over the first kCalibrationSeconds of frames it is given (the
  // visitor stands in front of the system), then applies coordinate_scale(tables, size)
  // to every root-relative coordinate; until then, and while a calibration fails (too
  // few size pairs seen: it starts again with the next frames), the scale is 1. The
  // buffers are sized here; calibrating allocates nothing.
  //
  // set_coordinate_scale fixes the factor instead (tables' body size / the user's) and
  // turns the calibration off; a scale that is not finite and > 0 is ignored.
  void set_coordinate_scale(double scale) noexcept;
  double coordinate_scale() const noexcept;
  // The calibrated body size, mm; NaN until a calibration succeeded (or when fixed).
  double body_size_mm() const noexcept;
  bool calibrated() const noexcept;
  // A new user or sequence: forgets recognition and continuity history and, unless the
  // scale was fixed, calibrates again.
  void reset() noexcept;

  // frame.marker_count must equal tables.user_markers.size(), markers in that order
  // (the source maps labels at open); a frame of any other count yields kPoseNoInput.
  // The flags of the output:
  //  - kPoseValid alone: every selected variable visible, the full regression used;
  //  - kPoseValid | kPoseDegraded: some hidden, the regression of the visible subset used;
  //  - kPoseDegraded alone: the primitive is recognised but none of its variables is
  //    visible: no estimate; the frame shown before is held (the primitive's first frame
  //    when that was another primitive);
  //  - kPoseNoInput alone: wrong marker count, every marker invalid, or no root marker:
  //    nothing recognised or estimated, the output shown before is held;
  //  - 0: input, but the recogniser has not decided yet (One Pass DP within its lag);
  //  - kPoseSwitched, with a recognised primitive (the first three): the recognised motion
  //    differs from the one last recognised (never on the first decision after reset);
  //  - kPoseRest, with the others: the actor frame is one of the motion's rests.
  // Held outputs repeat motion, primitive, actor_frame, estimate and score; capture time
  // and sequence are always the input frame's.
  //
  // Which primitive, or which rest, is shown follows the course of the recognised
  // motion (engine/runtime/motion_course.hpp, docs/method.md section 7): the user goes
  // through the actor's rests and primitives in order, so a user at rest before a move
  // sees the actor's rest before it, never the end of the move that looks alike. Inside
  // a primitive the actor frame is retrieved from its estimate (with the actor frame
  // paired with the recogniser's matched reference frame as a floor and a limit on how
  // fast the actor runs ahead of it, FrameStepParams::pattern_floor); in a rest the output
  // carries kPoseRest (with kPoseValid when the next primitive's estimate exists), the
  // actor frame of the rest, and the primitive that comes next with its estimate.
  PoseOutput step(const Frame& frame) noexcept;
  // Of the last step (all kNone before the first and after reset).
  const StepEvidence& evidence() const noexcept;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace kata
