// The frame step on constructed tables with an exact answer (step_tables.hpp): which
// regression it uses under occlusion, its flags, and the frames it must refuse.
#include "engine/runtime/frame_step.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/engine/runtime/step_tables.hpp"

namespace kata {
namespace {

using test::StepTablesShape;

FrameStepParams params(RecogniserKind recogniser = RecogniserKind::kInstant,
                       RetrieverKind retriever = RetrieverKind::kNearest) {
  FrameStepParams p;
  p.recogniser.kind = recogniser;
  p.retriever.kind = retriever;
  return p;
}

// Phase of actor frame k of a primitive of L frames.
double phase(std::uint32_t k, std::uint32_t frames) { return static_cast<double>(k) / (frames - 1); }

TEST(FrameStep, AFullyVisibleFrameGivesTheExactEstimateAndActorFrame) {
  const StepTablesShape shape;
  const Tables t = test::step_tables(shape);
  FrameStep step(t, params());
  const PoseOutput out = step.step(test::step_user_frame(shape, 1, 1, phase(17, shape.frames)));
  EXPECT_EQ(out.flags, kPoseValid);
  EXPECT_EQ(out.motion, 1);
  EXPECT_EQ(out.primitive, 1);
  EXPECT_EQ(out.actor_frame, shape.frames + 17);  // primitive 1 starts at frame L
  EXPECT_NEAR(out.estimate, 170.0, 1e-2);
}

TEST(FrameStep, AnOccludedSelectedMarkerUsesTheRegressionOfTheVisibleSubsetAndFlagsDegraded) {
  const StepTablesShape shape;  // variables: user markers 1, 2, 3 (axis x)
  Tables t = test::step_tables(shape);
  // Tag every regression by a tiny intercept offset (mask / 1000 mm), so the estimate tells
  // which one was used; the tag is far below the 10 mm between frames.
  for (MotionTable& m : t.motions) {
    for (PrimitiveTable& p : m.primitives) {
      for (std::size_t mask = 1; mask <= p.subsets.size(); ++mask) p.subsets[mask - 1].intercept += 1e-3 * mask;
    }
  }
  FrameStep step(t, params());
  const double s = phase(23, shape.frames);
  const auto estimate_with = [&](std::initializer_list<std::size_t> occluded, std::uint8_t* flags) {
    Frame f = test::step_user_frame(shape, 0, 1, s);
    for (std::size_t u : occluded) f.set_marker(u, Vec3f::Constant(std::numeric_limits<float>::quiet_NaN()));
    const PoseOutput out = step.step(f);
    *flags = out.flags;
    EXPECT_EQ(out.actor_frame, shape.frames + 23);
    return static_cast<double>(out.estimate) - 230.0;
  };
  std::uint8_t flags = 0;
  EXPECT_NEAR(estimate_with({}, &flags), 7e-3, 2e-4);  // mask 0b111
  EXPECT_EQ(flags, kPoseValid);
  EXPECT_NEAR(estimate_with({2}, &flags), 5e-3, 2e-4);  // variable 1 hidden: mask 0b101
  EXPECT_EQ(flags, kPoseValid | kPoseDegraded);
  EXPECT_NEAR(estimate_with({1, 3}, &flags), 2e-3, 2e-4);  // only variable 1: mask 0b010
  EXPECT_EQ(flags, kPoseValid | kPoseDegraded);
  EXPECT_NEAR(estimate_with({5}, &flags), 7e-3, 2e-4);  // a marker that is no variable
  EXPECT_EQ(flags, kPoseValid);
}

TEST(FrameStep, NoVisibleSelectedMarkerHoldsTheFrameShownWithoutValid) {
  const StepTablesShape shape;
  const Tables t = test::step_tables(shape);
  FrameStep step(t, params());
  const PoseOutput shown = step.step(test::step_user_frame(shape, 0, 0, phase(12, shape.frames)));
  ASSERT_EQ(shown.flags, kPoseValid);
  Frame f = test::step_user_frame(shape, 0, 0, phase(30, shape.frames));
  for (std::size_t u : {1, 2, 3}) f.valid[u] = false;
  const PoseOutput held = step.step(f);
  EXPECT_EQ(held.flags, kPoseDegraded);
  EXPECT_EQ(held.motion, 0);
  EXPECT_EQ(held.primitive, 0);
  EXPECT_EQ(held.actor_frame, 12u);
}

TEST(FrameStep, EveryMarkerInvalidOrNoRootGivesNoInputAndKeepsTheLastFrame) {
  const StepTablesShape shape;
  const Tables t = test::step_tables(shape);
  for (RetrieverKind kind : {RetrieverKind::kNearest, RetrieverKind::kPq, RetrieverKind::kPredicted}) {
    FrameStep step(t, params(RecogniserKind::kInstant, kind));
    EXPECT_EQ(step.step(Frame{}).flags, kPoseNoInput);  // 0 markers: wrong count
    ASSERT_EQ(step.step(test::step_user_frame(shape, 1, 0, phase(9, shape.frames))).flags, kPoseValid);
    Frame none = test::step_user_frame(shape, 1, 0, phase(20, shape.frames));
    none.valid.reset();
    none.capture_time_ns = 123456789;
    none.sequence = 42;
    const PoseOutput out = step.step(none);
    EXPECT_EQ(out.flags, kPoseNoInput) << to_string(kind);
    EXPECT_EQ(out.actor_frame, 9u);
    EXPECT_EQ(out.motion, 1);
    EXPECT_EQ(out.capture_time_ns, 123456789);
    EXPECT_EQ(out.input_sequence, 42u);
    Frame rootless = test::step_user_frame(shape, 1, 0, phase(20, shape.frames));
    rootless.valid[0] = false;  // marker 0 is the only root marker
    EXPECT_EQ(step.step(rootless).flags, kPoseNoInput);
    // The decision was kept: the next good frame continues, not a switch.
    EXPECT_EQ(step.step(test::step_user_frame(shape, 1, 0, phase(10, shape.frames))).flags, kPoseValid);
  }
}

TEST(FrameStep, AFrameWithAnotherMarkerCountGivesNoInput) {
  const StepTablesShape shape;
  const Tables t = test::step_tables(shape);
  FrameStep step(t, params());
  Frame more = test::step_user_frame(shape, 0, 0, 0.5);
  more.marker_count = static_cast<std::uint16_t>(shape.markers + 1);
  EXPECT_EQ(step.step(more).flags, kPoseNoInput);
  Frame fewer = test::step_user_frame(shape, 0, 0, 0.5);
  fewer.marker_count = static_cast<std::uint16_t>(shape.markers - 1);
  EXPECT_EQ(step.step(fewer).flags, kPoseNoInput);
  Frame beyond = test::step_user_frame(shape, 0, 0, 0.5);
  beyond.marker_count = 0xFFFF;  // more than a frame holds: must not be read
  EXPECT_EQ(step.step(beyond).flags, kPoseNoInput);
}

TEST(FrameStep, SwitchedMarksTheFirstFrameOfAnotherMotionOnly) {
  const StepTablesShape shape;
  const Tables t = test::step_tables(shape);
  FrameStep step(t, params());
  std::vector<std::uint8_t> flags;
  const auto play = [&](std::size_t m, std::size_t p, std::uint32_t from, std::uint32_t to) {
    for (std::uint32_t k = from; k < to; ++k) flags.push_back(step.step(test::step_user_frame(shape, m, p, phase(k, shape.frames))).flags);
  };
  play(0, 0, 5, 10);   // 0-4: first decision, not a switch
  play(0, 1, 5, 10);   // 5-9: another primitive of the same motion, not a switch
  play(1, 0, 5, 10);   // 10-14: switch at 10
  play(0, 1, 5, 10);   // 15-19: switch at 15
  for (std::size_t i = 0; i < flags.size(); ++i) {
    const std::uint8_t want = (i == 10 || i == 15) ? (kPoseValid | kPoseSwitched) : kPoseValid;
    EXPECT_EQ(flags[i], want) << "frame " << i;
  }
  step.reset();
  EXPECT_EQ(step.step(test::step_user_frame(shape, 1, 1, 0.5)).flags, kPoseValid);  // no history after reset
}

// "Past the end": an estimate that rose through a primitive beyond its last objective
// and fell back below it shows the next primitive of the motion, while the recogniser
// (here the instant matcher, which matches these poses exactly) still says the first.
TEST(FrameStep, AnEstimateThatPassedAPrimitivesEndAndFellBackShowsTheNextPrimitive) {
  const StepTablesShape shape;  // motion 1: primitive 0 actor frames [0, L), primitive 1 [L, 2L)
  const Tables t = test::step_tables(shape);
  const double end = shape.objective_step_mm * (shape.frames - 1);  // primitive 0's last objective
  FrameStep step(t, params());
  const auto show = [&](std::size_t p, double s) { return step.step(test::step_user_frame(shape, 1, p, s)); };
  for (double s : {0.1, 0.4, 0.8, 1.0, 1.1}) {
    const PoseOutput out = show(0, s);
    EXPECT_EQ(out.primitive, 0) << s;
    EXPECT_EQ(out.flags, kPoseValid) << s;
  }
  // Back below the end: primitive 1, its frame by its own regression (phase 0.9 of the
  // primitive-0 pose reads as the same phase there: the variables are shared).
  for (double s : {0.9, 0.7}) {
    const PoseOutput out = show(0, s);
    EXPECT_EQ(out.motion, 1) << s;
    EXPECT_EQ(out.primitive, 1) << s;
    EXPECT_EQ(out.flags, kPoseValid) << s;  // not a switch: the motion is the same
    EXPECT_GE(out.actor_frame, shape.frames) << s;
    EXPECT_LT(out.actor_frame, 2 * shape.frames) << s;
    EXPECT_NEAR(out.estimate, s * end, 1e-2) << s;
  }
  // Back in primitive 0's first quarter: a repetition of it, shown as such.
  EXPECT_EQ(show(0, 0.1).primitive, 0);
  for (double s : {0.6, 1.05}) EXPECT_EQ(show(0, s).primitive, 0) << s;
  EXPECT_EQ(show(0, 0.8).primitive, 1);  // past the end again
  // The recogniser's primitive changes (to 1, then 0 again): a new traversal of 0.
  EXPECT_EQ(show(1, 0.5).primitive, 1);
  EXPECT_EQ(show(0, 0.2).primitive, 0);
  EXPECT_EQ(show(0, 0.6).primitive, 0);

  // Not past the end: rising short of it and falling back stays in primitive 0.
  step.reset();
  for (double s : {0.1, 0.5, 0.95, 0.6, 0.3}) EXPECT_EQ(show(0, s).primitive, 0) << s;
  // An estimate that starts beyond the end (no traversal seen, e.g. a pose at rest that
  // the regression reads out of range) and falls below it stays in primitive 0.
  step.reset();
  for (double s : {1.3, 1.1, 0.9, 0.5}) EXPECT_EQ(show(0, s).primitive, 0) << s;
  // The last primitive of a motion has no next one.
  step.reset();
  for (double s : {0.1, 0.6, 1.1, 0.8}) EXPECT_EQ(show(1, s).primitive, 1) << s;
}

TEST(FrameStep, TheCoordinateScaleMapsALargerUserOntoTheTables) {
  const StepTablesShape shape;
  const Tables t = test::step_tables(shape);
  FrameStep step(t, params());
  // The same pose, every offset from the root twice as large: scale 0.5 undoes it.
  const Vec3f root(500.0f, -300.0f, 1000.0f);
  Frame big = test::step_user_frame(shape, 1, 0, phase(31, shape.frames), root);
  for (std::size_t u = 0; u < shape.markers; ++u) big.position_mm[u] = root + 2.0f * (big.position_mm[u] - root);
  step.set_coordinate_scale(0.5);
  step.set_coordinate_scale(std::nan(""));  // ignored
  step.set_coordinate_scale(-1.0);          // ignored
  const PoseOutput out = step.step(big);
  EXPECT_EQ(out.flags, kPoseValid);
  EXPECT_EQ(out.actor_frame, 31u);
  EXPECT_NEAR(out.estimate, 310.0, 1e-2);
}

// The tables' size pair is markers 0-1 at 500 mm, reference size 1000 mm (step_tables).
TEST(FrameStep, CalibratesTheBodySizeOnItsFirstSecondAndAgainAfterReset) {
  const StepTablesShape shape;
  const Tables t = test::step_tables(shape);
  const auto frame_with_pair = [&](float length_mm) {
    Frame f = test::step_user_frame(shape, 0, 0, 0.5);
    f.set_marker(1, f.position_mm[0] + Vec3f(length_mm, 0.0f, 0.0f));
    return f;
  };
  FrameStep step(t, params());
  const std::size_t second = static_cast<std::size_t>(t.rate_hz);
  for (std::size_t k = 0; k + 1 < second; ++k) step.step(frame_with_pair(600.0f));
  EXPECT_FALSE(step.calibrated());
  EXPECT_EQ(step.coordinate_scale(), 1.0);  // until the second is complete
  step.step(frame_with_pair(600.0f));
  ASSERT_TRUE(step.calibrated());
  EXPECT_NEAR(step.body_size_mm(), 1200.0, 1e-3);  // 1000 mm x 600 / 500
  EXPECT_NEAR(step.coordinate_scale(), 1000.0 / 1200.0, 1e-9);
  for (std::size_t k = 0; k < second; ++k) step.step(frame_with_pair(900.0f));
  EXPECT_NEAR(step.coordinate_scale(), 1000.0 / 1200.0, 1e-9);  // calibrated once per user

  // A new user: calibrate again. A second in which the pair is never seen fails and
  // starts over with the next frames.
  step.reset();
  EXPECT_FALSE(step.calibrated());
  EXPECT_EQ(step.coordinate_scale(), 1.0);
  Frame hidden = frame_with_pair(400.0f);
  hidden.valid[1] = false;
  for (std::size_t k = 0; k < second; ++k) step.step(hidden);
  EXPECT_FALSE(step.calibrated());
  for (std::size_t k = 0; k < second; ++k) step.step(frame_with_pair(400.0f));
  ASSERT_TRUE(step.calibrated());
  EXPECT_NEAR(step.coordinate_scale(), 1000.0 / 800.0, 1e-9);

  // A fixed scale turns the calibration off, also across reset.
  step.set_coordinate_scale(0.5);
  step.reset();
  for (std::size_t k = 0; k < 2 * second; ++k) step.step(frame_with_pair(600.0f));
  EXPECT_FALSE(step.calibrated());
  EXPECT_EQ(step.coordinate_scale(), 0.5);
}

TEST(FrameStep, TablesWithMoreUserMarkersThanAFrameHoldsAreRefused) {
  StepTablesShape shape;
  Tables t = test::step_tables(shape);
  t.user_markers.resize(kMaxMarkers + 1, "extra");
  EXPECT_THROW(FrameStep(t, params()), std::invalid_argument);
}

}  // namespace
}  // namespace kata
