#include "engine/runtime/frame_step.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>

#include "engine/method/user_coordinates.hpp"

namespace kata {

namespace {

// "Past the end" (FrameStep::step): the estimate counts as having started through a
// primitive once it was below this fraction of the primitive's last objective.
constexpr double kTraversalStartFraction = 0.25;

}  // namespace

struct FrameStep::State {
  const Tables& tables;
  std::unique_ptr<Recogniser> recogniser;
  std::unique_ptr<Retriever> retriever;
  double scale = 1.0;
  bool scale_fixed = false;  // set_coordinate_scale was called: no calibration
  bool calibrated = false;
  double body_size_mm = std::numeric_limits<double>::quiet_NaN();
  BodySizeCalibration calibration;
  std::array<double, 3 * kMaxMarkers> coordinates{};
  // What was shown last: a frame without usable input or without a usable estimate
  // holds it (without kPoseValid), so the display has something to keep showing.
  PoseOutput last;
  // The motion recognised at the last frame that had input (kNoMotion before any):
  // kPoseSwitched marks a change of it.
  std::uint16_t recognised_motion = kNoMotion;
  // The end of a primitive passed (FrameStep::step, "past the end"): the primitive
  // recognised last, and how its estimate has run since it was recognised.
  std::uint16_t traversed_motion = kNoMotion, traversed_primitive = 0;
  bool traversal_started = false;  // the estimate was in the primitive's first part
  bool beyond_end = false;         // ... then at or beyond the primitive's last objective
  bool past_end = false;           // ... then back below it: the next primitive is shown

  State(const Tables& t, const FrameStepParams& params)
      : tables(t),
        recogniser(make_recogniser(t, params.recogniser)),
        retriever(make_retriever(t, params.retriever)),
        calibration(t, static_cast<std::size_t>(std::max(1.0, std::round(t.rate_hz * kCalibrationSeconds)))) {}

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

void FrameStep::reset() noexcept {
  state_->recogniser->reset();
  state_->retriever->reset();
  state_->last = PoseOutput{};
  state_->recognised_motion = kNoMotion;
  state_->traversed_motion = kNoMotion;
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
  unsigned mask = 0;
  double y = estimate(tables.motions[motion].primitives[primitive_index], mask);

  // Past the end: a primitive's objective only grows through it (the travel of a group
  // from the primitive's start), so an estimate that rose through the primitive, from
  // its first part to at or beyond its last frame's objective, and then fell back below
  // that, says the user has passed the primitive's end and is on the way back: in the
  // next primitive of the motion when its actor frames follow on. The recogniser's
  // paths, which remember about 20 frames, see that late when the user slows at the
  // turn (a front kick's leg held out). Shown until the recogniser's primitive changes
  // or the estimate is back in the primitive's first part (a repetition of it).
  if (s.traversed_motion != motion || s.traversed_primitive != primitive_index) {
    s.traversed_motion = motion;
    s.traversed_primitive = primitive_index;
    s.traversal_started = s.beyond_end = s.past_end = false;
  }
  const std::vector<PrimitiveTable>& primitives = tables.motions[motion].primitives;
  if (primitive_index + 1u < primitives.size() &&
      primitives[primitive_index + 1u].actor_start == primitives[primitive_index].actor_end && std::isfinite(y)) {
    const PrimitiveTable& p = primitives[primitive_index];
    const double end_objective = static_cast<double>(p.objective[p.by_objective.back() - p.actor_start]);
    if (y < kTraversalStartFraction * end_objective) {
      s.traversal_started = true;
      s.beyond_end = s.past_end = false;
    } else if (s.traversal_started && y >= end_objective) {
      s.beyond_end = true;
    } else if (s.beyond_end && y < end_objective) {
      s.past_end = true;
    }
  }
  if (s.past_end) {
    ++primitive_index;
    y = estimate(primitives[primitive_index], mask);
  }
  const PrimitiveTable& primitive = primitives[primitive_index];
  const unsigned all = (1u << primitive.variables.size()) - 1u;
  if (mask != all) flags |= kPoseDegraded;

  out.motion = motion;
  out.primitive = primitive_index;
  out.recognition_distance_mm = recognition.distance;
  out.regression_subset = 0;
  if (mask == 0) {
    // No selected variable visible: no estimate. Hold the frame shown before when it
    // belongs to this primitive, else show the primitive's first frame; not valid.
    if (s.last.motion != motion || s.last.primitive != primitive_index) {
      out.actor_frame = primitive.actor_start;
      out.estimate = primitive.objective.front();
      out.score = 0.0f;
    }
    out.flags = flags;
    s.last = out;
    return out;
  }
  if (!std::isfinite(y)) {
    // Only a coordinate of absurd magnitude can get here (the frame caps them at
    // kMaxCoordinateMm); treat it as no estimate rather than retrieve with it.
    out.flags = static_cast<std::uint8_t>(flags | kPoseDegraded);
    s.last = out;
    return out;
  }
  const Retrieval retrieval = s.retriever->retrieve(motion, primitive_index, y);
  out.actor_frame = retrieval.actor_frame;
  out.estimate = static_cast<float>(y);
  out.score = retrieval.score;
  out.flags = static_cast<std::uint8_t>(flags | kPoseValid);
  out.regression_subset = static_cast<std::uint8_t>(mask);
  s.last = out;
  return out;
}

}  // namespace kata
