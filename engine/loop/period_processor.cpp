#include "engine/loop/period_processor.hpp"

namespace kata {

void StepProcessor::process(const PeriodInput& in, PeriodResult& out) noexcept {
  if (in.button_pressed) step_.reset();
  if (in.frame != nullptr) {
    out.pose = step_.step(*in.frame);
    last_pose_ = out.pose;
    return;
  }
  out.pose = last_pose_;
  out.pose.flags = static_cast<std::uint8_t>((out.pose.flags & ~kPoseSwitched) | kPoseNoInput);
}

}  // namespace kata
