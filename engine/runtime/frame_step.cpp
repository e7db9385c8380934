#include "engine/runtime/frame_step.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>

#include "engine/runtime/motion_course.hpp"
#include "engine/runtime/user_coordinates.hpp"

namespace kata {

struct FrameStep::State {
  const Tables& tables;
  std::unique_ptr<Recogniser> recogniser;
  std::unique_ptr<Retriever> retriever;
  bool pattern_floor = true;  // FrameStepParams::pattern_floor
  double scale = 1.0;
  bool scale_fixed = false;  // set_coordinate_scale was called: no calibration
  bool calibrated = false;
  double body_size_mm = std::numeric_limits<double>::quiet_NaN();
  BodySizeCalibration calibration;
  std::array<double, 3 * kMaxMarkers> coordinates{};
  // What was shown last: a frame without usable input or without a usable estimate
  // holds it (without kPoseValid), so the display has something to keep showing.
  PoseOutput last;
  // The pattern floor lifted `last` above the frame its retrieval gave: it holds there
  // until the retrieval passes it (FrameStep::step).
  bool last_lifted = false;
  // The actor frame the recogniser's matched reference frame stood for at the last
  // frame, when it named the primitive shown (else kNoPatternFrame): how fast the
  // pattern moves, which bounds how fast the actor may run ahead of it.
  static constexpr std::uint32_t kNoPatternFrame = 0xFFFFFFFFu;
  std::uint32_t last_pattern_frame = kNoPatternFrame;
  StepEvidence evidence;  // FrameStep::evidence
  // Keeps what this frame shows for the next one, and returns it.
  PoseOutput show(const PoseOutput& out, bool lifted = false, std::uint32_t pattern_frame = kNoPatternFrame) noexcept {
    last = out;
    last_lifted = lifted;
    last_pattern_frame = pattern_frame;
    return out;
  }
  // The motion recognised at the last frame that had input (kNoMotion before any):
  // kPoseSwitched marks a change of it.
  std::uint16_t recognised_motion = kNoMotion;
  // Where the user is in the recognised motion: which side of a move, or inside which
  // primitive (engine/runtime/motion_course.hpp).
  MotionCourse course;
  // This frame's estimate (NaN: none), the subset it came from, and progress, per
  // primitive of the recognised motion.
  std::array<double, kMaxPrimitivesPerMotion> estimates{};
  std::array<unsigned, kMaxPrimitivesPerMotion> masks{};
  std::array<double, kMaxPrimitivesPerMotion> progress{};

  State(const Tables& t, const FrameStepParams& params)
      : tables(t),
        recogniser(make_recogniser(t, params.recogniser)),
        retriever(make_retriever(t, params.retriever)),
        pattern_floor(params.pattern_floor),
        calibration(t, static_cast<std::size_t>(std::max(1.0, std::round(t.rate_hz * kCalibrationSeconds)))),
        course(t, params.pattern_floor) {}

  // Feeds the calibration until it succeeds; a failed one starts over.
  void calibrate(const Frame& frame) noexcept {
    if (scale_fixed || calibrated || !calibration.add(frame) || !calibration.full()) return;
    const double size = calibration.body_size_mm();
    const double factor = kata::coordinate_scale(tables, size);
    if (std::isfinite(factor) && factor > 0.0) {
      scale = factor;
      body_size_mm = size;
      calibrated = true;
    } else {
      calibration.reset();
    }
  }
};

FrameStep::FrameStep(const Tables& tables, const FrameStepParams& params) {
  if (tables.user_markers.empty() || tables.user_markers.size() > kMaxMarkers) {
    throw std::invalid_argument("frame step: the tables have " + std::to_string(tables.user_markers.size()) +
                                " user markers; 1.." + std::to_string(kMaxMarkers) + " are supported");
  }
  state_ = std::make_unique<State>(tables, params);
}

FrameStep::~FrameStep() = default;

void FrameStep::set_coordinate_scale(double scale) noexcept {
  // A scale that is not a positive finite number would turn every coordinate into
  // garbage: keep the previous one (calibration reports its own errors).
  if (std::isfinite(scale) && scale > 0.0) {
    state_->scale = scale;
    state_->scale_fixed = true;
    state_->calibrated = false;
    state_->body_size_mm = std::numeric_limits<double>::quiet_NaN();
  }
}

const Tables& FrameStep::tables() const noexcept { return state_->tables; }
double FrameStep::coordinate_scale() const noexcept { return state_->scale; }
double FrameStep::body_size_mm() const noexcept { return state_->body_size_mm; }
bool FrameStep::calibrated() const noexcept { return state_->calibrated; }
const StepEvidence& FrameStep::evidence() const noexcept { return state_->evidence; }

void FrameStep::reset() noexcept {
  state_->recogniser->reset();
  state_->retriever->reset();
  state_->show(PoseOutput{});
  state_->evidence = StepEvidence{};
  state_->recognised_motion = kNoMotion;
  state_->course.reset();
  if (!state_->scale_fixed) {
    state_->scale = 1.0;
    state_->calibrated = false;
    state_->body_size_mm = std::numeric_limits<double>::quiet_NaN();
    state_->calibration.reset();
  }
}

PoseOutput FrameStep::step(const Frame& frame) noexcept {
  State& s = *state_;
  const Tables& tables = s.tables;
  s.evidence = StepEvidence{};
  // Until proven otherwise this period holds the last output, flagged as having no input.
  PoseOutput out = s.last;
  out.flags = kPoseNoInput;
  out.capture_time_ns = frame.capture_time_ns;
  out.input_sequence = frame.sequence;

  const std::size_t markers = tables.user_markers.size();
  if (frame.marker_count != markers) return out;
  s.calibrate(frame);

  const std::span<double> coordinates(s.coordinates.data(), 3 * markers);
  root_relative_coordinates(frame, tables.user_root_markers, s.scale, coordinates);
  bool any_valid = false;
  for (std::size_t m = 0; m < markers && !any_valid; ++m) any_valid = std::isfinite(coordinates[3 * m]);
  // Every marker invalid, or no root marker to measure from: nothing to recognise or
  // estimate, and the recognisers' contract keeps their decision unchanged.
  if (!any_valid) return out;

  const Recognition recognition = s.recogniser->step(coordinates);
  if (!recognition.valid) {
    // The recogniser has not decided yet (e.g. One Pass DP within its lag): input, no answer.
    out.flags = 0;
    return out;
  }
  const std::uint16_t motion = recognition.primitive.motion;
  std::uint16_t primitive_index = recognition.primitive.primitive;
  std::uint8_t flags = 0;
  if (s.recognised_motion != kNoMotion && s.recognised_motion != motion) flags |= kPoseSwitched;
  s.recognised_motion = motion;

  // The regression of exactly the selected variables that are visible: the estimate
  // (NaN when none is) and which subset gave it.
  const auto estimate = [&](const PrimitiveTable& p, unsigned& mask) {
    mask = 0;
    for (std::size_t i = 0; i < p.variables.size(); ++i) {
      const VariableRef v = p.variables[i];
      if (std::isfinite(coordinates[3 * v.marker + v.axis])) mask |= 1u << i;
    }
    if (mask == 0) return std::numeric_limits<double>::quiet_NaN();
    const SubsetRegression& regression = p.subsets[mask - 1];
    double value = regression.intercept;
    for (std::size_t i = 0; i < p.variables.size(); ++i) {
      if ((mask & (1u << i)) == 0) continue;
      const VariableRef v = p.variables[i];
      value += regression.coefficient[i] * coordinates[3 * v.marker + v.axis];
    }
    return value;
  };
  const std::vector<PrimitiveTable>& primitives = tables.motions[motion].primitives;
  // Every primitive's estimate once: the course weighs them all, and the output uses
  // the one it shows.
  for (std::size_t p = 0; p < primitives.size(); ++p) {
    s.estimates[p] = estimate(primitives[p], s.masks[p]);
    s.progress[p] = progress_of(primitives[p], s.estimates[p]);
  }
  const std::uint32_t last_shown = s.last.motion == motion ? s.last.actor_frame : MotionCourse::kNoFrame;
  // The actor frame the recogniser's matched reference frame was paired with at
  // training, and its place in the primitive (0 at its first frame, 1 at its last).
  const PrimitiveTable& recognised = primitives[primitive_index];
  const std::uint32_t pattern_frame = recognised.reference_actor_frames[std::min<std::size_t>(
      recognition.reference_frame, recognised.reference_actor_frames.size() - 1)];
  const std::uint32_t recognised_span = recognised.actor_end - recognised.actor_start - 1;
  const double matched =
      recognised_span > 0 ? static_cast<double>(pattern_frame - recognised.actor_start) / recognised_span : 0.0;
  s.evidence.recognised_primitive = recognition.primitive.primitive;
  s.evidence.pattern_frame = pattern_frame;
  const CoursePlace place = s.course.step(
      motion, primitive_index, std::span<const double>(s.progress.data(), primitives.size()), matched, last_shown);

  out.motion = motion;
  out.recognition_distance_mm = recognition.distance;
  out.regression_subset = 0;
  if (!place.in_primitive) {
    // A rest: the actor plays on and holds; the primitive reported is the next one, with
    // its live estimate, so that the move detector sees the user leave its start.
    const PrimitiveTable& reported = primitives[place.primitive];
    const unsigned mask = s.masks[place.primitive];
    const double y = s.estimates[place.primitive];
    out.primitive = place.primitive;
    out.actor_frame = place.rest_frame;
    if (std::isfinite(y)) out.estimate = static_cast<float>(y);
    out.score = 0.0f;
    out.regression_subset = static_cast<std::uint8_t>(mask);
    const unsigned all = (1u << reported.variables.size()) - 1u;
    if (mask != all) flags |= kPoseDegraded;
    out.flags = static_cast<std::uint8_t>(flags | kPoseRest | (std::isfinite(y) ? kPoseValid : 0));
    return s.show(out);
  }
  primitive_index = place.primitive;
  const unsigned mask = s.masks[primitive_index];
  const PrimitiveTable& primitive = primitives[primitive_index];
  const double y = s.estimates[primitive_index];
  const unsigned all = (1u << primitive.variables.size()) - 1u;
  if (mask != all) flags |= kPoseDegraded;

  out.primitive = primitive_index;
  // The output before showed a frame of this primitive (not a rest of its motion).
  const bool shown_here =
      s.last.motion == motion && s.last.primitive == primitive_index && (s.last.flags & kPoseRest) == 0;
  if (mask == 0) {
    // No selected variable visible: no estimate. Hold the frame shown before when it
    // belongs to this primitive, else show the primitive's first frame; not valid.
    if (!shown_here) {
      out.actor_frame = primitive.actor_start;
      out.estimate = primitive.objective.front();
      out.score = 0.0f;
    }
    out.flags = flags;
    return s.show(out);
  }
  if (!std::isfinite(y)) {
    // Only a coordinate of absurd magnitude can get here (the frame caps them at
    // kMaxCoordinateMm); treat it as no estimate rather than retrieve with it.
    out.flags = static_cast<std::uint8_t>(flags | kPoseDegraded);
    return s.show(out);
  }
  // The frame is retrieved from the estimate as the course counts it: from where the
  // user began the primitive (motion_course.hpp), or at its start where the course does
  // not believe the estimate and the pattern floor leads. The output reports the
  // regression's own estimate, y^, as it always has.
  const double first = primitive.objective.front(), last = primitive.objective.back();
  const double y_from_start =
      place.pattern_led ? first
      : place.start_progress == 0.0
          ? y
          : first + relative_progress(s.progress[primitive_index], place.start_progress) * (last - first);
  const Retrieval retrieval = s.retriever->retrieve(motion, primitive_index, y_from_start);
  out.actor_frame = retrieval.actor_frame;
  s.evidence.retrieved_frame = retrieval.actor_frame;
  const bool named_here = recognition.primitive.primitive == primitive_index;
  if (s.pattern_floor && named_here) {
    // The recogniser's own evidence of how far the user is: the actor frame paired
    // with the reference frame their pose matches. A regression that does not carry
    // to this take or person flattens (its estimate stops rising while the user goes
    // on); the actor is then shown no earlier than the pattern says. The floor moves
    // the actor on by at most one frame per step beyond what it would show anyway (the
    // retrieved frame, or the one shown before in this primitive): a pose that
    // resembles a later reference frame must not make the animation jump.
    const std::uint32_t reached = shown_here ? std::max(s.last.actor_frame, out.actor_frame) : out.actor_frame;
    out.actor_frame = std::max(out.actor_frame, std::min(pattern_frame, reached + 1));
  }
  // A frame the floor lifted holds until the retrieval passes it, also when the
  // recogniser's match falls back or names another primitive: the floor may move the
  // actor on, never make it go back.
  if (s.pattern_floor && shown_here && s.last_lifted) out.actor_frame = std::max(out.actor_frame, s.last.actor_frame);
  if (s.pattern_floor && shown_here && named_here && s.last_pattern_frame != State::kNoPatternFrame) {
    // The same evidence bounds the other side: ahead of the matched pattern frame the
    // actor goes no faster than the pattern moves, and a frame per step (the actor's own
    // tempo) while the pattern stands or falls back (a recogniser that lags or sticks
    // among frames that look alike). A regression that does not carry can also race (a
    // way back whose estimate crosses the primitive in a third of its frames); the
    // pattern frame itself, and the frame shown before, stay reachable.
    const std::int64_t moved = static_cast<std::int64_t>(pattern_frame) - s.last_pattern_frame;
    const std::int64_t fastest = s.last.actor_frame + std::max<std::int64_t>(1, moved);
    const auto limit = static_cast<std::uint32_t>(std::max<std::int64_t>(fastest, pattern_frame));
    out.actor_frame = std::min(out.actor_frame, limit);
  }
  const bool lifted = out.actor_frame > retrieval.actor_frame;
  out.estimate = static_cast<float>(y);
  out.score = retrieval.score;
  out.flags = static_cast<std::uint8_t>(flags | kPoseValid);
  out.regression_subset = static_cast<std::uint8_t>(mask);
  return s.show(out, lifted, named_here ? pattern_frame : State::kNoPatternFrame);
}

}  // namespace kata
