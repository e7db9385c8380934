#include "engine/loop/period_processor.hpp"

namespace kata {

StepProcessor::StepProcessor(FrameStep& step, const MoveDetectorParams& moves)
    : step_(step), detector_(step.tables(), moves) {}

void StepProcessor::process(const PeriodInput& in, PeriodResult& out) noexcept {
  if (in.button_pressed) {
    step_.reset();
    detector_.reset();
  }
  if (in.frame != nullptr) {
    out.pose = step_.step(*in.frame);
    detector_.observe(out.pose, *in.frame);
    last_pose_ = out.pose;
  } else {
    out.pose = last_pose_;
    out.pose.flags = static_cast<std::uint8_t>((out.pose.flags & ~kPoseSwitched) | kPoseNoInput);
  }
  out.has_event = detector_.next_event(out.event);
}

}  // namespace kata
