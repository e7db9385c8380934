#include "engine/runtime/step_work.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace kata {

namespace {

// The frames the step is timed on: each reference frame of each primitive of each
// motion as a live frame would carry it. The patterns are root-relative at the
// reference size, which a frame's positions may be: the step makes them root-relative
// again (a shift by the root's own, nearly zero, position).
std::vector<Frame> reference_frames_of(const Tables& tables) {
  const std::size_t markers = tables.user_markers.size();
  std::vector<Frame> frames;
  for (const MotionTable& motion : tables.motions) {
    for (const PrimitiveTable& primitive : motion.primitives) {
      for (std::uint32_t r = 0; r < primitive.reference_frames; ++r) {
        Frame frame;
        frame.marker_count = static_cast<std::uint16_t>(markers);
        for (std::size_t m = 0; m < markers; ++m) {
          const float* at = &primitive.reference[(r * markers + m) * 3];
          frame.set_marker(m, Vec3f(at[0], at[1], at[2]));
        }
        frames.push_back(frame);
      }
    }
  }
  return frames;
}

std::string microseconds(std::int64_t ns) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g us", static_cast<double>(ns) / 1000.0);
  return text;
}

}  // namespace

StepWork measure_step_work(const Tables& tables, const FrameStepParams& params, Clock& clock, std::size_t steps) {
  StepWork work;
  const std::vector<Frame> frames = reference_frames_of(tables);
  if (frames.empty() || steps == 0) return work;
  FrameStep step(tables, params);
  std::vector<std::int64_t> took;
  took.reserve(steps);
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / tables.rate_hz));
  for (std::size_t i = 0; i < steps; ++i) {
    Frame frame = frames[i % frames.size()];
    frame.sequence = i;
    frame.capture_time_ns = static_cast<std::int64_t>(i) * period_ns;
    const std::int64_t start = clock.now_ns();
    step.step(frame);
    took.push_back(clock.now_ns() - start);
  }
  std::sort(took.begin(), took.end());
  const auto at = [&](double q) { return took[static_cast<std::size_t>(q * static_cast<double>(took.size() - 1))]; };
  work.steps = took.size();
  work.median_ns = at(0.5);
  work.p90_ns = at(0.9);
  work.max_ns = took.back();
  return work;
}

std::string step_work_text(const StepWork& work) {
  return "median " + microseconds(work.median_ns) + ", p90 " + microseconds(work.p90_ns) + ", max " +
         microseconds(work.max_ns) + " over " + std::to_string(work.steps) + " steps";
}

std::string step_work_problem(const StepWork& work, std::int64_t period_ns) {
  if (period_ns <= 0 || work.steps == 0) return {};
  const double share = static_cast<double>(work.p90_ns) / static_cast<double>(period_ns);
  if (share <= kMaxStepShareOfPeriod) return {};
  char text[64];
  std::snprintf(text, sizeof text, "%.0f %%", 100.0 * share);
  return "the frame step's p90 is " + std::string(text) + " of the " + microseconds(period_ns) + " period (" +
         step_work_text(work) + "; at most " + std::to_string(static_cast<int>(100 * kMaxStepShareOfPeriod)) +
         " % leaves room for the source, the sink and the system): periods will be missed; a lower --rate, or tables "
         "with fewer motions, fit";
}

}  // namespace kata
