#include "engine/loop/period_processor.hpp"

namespace kata {

void step_user_period(FrameStep& step, MoveDetector& detector, const Frame* frame, PoseOutput& last_pose,
                      PeriodResult& out) noexcept {
  if (frame != nullptr) {
    out.pose = step.step(*frame);
    detector.observe(out.pose, *frame);
    last_pose = out.pose;
  } else {
    out.pose = last_pose;
    out.pose.flags = static_cast<std::uint8_t>((out.pose.flags & ~kPoseSwitched) | kPoseNoInput);
  }
  out.has_event = detector.next_event(out.event);
}

StepProcessor::StepProcessor(FrameStep& step, const MoveDetectorParams& moves)
    : step_(step), detector_(step.tables(), moves) {}

void StepProcessor::process(const PeriodInput& in, PeriodResult& out) noexcept {
  if (in.button_pressed) {
    step_.reset();
    detector_.reset();
  }
  step_user_period(step_, detector_, in.frame, last_pose_, out);
}

}  // namespace kata
