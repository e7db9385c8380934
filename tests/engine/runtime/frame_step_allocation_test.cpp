// Proof that the frame step never touches the heap once built: the process's allocation
// counter (tools/instrument/allocation_counter: every form of global operator new and,
// with glibc outside sanitizers, the malloc family) counts the calls made while a step
// loop runs, and the test asserts exactly zero. It is a binary of its own because the
// replacement is process-wide.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

#include "engine/runtime/frame_step.hpp"
#include "engine/runtime/move_detector.hpp"
#include "engine/synth/ordered_draws.hpp"
#include "tests/engine/runtime/step_tables.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata {
namespace {

using test::StepTablesShape;

// Counts the allocations made by f, on every thread (gtest itself allocates freely
// outside).
template <class F>
std::uint64_t allocations_during(F&& f) {
  const AllocationCountScope counting;
  f();
  return counting.allocations();
}

TEST(FrameStepAllocationCounter, SeesEveryKindOfAllocation) {
  test::expect_deliberate_allocations_counted();
  EXPECT_EQ(allocations_during([] { std::vector<int> v(100); }), 1u);
  struct alignas(64) Wide {
    float v[16];
  };
  EXPECT_EQ(allocations_during([] {
              Wide* volatile p = new Wide;
              delete p;
            }),
            1u);
  if (malloc_counted()) {
    EXPECT_EQ(allocations_during([] {
                void* volatile p = std::malloc(10);
                p = std::realloc(p, 1000);
                std::free(p);
                void* volatile q = std::calloc(4, 4);
                std::free(q);
              }),
              3u);
  }
}

// The inputs of the loop, made before counting: clean frames walking through every
// primitive, frames with one or several selected markers occluded or NaN, frames with
// every marker invalid, without a root, and of the wrong marker count.
std::vector<Frame> step_inputs(const StepTablesShape& shape, std::size_t count) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<float> noise(0.0f, 5.0f);
  std::vector<Frame> frames;
  frames.reserve(count);
  std::size_t m = 0, p = 0;
  double s = 0;
  for (std::size_t i = 0; i < count; ++i) {
    s += 0.03;
    if (s > 1.0) {
      s = 0;
      p = (p + 1) % shape.primitives;
      if (p == 0) m = (m + 1) % shape.motions;
    }
    Frame f = test::step_user_frame(shape, m, p, s);
    f.capture_time_ns = static_cast<std::int64_t>(i) * 33'333'333;
    for (std::size_t u = 0; u < shape.markers; ++u) {
      f.set_marker(u, f.position_mm[u] + draw_vector3<Vec3f>(noise, rng));
    }
    const double r = uniform(rng);
    if (r < 0.15) {
      f.valid[1 + i % shape.variables] = false;  // one selected marker occluded
    } else if (r < 0.25) {
      f.set_marker(1 + (i + 1) % shape.variables, Vec3f::Constant(std::numeric_limits<float>::quiet_NaN()));
      f.set_marker(shape.markers - 1, Vec3f(std::numeric_limits<float>::infinity(), 0.0f, 0.0f));
    } else if (r < 0.28) {
      for (std::size_t v = 1; v <= shape.variables; ++v) f.valid[v] = false;  // every selected marker
    } else if (r < 0.31) {
      f.valid.reset();  // every marker invalid
    } else if (r < 0.33) {
      f.valid[0] = false;  // no root
    } else if (r < 0.34) {
      f.marker_count = static_cast<std::uint16_t>(shape.markers - 1);
    }
    frames.push_back(f);
  }
  return frames;
}

// Small tables: the loops below are 920,000 steps in a Debug build. Their size changes
// how long a step takes, not whether it allocates (every buffer is sized at load).
StepTablesShape small_shape() {
  StepTablesShape shape;
  shape.motions = 2;
  shape.primitives = 2;
  shape.frames = 10;
  shape.markers = 6;
  shape.variables = 3;
  return shape;
}

TEST(FrameStepAllocations, ExactlyZeroOverOneHundredThousandStepsOfEveryRecogniserAndRetriever) {
  const StepTablesShape shape = small_shape();
  const Tables t = test::step_tables(shape);
  ASSERT_EQ(validate_tables(t), "");
  constexpr std::size_t kSteps = 100000;
  const std::vector<Frame> frames = step_inputs(shape, kSteps);
  std::size_t combinations = 0;
  for (RecogniserKind recogniser : {RecogniserKind::kInstant, RecogniserKind::kOnePassDp, RecogniserKind::kSmoothed}) {
    for (RetrieverKind retriever : {RetrieverKind::kNearest, RetrieverKind::kPq, RetrieverKind::kPredicted}) {
      FrameStepParams params;
      params.recogniser.kind = recogniser;
      params.retriever.kind = retriever;
      FrameStep step(t, params);  // allocates: load time
      step.set_coordinate_scale(1.0);
      MoveDetector detector(t);  // so does the move detector
      std::vector<PoseOutput> outputs(kSteps);
      std::size_t events = 0;
      const std::uint64_t allocations = allocations_during([&] {
        MoveEvent event;
        for (std::size_t i = 0; i < kSteps; ++i) {
          outputs[i] = step.step(frames[i]);
          detector.observe(outputs[i], frames[i]);
          while (detector.next_event(event)) ++events;
          if (i == kSteps / 2) {  // a new user mid-way: still no allocation
            step.reset();
            detector.reset();
          }
        }
        detector.rebind(t);
      });
      EXPECT_EQ(allocations, 0u) << to_string(recogniser) << " x " << to_string(retriever);
      EXPECT_GT(events, kSteps / 100) << to_string(recogniser) << " x " << to_string(retriever);
      // The loop did real work: each kind of output occurred.
      std::size_t valid = 0, degraded = 0, no_input = 0;
      for (const PoseOutput& o : outputs) {
        valid += (o.flags & kPoseValid) != 0;
        degraded += (o.flags & kPoseDegraded) != 0;
        no_input += (o.flags & kPoseNoInput) != 0;
      }
      EXPECT_GT(valid, kSteps / 2) << to_string(recogniser) << " x " << to_string(retriever);
      EXPECT_GT(degraded, kSteps / 10);
      EXPECT_GT(no_input, kSteps / 20);
      ++combinations;
    }
  }
  EXPECT_EQ(combinations, 9u);
}

// The engine's default: the step calibrates the body size on each new user's first
// second (the loop above fixes the scale, so it never does). A new user every 100
// frames, so the calibration runs two hundred times.
TEST(FrameStepAllocations, ZeroWhileTheBodySizeIsCalibratedForEachNewUser) {
  const StepTablesShape shape = small_shape();
  const Tables t = test::step_tables(shape);
  ASSERT_EQ(validate_tables(t), "");
  constexpr std::size_t kSteps = 20000, kUserFrames = 100;
  const std::vector<Frame> frames = step_inputs(shape, kSteps);
  FrameStep step(t, FrameStepParams{});
  std::size_t calibrated_users = 0, valid = 0;
  const std::uint64_t allocations = allocations_during([&] {
    bool counted = false;
    for (std::size_t i = 0; i < kSteps; ++i) {
      if (i % kUserFrames == 0) {
        step.reset();
        counted = false;
      }
      valid += (step.step(frames[i]).flags & kPoseValid) != 0;
      if (!counted && step.calibrated()) {
        ++calibrated_users;
        counted = true;
      }
    }
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(calibrated_users, kSteps / kUserFrames / 2) << "the calibration did not run";
  EXPECT_GT(valid, kSteps / 2);
}

}  // namespace
}  // namespace kata
