// The frame step on constructed tables with an exact answer (step_tables.hpp): which
// regression it uses under occlusion, its flags, and the frames it must refuse.
#include "engine/runtime/frame_step.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tests/engine/runtime/step_tables.hpp"

namespace kata {
namespace {

using test::StepTablesShape;

// pattern_floor false: the paper's retrieval, by the regression alone.
FrameStepParams params(RecogniserKind recogniser = RecogniserKind::kInstant,
                       RetrieverKind retriever = RetrieverKind::kNearest, bool pattern_floor = true) {
  FrameStepParams p;
  p.recogniser.kind = recogniser;
  p.retriever.kind = retriever;
  p.pattern_floor = pattern_floor;
  return p;
}

// The user stands at the start of motion 1 for a few frames (the rest before it).
void stand_at_the_start(FrameStep& step, const StepTablesShape& shape) {
  for (int k = 0; k < 5; ++k) step.step(test::step_user_frame(shape, 1, 0, 0.0));
}

// Phase of actor frame k of a primitive of L frames.
double phase(std::uint32_t k, std::uint32_t frames) { return static_cast<double>(k) / (frames - 1); }

// A user who begins a motion stands before its first primitive until an estimate rises
// out of a start (the course of a motion, motion_course.hpp). These tests are about
// frames inside a primitive, so the user walks there first: motion m's primitives
// before p from start to end, then p from its start up to phase s; returns the last
// output (inside p).
PoseOutput walk_to(FrameStep& step, const test::StepTablesShape& shape, std::size_t m, std::size_t p, double s) {
  PoseOutput out;
  for (std::size_t q = 0; q < p; ++q) {
    for (int k = 0; k <= 10; ++k) out = step.step(test::step_user_frame(shape, m, q, 0.1 * k));
  }
  for (int k = 0; k <= 10; ++k) out = step.step(test::step_user_frame(shape, m, p, s * k / 10.0));
  return out;
}

TEST(FrameStep, AFullyVisibleFrameGivesTheExactEstimateAndActorFrame) {
  const StepTablesShape shape;
  const Tables t = test::step_tables(shape);
  FrameStep step(t, params());
  step.set_coordinate_scale(1.0);  // these poses are no body to calibrate on
  const PoseOutput out = walk_to(step, shape, 1, 1, phase(17, shape.frames));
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
  walk_to(step, shape, 0, 1, s);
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
  const PoseOutput shown = walk_to(step, shape, 0, 0, phase(12, shape.frames));
  ASSERT_EQ(shown.flags, kPoseValid);
  Frame f = test::step_user_frame(shape, 0, 0, phase(30, shape.frames));
  for (std::size_t u : {1, 2, 3}) f.valid[u] = false;
  const PoseOutput held = step.step(f);
  EXPECT_EQ(held.flags, kPoseDegraded);
  EXPECT_EQ(held.motion, 0);
  EXPECT_EQ(held.primitive, 0);
  EXPECT_EQ(held.actor_frame, 12u);
}

// A regression that does not carry to a new take flattens: here every estimate of
// motion 0's primitive 1 rises at a quarter of the true rate. The recogniser's matched
// reference frame still says where the user is, and the actor is shown no earlier than
// the actor frame it was paired with (the pattern floor), reached at a frame per step
// beyond the frame shown, so that a pose like a later reference frame cannot make the
// animation jump (docs/method.md section 7).
// The step tables with primitive 1 of motion 0 flattened: its regressions give a quarter
// of the true estimate (a regression that does not carry to this user).
Tables flattened_second_primitive(const StepTablesShape& shape) {
  Tables t = test::step_tables(shape);
  for (SubsetRegression& r : t.motions[0].primitives[1].subsets) {
    for (double& c : r.coefficient) c *= 0.25;
    r.intercept *= 0.25;
  }
  return t;
}

TEST(FrameStep, AFlattenedRegressionIsLiftedTowardsThePatternAFramePerStep) {
  const StepTablesShape shape;
  const Tables t = flattened_second_primitive(shape);
  const std::uint32_t true_frame = shape.frames + 23;  // phase 23/39 of primitive 1
  FrameStep paper(t, params(RecogniserKind::kInstant, RetrieverKind::kNearest, false)), floored(t, params());
  for (FrameStep* step : {&paper, &floored}) step->set_coordinate_scale(1.0);  // no body to calibrate on
  const PoseOutput by_regression = walk_to(paper, shape, 0, 1, phase(23, shape.frames));
  ASSERT_EQ(by_regression.primitive, 1);
  EXPECT_NEAR(by_regression.estimate, 0.25 * 230.0, 1e-2);
  EXPECT_LE(by_regression.actor_frame, shape.frames + 6) << "without the floor the flattened estimate decides";
  PoseOutput out = walk_to(floored, shape, 0, 1, phase(23, shape.frames));
  EXPECT_EQ(out.primitive, 1);
  EXPECT_GT(out.actor_frame, by_regression.actor_frame + 2) << "the floor lifts the actor";
  EXPECT_LT(out.actor_frame, true_frame) << "a frame per step: 11 steps into the primitive, not yet at the pattern";
  EXPECT_NEAR(out.estimate, by_regression.estimate, 1e-6) << "the floor moves the frame, not the estimate";
  // The user holds still: the actor goes on a frame per step up to the pattern's frame,
  // and stays there.
  const Frame still = test::step_user_frame(shape, 0, 1, phase(23, shape.frames));
  for (int k = 0; k < 20; ++k) {
    const std::uint32_t before = out.actor_frame;
    out = floored.step(still);
    EXPECT_EQ(out.flags, kPoseValid);
    EXPECT_EQ(out.actor_frame, std::min(before + 1, true_frame)) << "step " << k;
  }
}

// What the floor lifted holds: the recogniser's match falling back (the user's pose
// resembles an earlier reference frame again) must not make the actor go back below the
// frame the floor showed, while the regression's own frame lies below it.
TEST(FrameStep, AFrameThePatternFloorLiftedHoldsWhenTheMatchFallsBack) {
  const StepTablesShape shape;
  const Tables t = flattened_second_primitive(shape);
  FrameStep floored(t, params());
  floored.set_coordinate_scale(1.0);
  PoseOutput out = walk_to(floored, shape, 0, 1, phase(23, shape.frames));
  const Frame at23 = test::step_user_frame(shape, 0, 1, phase(23, shape.frames));
  for (int k = 0; k < 20; ++k) out = floored.step(at23);
  const std::uint32_t lifted = shape.frames + 23;
  ASSERT_EQ(out.actor_frame, lifted) << "the floor took the actor to the pattern's frame";
  // The user's pose goes back to phase 20: the match falls back to frame 20's place.
  const Frame at20 = test::step_user_frame(shape, 0, 1, phase(20, shape.frames));
  for (int k = 0; k < 10; ++k) {
    out = floored.step(at20);
    EXPECT_EQ(out.primitive, 1);
    EXPECT_EQ(out.actor_frame, lifted) << "step " << k << ": held, not sent back to " << shape.frames + 20;
  }
  // On again to phase 30: the floor moves the actor on from there, a frame per step.
  const Frame at30 = test::step_user_frame(shape, 0, 1, phase(30, shape.frames));
  for (int k = 0; k < 3; ++k) {
    const std::uint32_t before = out.actor_frame;
    out = floored.step(at30);
    EXPECT_EQ(out.actor_frame, before + 1) << "step " << k;
  }
}

TEST(FrameStep, EveryMarkerInvalidOrNoRootGivesNoInputAndKeepsTheLastFrame) {
  const StepTablesShape shape;
  const Tables t = test::step_tables(shape);
  for (RetrieverKind kind : {RetrieverKind::kNearest, RetrieverKind::kPq, RetrieverKind::kPredicted}) {
    FrameStep step(t, params(RecogniserKind::kInstant, kind));
    EXPECT_EQ(step.step(Frame{}).flags, kPoseNoInput);  // 0 markers: wrong count
    ASSERT_EQ(walk_to(step, shape, 1, 0, phase(9, shape.frames)).flags, kPoseValid);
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
    for (std::uint32_t k = from; k < to; ++k)
      flags.push_back(step.step(test::step_user_frame(shape, m, p, phase(k, shape.frames))).flags);
  };
  play(0, 0, 5, 10);  // 0-4: first decision, not a switch
  play(0, 1, 5, 10);  // 5-9: another primitive of the same motion, not a switch
  play(1, 0, 5, 10);  // 10-14: switch at 10
  play(0, 1, 5, 10);  // 15-19: switch at 15
  for (std::size_t i = 0; i < flags.size(); ++i) {
    const std::uint8_t want = (i == 10 || i == 15) ? (kPoseValid | kPoseSwitched) : kPoseValid;
    // Whether the actor is shown at rest or inside the primitive (kPoseRest) is the
    // course's business (the tests below); the switch is the recogniser's.
    EXPECT_EQ(flags[i] & ~kPoseRest, want) << "frame " << i;
  }
  step.reset();
  EXPECT_EQ(step.step(test::step_user_frame(shape, 1, 1, 0.5)).flags & ~kPoseRest,
            kPoseValid);  // no history after reset
}

// The step tables with rests: every motion's actor recording becomes `before` rest
// frames (the first primitive's first pose), its primitives with `between` rest frames
// after each but the last (the pose each ended in), and `after` rest frames (the last
// pose).
Tables with_rests(Tables t, std::uint32_t before, std::uint32_t between, std::uint32_t after) {
  const std::size_t width = 3 * t.actor_markers.size();
  for (MotionTable& m : t.motions) {
    std::vector<float> positions;
    const auto append = [&](std::uint32_t frame, std::uint32_t times) {
      for (std::uint32_t k = 0; k < times; ++k) {
        positions.insert(positions.end(), m.actor_positions.begin() + frame * width,
                         m.actor_positions.begin() + (frame + 1) * width);
      }
    };
    append(0, before);
    for (std::size_t p = 0; p < m.primitives.size(); ++p) {
      PrimitiveTable& prim = m.primitives[p];
      const std::uint32_t start = static_cast<std::uint32_t>(positions.size() / width);
      for (std::uint32_t f = prim.actor_start; f < prim.actor_end; ++f) append(f, 1);
      for (std::uint32_t& f : prim.by_objective) f = f - prim.actor_start + start;
      for (std::uint32_t& f : prim.reference_actor_frames) f = f - prim.actor_start + start;
      const std::uint32_t last = prim.actor_end - 1;
      prim.actor_end = start + (prim.actor_end - prim.actor_start);
      prim.actor_start = start;
      append(last, p + 1 < m.primitives.size() ? between : after);
    }
    m.actor_positions = std::move(positions);
    m.actor_frames = static_cast<std::uint32_t>(m.actor_positions.size() / width);
  }
  EXPECT_EQ(validate_tables(t), "");
  return t;
}

// Primitive p of every motion as a user whose estimate of it starts `ahead` of the way
// through (a kick lower than training's): y = range (ahead + (1 - ahead) s) for a user
// at phase s, reaching its end as the user does.
void start_the_estimate_ahead(Tables& t, const StepTablesShape& shape, std::size_t p, double ahead) {
  const double range = shape.objective_step_mm * (shape.frames - 1);
  for (MotionTable& m : t.motions) {
    for (SubsetRegression& r : m.primitives[p].subsets) {
      for (double& c : r.coefficient) c *= 1.0 - ahead;
      r.intercept = r.intercept * (1.0 - ahead) + ahead * range;
    }
  }
}

// Primitive p of every motion reaches its objective half way through (a foot that
// steps and stands while the body goes on): the objective, and the regression that
// predicts it from user markers 1-3, are y = 2 range s for a user at phase s, the
// objective of the user's own frame until half way.
void reach_the_objective_half_way(Tables& t, const StepTablesShape& shape, std::size_t p) {
  const double range = shape.objective_step_mm * (shape.frames - 1);
  for (MotionTable& m : t.motions) {
    PrimitiveTable& prim = m.primitives[p];
    for (std::size_t k = 0; k < prim.objective.size(); ++k) {
      prim.objective[k] = static_cast<float>(std::min(range, 2.0 * shape.objective_step_mm * k));
    }
    for (SubsetRegression& r : prim.subsets) {
      for (double& c : r.coefficient) c *= 2.0;
      r.intercept *= 2.0;
    }
  }
}

// The user of such a primitive (motion 1, primitive p) at phase s: markers 1-3 (the
// regressions' variables) stop at phase 0.5, the others go on to its end.
Frame planted_half_way(const StepTablesShape& shape, std::size_t p, double s) {
  Frame f = test::step_user_frame(shape, 1, p, s);
  const Frame planted = test::step_user_frame(shape, 1, p, std::min(s, 0.5));
  for (std::size_t u = 1; u <= 3; ++u) f.position_mm[u] = planted.position_mm[u];
  return f;
}

// What the step weighed, beside what it showed: the recogniser's primitive, the actor
// frame its matched reference frame stands for and the retrieval's frame; none of them
// before the first step, after reset, without input, and (the retrieval) in a rest.
TEST(FrameStep, EvidenceSaysWhatTheStepWeighed) {
  const StepTablesShape shape;
  const Tables t = with_rests(test::step_tables(shape), 10, 5, 10);
  FrameStep step(t, params(RecogniserKind::kInstant, RetrieverKind::kNearest));
  step.set_coordinate_scale(1.0);  // these poses are no body to calibrate on
  const auto none = [](const StepEvidence& e) {
    return e.recognised_primitive == StepEvidence::kNone && e.pattern_frame == StepEvidence::kNone &&
           e.retrieved_frame == StepEvidence::kNone;
  };
  EXPECT_TRUE(none(step.evidence()));
  const std::uint32_t first = t.motions[1].primitives[0].actor_start;
  PoseOutput out = step.step(test::step_user_frame(shape, 1, 0, 0.0));
  ASSERT_EQ(out.flags & kPoseRest, kPoseRest);
  EXPECT_EQ(step.evidence().recognised_primitive, 0u);
  EXPECT_EQ(step.evidence().pattern_frame, first);
  EXPECT_EQ(step.evidence().retrieved_frame, StepEvidence::kNone) << "a rest has no retrieval";
  for (int k = 1; k <= 20 && (out.flags & kPoseRest) != 0; ++k) {
    out = step.step(test::step_user_frame(shape, 1, 0, phase(k, shape.frames)));
  }
  ASSERT_EQ(out.flags & kPoseRest, 0);
  for (std::uint32_t k = 12; k <= 20; ++k) {
    out = step.step(test::step_user_frame(shape, 1, 0, phase(k, shape.frames)));
    EXPECT_EQ(step.evidence().recognised_primitive, 0u) << k;
    EXPECT_EQ(step.evidence().pattern_frame, first + k) << k;    // the instant match is exact here
    EXPECT_EQ(step.evidence().retrieved_frame, first + k) << k;  // and so is the regression
    EXPECT_EQ(out.actor_frame, first + k) << k;
  }
  Frame nothing = test::step_user_frame(shape, 1, 0, 0.5);
  for (std::size_t m = 0; m < shape.markers; ++m) nothing.valid[m] = false;
  out = step.step(nothing);
  EXPECT_EQ(out.flags, kPoseNoInput);
  EXPECT_TRUE(none(step.evidence())) << "no input: nothing weighed";
  step.step(test::step_user_frame(shape, 1, 0, 0.5));
  step.reset();
  EXPECT_TRUE(none(step.evidence()));
}

// The course of a motion (engine/runtime/motion_course.hpp) through the step: the rest
// before the move, the move, the rest after it.
TEST(FrameStep, TheActorRestsBeforeTheMoveMovesWithTheUserAndRestsAfterIt) {
  const StepTablesShape shape;  // 2 primitives of 40 frames, sharing their variables
  const Tables t = with_rests(test::step_tables(shape), 10, 5, 10);
  const MotionTable& motion = t.motions[1];
  ASSERT_EQ(motion.primitives[0].actor_start, 10u);
  ASSERT_EQ(motion.primitives[1].actor_start, 55u);
  for (RetrieverKind kind : {RetrieverKind::kNearest, RetrieverKind::kPq, RetrieverKind::kPredicted}) {
    SCOPED_TRACE(std::string(to_string(kind)));
    FrameStep step(t, params(RecogniserKind::kInstant, kind));
    step.set_coordinate_scale(1.0);  // these poses are no body to calibrate on
    const auto show = [&](std::size_t p, double s) { return step.step(test::step_user_frame(shape, 1, p, s)); };
    // Standing at the start: the actor's own rest before the move plays at its tempo
    // and holds its last frame; the primitive reported is the one to come.
    for (std::uint32_t k = 0; k < 15; ++k) {
      const PoseOutput out = show(0, 0.0);
      EXPECT_EQ(out.flags, kPoseValid | kPoseRest) << k;
      EXPECT_EQ(out.primitive, 0) << k;
      EXPECT_EQ(out.actor_frame, std::min(k, 9u)) << k;
    }
    // The move: once the estimate rose out of the start, the actor follows it through
    // primitive 0, never back.
    std::uint32_t shown = 0;
    bool entered = false;
    for (int k = 1; k <= 20; ++k) {
      const double s = 0.05 * k;
      const PoseOutput out = show(0, s);
      if ((out.flags & kPoseRest) == 0) {
        entered = true;
        EXPECT_EQ(out.primitive, 0) << s;
        EXPECT_GE(out.actor_frame, 10u) << s;
        EXPECT_LT(out.actor_frame, 50u) << s;
        EXPECT_GE(out.actor_frame, shown) << s;
        shown = out.actor_frame;
      } else if (entered) {
        EXPECT_GE(s, 0.9) << "back at rest before the move's end";  // done: kDoneProgress
      } else {
        EXPECT_LE(s, 0.3) << "the move must begin once the estimate left the start";
      }
    }
    EXPECT_TRUE(entered);
    EXPECT_GE(shown, 45u);  // near primitive 0's end (frame 49)
    // Held at the end: primitive 0 is done; the actor plays on to the rest after it
    // and holds that rest's first frame (50) until primitive 1 begins.
    PoseOutput out;
    for (int k = 0; k < 10; ++k) out = show(0, 1.0);
    EXPECT_EQ(out.flags, kPoseValid | kPoseRest);
    EXPECT_EQ(out.primitive, 1);
    EXPECT_EQ(out.actor_frame, 50u);
    // Primitive 1, then its rest: the actor at the first frame after it (95), and
    // standing there it never shows the end of the move again.
    for (int k = 0; k <= 18; ++k) out = show(1, 0.05 * k);
    EXPECT_EQ(out.flags & kPoseRest, 0);
    EXPECT_EQ(out.primitive, 1);
    EXPECT_GE(out.actor_frame, 85u);
    for (int k = 0; k < 20; ++k) {
      out = show(1, 1.0);
      if (k >= 3) {
        EXPECT_EQ(out.flags, kPoseValid | kPoseRest) << k;
        EXPECT_EQ(out.actor_frame, 95u) << k;
        EXPECT_EQ(out.primitive, 0) << k;  // after the last comes the first again
      }
    }
  }
}

// The kiosk case: a visitor at rest looks like the end of the motion (a kick's
// foot back down); the step must not show the end of the kick before it began.
TEST(FrameStep, AUserAtRestWhomTheRecogniserTakesForTheEndIsShownBeforeTheMove) {
  const StepTablesShape shape;
  const Tables t = with_rests(test::step_tables(shape), 10, 5, 10);
  FrameStep step(t, params(RecogniserKind::kInstant, RetrieverKind::kPredicted));
  step.set_coordinate_scale(1.0);  // these poses are no body to calibrate on
  for (std::uint32_t k = 0; k < 12; ++k) {
    const PoseOutput out = step.step(test::step_user_frame(shape, 1, 1, 1.0));  // primitive 1's last pose
    EXPECT_EQ(out.flags, kPoseValid | kPoseRest) << k;
    EXPECT_EQ(out.actor_frame, std::min(k, 9u)) << k;  // the rest before the move
  }
}

// A user at rest before the move whose regression of its first primitive does not
// carry (a stance the training takes did not have: here a marker that the primitive's
// regression reads, leant off along an axis no reference pattern moves on, so that the
// recogniser still matches the primitive's first reference frame): the estimate jumps
// from the start past the middle (0.7 of the way) while the user's pose is the start's.
// The estimate and the recogniser disagree by more than half the primitive, and the
// user's pose is the evidence: the primitive counts from where its estimate stood, as
// straight on from a primitive before. The actor is shown from its first frame and
// follows the user from there. An estimate that has not passed the middle is believed
// (a recogniser that lags a fast start). Without the rule the actor is shown 27 frames
// into the primitive while the user stands at its start.
TEST(FrameStep, AnEstimatePastTheMiddleWhileThePoseIsStillTheStartsCountsFromWhereItStood) {
  const StepTablesShape shape;  // 2 primitives of 40 frames, sharing their variables
  const double range = shape.objective_step_mm * (shape.frames - 1);
  for (const double lean_fraction : {0.7, 0.3}) {
    SCOPED_TRACE(lean_fraction);
    Tables t = with_rests(test::step_tables(shape), 10, 5, 10);
    // Primitive 0 reads user markers 1 and 2 along x, as before, and marker 3 along z:
    // y = range (1 - lean_fraction) s + z3 for a user at phase s.
    for (MotionTable& m : t.motions) {
      PrimitiveTable& prim = m.primitives[0];
      prim.variables[2] = {3, 2};
      for (unsigned mask = 1; mask < 8u; ++mask) {
        SubsetRegression& r = prim.subsets[mask - 1];
        r.intercept = 0.0;
        const int along_x = static_cast<int>(mask & 1u) + static_cast<int>((mask >> 1) & 1u);
        for (std::size_t i = 0; i < 3; ++i) {
          r.coefficient[i] = 0.0;
          if ((mask & (1u << i)) == 0) continue;
          if (i == 2) {
            r.coefficient[i] = 1.0;
            continue;
          }
          const std::size_t u = i + 1;
          r.coefficient[i] = range * (1.0 - lean_fraction) / (200.0 * test::user_marker_gain(u) * along_x);
          r.intercept -= r.coefficient[i] * 40.0 * static_cast<double>(u);
        }
      }
    }
    ASSERT_EQ(validate_tables(t), "");
    const std::uint32_t first = t.motions[1].primitives[0].actor_start;
    const auto user_at = [&](double s, double lean_mm) {
      Frame f = test::step_user_frame(shape, 1, 0, s);
      f.position_mm[3].z() += static_cast<float>(lean_mm);
      return f;
    };
    FrameStep step(t, params(RecogniserKind::kInstant, RetrieverKind::kNearest));
    step.set_coordinate_scale(1.0);  // these poses are no body to calibrate on
    for (int k = 0; k < 12; ++k) step.step(user_at(0.0, 0.0));
    const double lean = lean_fraction * range;
    PoseOutput out = step.step(user_at(0.0, lean));
    for (int k = 0; k < 3 && (out.flags & kPoseRest) != 0; ++k) out = step.step(user_at(0.0, lean));
    ASSERT_EQ(out.flags & kPoseRest, 0) << "the estimate rose: the move begins";
    ASSERT_EQ(out.primitive, 0);
    EXPECT_NEAR(out.estimate, lean, 1e-2);  // the regression's own estimate, reported
    if (lean_fraction < 0.5) {
      EXPECT_EQ(out.actor_frame, first + 12);  // 0.3 of 39 frames, rounded to the nearest objective
      continue;
    }
    EXPECT_EQ(out.actor_frame, first);
    for (int k = 0; k < 5; ++k) {
      out = step.step(user_at(0.0, lean));
      EXPECT_EQ(out.actor_frame, first) << k << ": the user stands at the start";
    }
    for (std::uint32_t k = 1; k <= 30; ++k) {
      out = step.step(user_at(phase(k, shape.frames), lean));
      ASSERT_EQ(out.flags & kPoseRest, 0) << k;
      EXPECT_LE(out.actor_frame, first + k + 1) << k << ": ahead of the user";
      EXPECT_GE(out.actor_frame + 1, first + k) << k << ": behind the user";
    }
  }
}

// A move given up half way: the estimate, past the middle, falls back; the primitive is
// over (the actor does not run back through it), and the next one can begin.
TEST(FrameStep, AMoveGivenUpHalfWayIsLeftNotRunBackwards) {
  const StepTablesShape shape;
  const Tables t = with_rests(test::step_tables(shape), 10, 5, 10);
  FrameStep step(t, params(RecogniserKind::kInstant, RetrieverKind::kNearest));
  step.set_coordinate_scale(1.0);  // these poses are no body to calibrate on
  const auto show = [&](double s) { return step.step(test::step_user_frame(shape, 1, 0, s)); };
  for (int k = 0; k < 5; ++k) show(0.0);
  std::uint32_t top = 0;
  for (int k = 1; k <= 14; ++k) top = std::max(top, show(0.05 * k).actor_frame);
  EXPECT_GE(top, 30u);
  std::uint32_t lowest_inside = 1000;
  bool rested = false;
  for (int k = 13; k >= 0; --k) {
    const PoseOutput out = show(0.05 * k);
    if ((out.flags & kPoseRest) != 0) {
      rested = true;
    } else {
      EXPECT_FALSE(rested) << "inside the primitive again without a new start";
      lowest_inside = std::min(lowest_inside, out.actor_frame);
    }
  }
  EXPECT_TRUE(rested);
  // It follows the estimate back by the turn-back margin (kBeginRise of the range,
  // smoothed: here about 10 of the 40 frames) and no further.
  EXPECT_GE(lowest_inside + 12, top) << "the actor ran back through the primitive";
}

// A user whose kick is lower than training's: at the top, the way back's regression
// already puts them part way down (here 0.4 of primitive 1, reaching its end as the
// user does). Entered straight from primitive 0 on the recogniser's word, primitive 1
// counts from where its estimate stood: the actor is shown from its first frame and
// follows the user to its end. A name that comes before primitive 0 passed its middle
// is no evidence that the user is at primitive 1's start: the estimate is used as it is.
TEST(FrameStep, APrimitiveEnteredFromTheOneBeforeCountsFromWhereItsEstimateStood) {
  const StepTablesShape shape;  // 2 primitives of 40 frames back to back, no rests
  Tables t = test::step_tables(shape);
  constexpr double kAhead = 0.4;
  const double range = shape.objective_step_mm * (shape.frames - 1);
  start_the_estimate_ahead(t, shape, 1, kAhead);  // y = range (0.4 + 0.6 s)
  const std::uint32_t first = t.motions[1].primitives[1].actor_start;
  for (const double before : {0.7, 0.3}) {
    SCOPED_TRACE(before);
    FrameStep step(t, params(RecogniserKind::kInstant, RetrieverKind::kNearest));
    step.set_coordinate_scale(1.0);  // these poses are no body to calibrate on
    stand_at_the_start(step, shape);
    PoseOutput out;
    for (int k = 1; k <= 10; ++k) out = step.step(test::step_user_frame(shape, 1, 0, before * k / 10.0));
    ASSERT_EQ(out.flags & kPoseRest, 0);
    ASSERT_EQ(out.primitive, 0);
    out = step.step(test::step_user_frame(shape, 1, 1, 0.0));  // the recogniser names primitive 1
    ASSERT_EQ(out.flags & kPoseRest, 0);
    ASSERT_EQ(out.primitive, 1);
    // The regression's own estimate is reported either way.
    EXPECT_NEAR(out.estimate, kAhead * range, 1e-2);
    if (before > 0.5) {
      EXPECT_EQ(out.actor_frame, first);
      const double s = phase(20, shape.frames);
      out = step.step(test::step_user_frame(shape, 1, 1, s));
      EXPECT_EQ(out.actor_frame, first + 20);
      EXPECT_NEAR(out.estimate, range * (kAhead + (1.0 - kAhead) * s), 1e-2);
    } else {
      EXPECT_EQ(out.actor_frame, first + 16);  // 0.4 of 39 frames, rounded to the nearest objective
    }
  }
}

// A user for whom the next primitive's regression does not carry: at its start, its
// estimate is already past its end (here 1.3 of primitive 1's range, wherever the user
// is). Named by the recogniser straight after primitive 0 passed its middle, it is
// entered anyway and its recogniser leads it: the actor is shown from its first frame,
// follows the matched pattern frame one frame per step at most, and rests after it once
// the pattern reached its end. Without the pattern floor the course keeps the user in
// primitive 0 (nothing could move the actor through primitive 1).
TEST(FrameStep, APrimitiveWhoseEstimateIsPastItsEndAtItsStartIsLedByThePattern) {
  const StepTablesShape shape;  // 2 primitives of 40 frames back to back, no rests
  Tables t = test::step_tables(shape);
  const double range = shape.objective_step_mm * (shape.frames - 1);
  for (MotionTable& m : t.motions) {
    for (SubsetRegression& r : m.primitives[1].subsets) {
      std::fill(r.coefficient.begin(), r.coefficient.end(), 0.0);
      r.intercept = 1.3 * range;
    }
  }
  const std::uint32_t first = t.motions[1].primitives[1].actor_start;
  for (const bool floor : {true, false}) {
    SCOPED_TRACE(floor);
    FrameStep step(t, params(RecogniserKind::kInstant, RetrieverKind::kNearest, floor));
    step.set_coordinate_scale(1.0);  // these poses are no body to calibrate on
    stand_at_the_start(step, shape);
    PoseOutput out;
    for (int k = 1; k <= 10; ++k) out = step.step(test::step_user_frame(shape, 1, 0, 0.7 * k / 10.0));
    ASSERT_EQ(out.flags & kPoseRest, 0);
    ASSERT_EQ(out.primitive, 0);
    out = step.step(test::step_user_frame(shape, 1, 1, 0.0));  // the recogniser names primitive 1
    if (!floor) {
      EXPECT_EQ(out.primitive, 0);
      EXPECT_LT(out.actor_frame, first);
      continue;
    }
    ASSERT_EQ(out.flags & kPoseRest, 0);
    ASSERT_EQ(out.primitive, 1);
    EXPECT_EQ(out.actor_frame, first);
    EXPECT_NEAR(out.estimate, 1.3 * range, 1e-2);  // the regression's own estimate, reported
    std::uint32_t shown = out.actor_frame;
    for (std::uint32_t k = 1; k < shape.frames; ++k) {
      out = step.step(test::step_user_frame(shape, 1, 1, phase(k, shape.frames)));
      if ((out.flags & kPoseRest) != 0) {
        EXPECT_GE(k, 30u) << "done before the pattern neared the end";
        break;
      }
      EXPECT_EQ(out.primitive, 1) << k;
      EXPECT_GE(out.actor_frame, shown) << k;
      EXPECT_LE(out.actor_frame, shown + 1) << k;
      EXPECT_GE(out.actor_frame + 1, first + k) << k;  // one frame behind the user at most
      shown = out.actor_frame;
    }
    for (int k = 0; k < 5; ++k) out = step.step(test::step_user_frame(shape, 1, 1, 1.0));
    EXPECT_EQ(out.flags & kPoseRest, kPoseRest);
    EXPECT_GE(shown, first + 30);
  }
}

// Straight on through an empty rest: primitive 0 ends where primitive 1 begins, the
// user finishes primitive 0 and goes on into primitive 1, and the recogniser names
// primitive 1 only once primitive 0 was judged done (the course is in the rest between
// them). As straight from inside primitive 0, the recogniser's word takes them in, and
// primitive 1 counts from where its estimate stood: its regression puts the user 0.4 of
// the way through at its start (a kick lower than training's), and the actor is shown
// with the user from its first frame. A match still at primitive 1's first reference
// frame is the pose that ends primitive 0 too, and is not taken for the next. Without
// the rule, the rest waits for a rise: the actor holds primitive 0's last frame for 7
// steps and is then shown half way through primitive 1, 12 frames ahead of the user.
TEST(FrameStep, TheRecognisersWordAfterAPrimitiveIsDoneTakesTheUserStraightOnThroughAnEmptyRest) {
  const StepTablesShape shape;  // 2 primitives of 40 frames back to back, no rests
  Tables t = test::step_tables(shape);
  start_the_estimate_ahead(t, shape, 1, 0.4);
  const std::uint32_t first = t.motions[1].primitives[1].actor_start;
  FrameStep step(t, params(RecogniserKind::kInstant, RetrieverKind::kNearest));
  step.set_coordinate_scale(1.0);  // these poses are no body to calibrate on
  stand_at_the_start(step, shape);
  PoseOutput out;
  for (int k = 1; k <= 10; ++k) out = step.step(test::step_user_frame(shape, 1, 0, k / 10.0));
  for (int k = 0; k < 3 && (out.flags & kPoseRest) == 0; ++k) out = step.step(test::step_user_frame(shape, 1, 0, 1.0));
  ASSERT_EQ(out.flags & kPoseRest, kPoseRest) << "primitive 0 done";
  ASSERT_EQ(out.primitive, 1);
  out = step.step(test::step_user_frame(shape, 1, 1, 0.0));  // named, matched at its first frame
  EXPECT_EQ(out.flags & kPoseRest, kPoseRest);
  for (std::uint32_t k = 1; k <= 30; ++k) {
    out = step.step(test::step_user_frame(shape, 1, 1, phase(k, shape.frames)));
    ASSERT_EQ(out.flags & kPoseRest, 0) << k;
    ASSERT_EQ(out.primitive, 1) << k;
    EXPECT_LE(out.actor_frame, first + k + 1) << k << ": ahead of the user";
    EXPECT_GE(out.actor_frame + 2, first + k) << k << ": behind the user";
  }
}

// A primitive whose regression races: its estimate crosses the primitive three times as
// fast as the user (a way back whose estimate is at its end a third of the way down).
// The recogniser's matched pattern frame follows the user, one frame per step; the
// actor, entered where the regression put it (frame 9 at the user's frame 3: the first
// frame of a primitive has no pattern speed to go by), runs ahead of it no faster than
// the pattern moves, and never falls behind it. Without the pattern floor (the paper's
// retrieval) the regression alone decides, and the actor runs at three frames per step.
// Until the pattern's own speed the limit allowed a frame per step more (frame 23 at the
// user's frame 10: the lead grew by a frame each step).
TEST(FrameStep, AheadOfTheMatchedPatternTheActorGoesNoFasterThanThePatternMoves) {
  const StepTablesShape shape;  // 2 primitives of 40 frames back to back, no rests
  Tables t = test::step_tables(shape);
  for (MotionTable& m : t.motions) {
    for (SubsetRegression& r : m.primitives[0].subsets) {  // y = 3 range s
      for (double& c : r.coefficient) c *= 3.0;
      r.intercept *= 3.0;
    }
  }
  const std::uint32_t first = t.motions[1].primitives[0].actor_start;
  for (const bool floor : {true, false}) {
    SCOPED_TRACE(floor);
    FrameStep step(t, params(RecogniserKind::kInstant, RetrieverKind::kNearest, floor));
    step.set_coordinate_scale(1.0);  // these poses are no body to calibrate on
    stand_at_the_start(step, shape);
    std::uint32_t shown = 0, fastest = 0;
    bool entered = false;
    for (std::uint32_t k = 1; k <= 10; ++k) {
      const PoseOutput out = step.step(test::step_user_frame(shape, 1, 0, phase(k, shape.frames)));
      if ((out.flags & kPoseRest) != 0) continue;  // the rest before the motion
      ASSERT_EQ(out.primitive, 0) << k;
      if (entered) fastest = std::max(fastest, out.actor_frame - shown);
      if (floor) {
        EXPECT_GE(out.actor_frame, first + k) << k << ": behind the pattern";
      }
      entered = true;
      shown = out.actor_frame;
    }
    ASSERT_TRUE(entered);
    if (floor) {
      EXPECT_LE(fastest, 1u);
      EXPECT_LE(shown, first + 16);  // at the user's frame 10: the lead of the entry, no more
    } else {
      EXPECT_GE(fastest, 3u);
      EXPECT_GE(shown, first + 29);
    }
  }
}

// A primitive whose objective is reached half way through it (a foot that steps and
// stands while the body goes on): the markers its regression reads stop there, its
// estimate reaches its end when the user is half way, and the course judges it done. What
// is left of it (the rest between primitives 0 and 1 is empty: its frame is primitive
// 0's last) is played no faster than the user goes: while the recogniser names primitive
// 0, the actor goes no further than the matched pattern frame (the markers that go on
// moving carry it), and never back. At the actor's own tempo it would run ahead of a
// user who moves at half that tempo.
TEST(FrameStep, WhatIsLeftOfAPrimitiveDoneTooEarlyIsPlayedAtTheUsersPace) {
  const StepTablesShape shape;  // 2 primitives of 40 frames back to back, no rests
  Tables t = test::step_tables(shape);
  reach_the_objective_half_way(t, shape, 0);
  ASSERT_EQ(validate_tables(t), "");
  const auto user_at = [&](double s) { return planted_half_way(shape, 0, s); };
  FrameStep step(t, params(RecogniserKind::kInstant, RetrieverKind::kPredicted));
  step.set_coordinate_scale(1.0);  // these poses are no body to calibrate on
  for (int k = 0; k < 5; ++k) step.step(user_at(0.0));
  const int steps = 2 * static_cast<int>(shape.frames - 1);  // half an actor frame per step
  std::uint32_t shown = 0, at_done = 0, last_between = 0;
  double done_at = -1.0;
  bool entered = false;
  for (int k = 1; k <= steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    const PoseOutput out = step.step(user_at(s));
    ASSERT_EQ(out.flags & kPoseValid, kPoseValid) << s;
    EXPECT_GE(out.actor_frame, shown) << s << ": the actor went back";
    shown = out.actor_frame;
    if ((out.flags & kPoseRest) == 0) {
      entered = true;
      continue;
    }
    if (!entered) continue;  // the rest before the motion
    ASSERT_EQ(out.primitive, 1) << s << ": the rest between primitives 0 and 1";
    if (done_at < 0.0) {
      done_at = s;
      at_done = shown;
    }
    const auto user_frame = static_cast<std::uint32_t>(std::lround(s * (shape.frames - 1)));
    EXPECT_LE(shown, std::max(at_done, user_frame + 1)) << s << ": ahead of the user";
    last_between = shown;
  }
  ASSERT_GT(done_at, 0.0);
  EXPECT_LT(done_at, 0.6);               // done early, as the estimate says
  EXPECT_LT(at_done, 25u);               // with a good part of the primitive still to come
  EXPECT_GE(last_between, at_done + 5);  // ... which the actor goes through with the user
}

// The same primitive done too early, now the second of three, and a user who stops
// half way through it and stands: the recogniser, which found them in primitive 1,
// names primitive 0 while they stand (a pose at rest resembles more than one
// primitive's start or end). Neither the primitive before the rest nor the next, that
// name says nothing of where the user is, and the actor waits where it was instead of
// playing the rest of primitive 1 at its own tempo, nor does a rise of primitive 2's
// estimate without its name take the user into it; when the user goes on, the actor
// goes on with them.
TEST(FrameStep, WhatIsLeftOfAPrimitiveDoneTooEarlyWaitsWhileTheRecogniserNamesAnother) {
  StepTablesShape shape;
  shape.primitives = 3;  // of 40 frames back to back, no rests
  Tables t = test::step_tables(shape);
  reach_the_objective_half_way(t, shape, 1);
  ASSERT_EQ(validate_tables(t), "");
  const auto user_at = [&](double s) { return planted_half_way(shape, 1, s); };
  FrameStep step(t, params(RecogniserKind::kInstant, RetrieverKind::kPredicted));
  step.set_coordinate_scale(1.0);  // these poses are no body to calibrate on
  stand_at_the_start(step, shape);
  for (std::uint32_t k = 1; k < shape.frames; ++k)
    step.step(test::step_user_frame(shape, 1, 0, phase(k, shape.frames)));
  // Through primitive 1 at half the actor's tempo until it is judged done.
  const int steps = 2 * static_cast<int>(shape.frames - 1);
  PoseOutput out;
  int k = 1;
  for (; k <= steps; ++k) {
    out = step.step(user_at(static_cast<double>(k) / steps));
    if ((out.flags & kPoseRest) != 0) break;
  }
  ASSERT_EQ(out.flags & kPoseRest, kPoseRest) << "primitive 1 done early";
  ASSERT_EQ(out.primitive, 2);
  const double stood = static_cast<double>(k) / steps;
  ASSERT_LT(stood, 0.6);
  const std::uint32_t first = t.motions[1].primitives[1].actor_start;
  ASSERT_LT(out.actor_frame, first + 30) << "a good part of primitive 1 still to come";
  // The user moves as in primitive 0 (its end looks like them), which raises primitive
  // 2's estimate inside its range (every primitive here reads the same markers); then
  // stands, named primitive 0. The frame moved on at the step before is shown, and
  // then held; without primitive 2's name its rise does not take the user into it.
  const std::uint32_t at_done = out.actor_frame;
  out = step.step(test::step_user_frame(shape, 1, 0, 0.3));
  const std::uint32_t waiting = out.actor_frame;
  EXPECT_LE(waiting, at_done + 1);
  for (int n = 1; n <= 8; ++n) {  // under kResyncSeconds of primitive 0's name
    out = step.step(test::step_user_frame(shape, 1, 0, 0.3 + 0.04 * n));
    ASSERT_EQ(out.flags & kPoseRest, kPoseRest) << n << ": taken into primitive " << out.primitive;
    EXPECT_EQ(out.actor_frame, waiting) << n << ": the actor played on";
  }
  for (int n = 0; n < 20; ++n) {
    out = step.step(test::step_user_frame(shape, 1, 0, 1.0));
    ASSERT_EQ(out.flags & kPoseRest, kPoseRest) << n;
    EXPECT_EQ(out.actor_frame, waiting) << n << ": the actor played on while the user stood";
  }
  // The user goes on: the actor with them, at their pace.
  for (int n = 1; k + n <= steps; ++n) {
    const double s = static_cast<double>(k + n) / steps;
    out = step.step(user_at(s));
    if ((out.flags & kPoseRest) == 0) break;  // primitive 2
    EXPECT_GE(out.actor_frame, waiting) << s;
    EXPECT_LE(out.actor_frame,
              std::max(waiting, first + static_cast<std::uint32_t>(std::lround(s * (shape.frames - 1))) + 1))
        << s << ": ahead of the user";
  }
  EXPECT_GT(out.actor_frame, waiting + 5);
}

// Repetitions of a single-primitive motion: each comes out of the rest after the last
// repetition, which is the rest before the first.
TEST(FrameStep, EachRepetitionOfAMoveBeginsFromTheRest) {
  StepTablesShape shape;
  shape.primitives = 1;
  const Tables t = with_rests(test::step_tables(shape), 10, 0, 10);
  FrameStep step(t, params(RecogniserKind::kInstant, RetrieverKind::kPredicted));
  step.set_coordinate_scale(1.0);  // these poses are no body to calibrate on
  int moves = 0;
  bool inside = false;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 8; ++k) step.step(test::step_user_frame(shape, 0, 0, 0.0));
    for (int k = 0; k <= 20; ++k) {
      const PoseOutput out = step.step(test::step_user_frame(shape, 0, 0, 0.05 * k));
      const bool now_inside = (out.flags & kPoseRest) == 0;
      moves += now_inside && !inside;
      inside = now_inside;
    }
    for (int k = 0; k < 8; ++k) {
      const PoseOutput out = step.step(test::step_user_frame(shape, 0, 0, 1.0));
      inside = (out.flags & kPoseRest) == 0;
    }
    EXPECT_FALSE(inside) << "repetition " << r;
  }
  EXPECT_EQ(moves, 3);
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
  // Walked into primitive 0 at the same size (the user's frames, twice as large).
  for (int k = 0; k <= 10; ++k) {
    Frame f = test::step_user_frame(shape, 1, 0, phase(31, shape.frames) * k / 10.0, root);
    for (std::size_t u = 0; u < shape.markers; ++u) f.position_mm[u] = root + 2.0f * (f.position_mm[u] - root);
    step.step(f);
  }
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
