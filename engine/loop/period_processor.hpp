#pragma once
// What the control loop does with each period: given the newest frame (or none) it
// decides the pose to send and, sometimes, a move event. The control loop owns timing,
// queues and the link; a processor owns the method's state. The engine's default is
// StepProcessor (one frame step for one user); the kiosk (engine/kiosk) is another.
//
// What an implementation must keep: process() runs on the control thread once per
// period and never allocates, throws, locks or blocks. One pose is sent every period.
#include <cstdint>

#include "engine/core/frame.hpp"
#include "engine/runtime/frame_step.hpp"
#include "engine/runtime/move_detector.hpp"
#include "engine/runtime/move_event.hpp"
#include "engine/runtime/pose_output.hpp"

namespace kata {

struct PeriodInput {
  const Frame* frame = nullptr;  // the newest frame since the last period; nullptr: none arrived
  std::int64_t now_ns = 0;       // the loop clock when the period was served
  bool button_pressed = false;   // the start/mode button went down since the last period
};

struct PeriodResult {
  PoseOutput pose;         // sent this period
  bool has_event = false;  // a move completed: `event` is sent after the pose packet
  MoveEvent event;
};

class PeriodProcessor {
 public:
  virtual ~PeriodProcessor() = default;
  // `out` arrives default-constructed. Control thread only; see above.
  virtual void process(const PeriodInput& in, PeriodResult& out) noexcept = 0;
};

// One period of one user's frame step and move detector, the semantics StepProcessor
// and the kiosk's PLAY mode share: a frame is stepped (its pose into out.pose and
// last_pose) and observed by the detector; a period without a frame repeats last_pose
// flagged kPoseNoInput (without kPoseSwitched), so the display holds it; then at most
// one queued move event is taken into out.has_event/out.event. The detector must be
// bound to the step's tables. Control thread; no allocation, exception, lock or block.
void step_user_period(FrameStep& step, MoveDetector& detector, const Frame* frame, PoseOutput& last_pose,
                      PeriodResult& out) noexcept;

// One user in front of the system: each frame goes through the frame step and the
// move detector (engine/runtime/move_detector.hpp, over the step's tables); a period
// without a frame repeats the last pose flagged kPoseNoInput (without kPoseSwitched),
// so the display holds it; a button press means a new user (FrameStep::reset and
// MoveDetector::reset). Every period takes at most one queued move event: a primitive
// that completes a whole motion gives its event in that period and the motion's in
// the next (the detector queues both).
class StepProcessor final : public PeriodProcessor {
 public:
  // The step (and its tables) must outlive the processor. Allocates the detector
  // (load time); throws std::invalid_argument for detector parameters out of range.
  explicit StepProcessor(FrameStep& step, const MoveDetectorParams& moves = {});
  void process(const PeriodInput& in, PeriodResult& out) noexcept override;
  const MoveDetector& move_detector() const noexcept { return detector_; }

 private:
  FrameStep& step_;
  MoveDetector detector_;
  PoseOutput last_pose_{};
};

}  // namespace kata
