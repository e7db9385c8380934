// The frame step's work measured when the tables load (engine/runtime/step_work.hpp):
// timed by the clock it is given, on the tables' own reference poses, and judged
// against the period.
#include "engine/runtime/step_work.hpp"

#include <string>

#include <gtest/gtest.h>

#include "platform/linux/monotonic_clock.hpp"
#include "tests/engine/runtime/step_tables.hpp"
#include "tests/hal/net/manual_clock.hpp"

namespace kata {
namespace {

TEST(StepWork, EachStepIsTimedByTwoReadingsOfTheClockItIsGiven) {
  const Tables tables = test::step_tables(test::StepTablesShape{});
  // Every reading moves the clock on by 7 us: each step measures exactly that.
  test::ManualClock clock(1'000'000'000, 7'000);
  const StepWork work = measure_step_work(tables, FrameStepParams{}, clock, 50);
  EXPECT_EQ(work.steps, 50u);
  EXPECT_EQ(work.median_ns, 7'000);
  EXPECT_EQ(work.p90_ns, 7'000);
  EXPECT_EQ(work.max_ns, 7'000);
  EXPECT_EQ(step_work_text(work), "median 7 us, p90 7 us, max 7 us over 50 steps");
}

TEST(StepWork, TheRealClockMeasuresARealStep) {
  const Tables tables = test::step_tables(test::StepTablesShape{});
  // Not a timing claim: only that a step takes some time and the figures are ordered.
  MonotonicClock clock;
  const StepWork work = measure_step_work(tables, FrameStepParams{}, clock, 100);
  EXPECT_EQ(work.steps, 100u);
  EXPECT_GT(work.median_ns, 0);
  EXPECT_LE(work.median_ns, work.p90_ns);
  EXPECT_LE(work.p90_ns, work.max_ns);
}

TEST(StepWork, AStepThatTakesMoreThanHalfThePeriodIsSaidWithItsFigures) {
  StepWork work;
  work.steps = 300;
  work.median_ns = 12'000;
  work.p90_ns = 20'000;
  work.max_ns = 900'000;  // one spike of the system: not what is judged
  EXPECT_EQ(step_work_problem(work, 40'000), "") << "p90 at half the period fits";
  EXPECT_EQ(step_work_problem(work, 0), "") << "an unpaced run has no period";
  const std::string problem = step_work_problem(work, 30'000);
  EXPECT_NE(problem.find("the frame step's p90 is 67 % of the 30 us period"), std::string::npos) << problem;
  EXPECT_NE(problem.find("median 12 us, p90 20 us, max 900 us over 300 steps"), std::string::npos) << problem;
  EXPECT_NE(problem.find("a lower --rate"), std::string::npos) << problem;
}

}  // namespace
}  // namespace kata
