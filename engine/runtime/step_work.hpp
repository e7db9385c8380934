#pragma once
// The frame step's work, measured when the tables load, against the control period.
// The step's cost grows with the tables (every reference frame of every motion is
// compared at every frame, docs/benchmarks.md, "Growth with motions, reference frames
// and markers"), so tables trained for a desktop may not fit a kiosk's CPU at 30 Hz, or
// any CPU at 1 kHz. kata run measures a step of its own over the tables' own reference
// poses before the loop starts and says what it found, and warns when the step would
// take much of the period: a missed deadline then is the tables' doing, not the
// system's.
//
// Offline (before the loop starts): allocates, and takes as long as `steps` steps.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/ports/clock.hpp"
#include "engine/runtime/frame_step.hpp"
#include "engine/tables/tables.hpp"

namespace kata {

struct StepWork {
  std::size_t steps = 0;
  std::int64_t median_ns = 0;
  std::int64_t p90_ns = 0;  // what the check compares: a rare spike of the system is not the step's work
  std::int64_t max_ns = 0;
};

// Runs a FrameStep of its own (params as the loop's) over `steps` frames made of the
// tables' reference poses (every primitive's pattern in turn, at the reference body
// size; the step calibrates as it would for a visitor), timed by two readings of
// `clock` around each step.
StepWork measure_step_work(const Tables& tables, const FrameStepParams& params, Clock& clock, std::size_t steps);

// A share of the period the step may take at its 90th percentile: the rest is the
// source's, the sink's and the system's (the loop's own work and its wake-up latency).
inline constexpr double kMaxStepShareOfPeriod = 0.5;

// "" when the step's p90 is within kMaxStepShareOfPeriod of period_ns (or period_ns is
// 0: an unpaced run has no period); else what was measured and what to do about it.
std::string step_work_problem(const StepWork& work, std::int64_t period_ns);

// "median 41 us, p90 52 us, max 130 us over 300 steps" (for a report line).
std::string step_work_text(const StepWork& work);

}  // namespace kata
