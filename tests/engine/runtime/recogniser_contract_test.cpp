// One contract for every recogniser (style lesson 11): run against each kind.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "engine/runtime/recogniser.hpp"
#include "engine/tables/tables.hpp"
#include "tests/engine/runtime/recognition_tables.hpp"

namespace kata {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Frames after which every recogniser must have settled on a noise-free pattern: One
// Pass DP decides with a lag of 3 frames.
constexpr std::size_t kSettleFrames = 4;

class RecogniserContract : public ::testing::TestWithParam<RecogniserKind> {
 protected:
  void SetUp() override { ASSERT_EQ(validate_tables(tables_), ""); }
  std::unique_ptr<Recogniser> make() const {
    RecogniserParams params;
    params.kind = GetParam();
    return make_recogniser(tables_, params);
  }
  std::size_t markers() const { return tables_.user_markers.size(); }
  Tables tables_ = test::recognition_tables(3, 3, 20, 10);
};

bool same(const Recognition& a, const Recognition& b) {
  return a.valid == b.valid && a.primitive.motion == b.primitive.motion &&
         a.primitive.primitive == b.primitive.primitive && a.reference_frame == b.reference_frame &&
         (a.distance == b.distance || (std::isnan(a.distance) && std::isnan(b.distance)));
}

TEST_P(RecogniserContract, NamesItsKind) { EXPECT_EQ(make()->name(), to_string(GetParam())); }

TEST_P(RecogniserContract, RecognisesEachPrimitiveFromItsOwnReferenceFrames) {
  auto recogniser = make();
  for (std::size_t m = 0; m < tables_.motions.size(); ++m) {
    for (std::size_t p = 0; p < tables_.motions[m].primitives.size(); ++p) {
      recogniser->reset();
      const std::uint32_t frames = tables_.motions[m].primitives[p].reference_frames;
      for (std::size_t j = 0; j < frames; ++j) {
        const Recognition r = recogniser->step(test::reference_frame(tables_, m, p, j));
        if (j < kSettleFrames) continue;
        ASSERT_TRUE(r.valid) << "motion " << m << " primitive " << p << " frame " << j;
        EXPECT_EQ(r.primitive.motion, m) << "primitive " << p << " frame " << j;
        EXPECT_EQ(r.primitive.primitive, p) << "motion " << m << " frame " << j;
        EXPECT_LT(r.reference_frame, frames);
        EXPECT_TRUE(std::isfinite(r.distance));
        EXPECT_GE(r.distance, 0.0f);
      }
    }
  }
}

TEST_P(RecogniserContract, FollowsPrimitivesPlayedOneAfterAnother) {
  auto recogniser = make();
  for (std::size_t m = 0; m < tables_.motions.size(); ++m) {
    for (std::size_t p = 0; p < tables_.motions[m].primitives.size(); ++p) {
      const std::uint32_t frames = tables_.motions[m].primitives[p].reference_frames;
      Recognition r;
      for (std::size_t j = 0; j < frames; ++j) r = recogniser->step(test::reference_frame(tables_, m, p, j));
      ASSERT_TRUE(r.valid);
      EXPECT_EQ(r.primitive.motion, m) << "at the end of primitive " << p;
      EXPECT_EQ(r.primitive.primitive, p) << "at the end of motion " << m;
    }
  }
}

TEST_P(RecogniserContract, DecidesNothingBeforeAnyValidInput) {
  auto recogniser = make();
  const std::vector<double> invalid(markers() * 3, kNaN);
  EXPECT_FALSE(recogniser->step(invalid).valid);
  EXPECT_FALSE(recogniser->step(std::span<const double>{}).valid);
}

TEST_P(RecogniserContract, ResetGivesTheSameDecisionsAsANewRecogniser) {
  auto used = make();
  for (std::size_t j = 0; j < 15; ++j) used->step(test::reference_frame(tables_, 2, 1, j));
  used->reset();
  EXPECT_FALSE(used->step(std::vector<double>(markers() * 3, kNaN)).valid);
  auto fresh = make();
  for (std::size_t j = 0; j < 20; ++j) {
    const auto frame = test::reference_frame(tables_, 0, 2, j);
    EXPECT_TRUE(same(used->step(frame), fresh->step(frame))) << "frame " << j;
  }
}

TEST_P(RecogniserContract, AnAllInvalidFrameChangesNothing) {
  auto interrupted = make();
  auto straight = make();
  const std::vector<double> invalid(markers() * 3, kNaN);
  std::vector<double> garbage(markers() * 3, std::numeric_limits<double>::infinity());
  garbage[4] = 1.0e300;  // beyond any plausible coordinate: invalid as well
  for (std::size_t p = 0; p < 3; ++p) {
    for (std::size_t j = 0; j < 20; ++j) {
      const auto frame = test::reference_frame(tables_, 1, p, j);
      const Recognition before = interrupted->step(frame);
      ASSERT_TRUE(same(before, straight->step(frame)));
      if (j % 3 == 0) {
        EXPECT_TRUE(same(interrupted->step(invalid), before)) << "primitive " << p << " frame " << j;
        EXPECT_TRUE(same(interrupted->step(garbage), before)) << "primitive " << p << " frame " << j;
        EXPECT_TRUE(same(interrupted->step(std::span<const double>{}), before));
      }
    }
  }
}

TEST_P(RecogniserContract, OccludedMarkersDoNotBiasTheMatch) {
  auto recogniser = make();
  std::mt19937 rng(3);
  for (std::size_t p = 0; p < 3; ++p) {
    recogniser->reset();
    for (std::size_t j = 0; j < 20; ++j) {
      auto frame = test::reference_frame(tables_, 2, p, j);
      // 4 of the 10 markers occluded, a different set every frame.
      for (int n = 0; n < 4; ++n) {
        const std::size_t k = rng() % markers();
        frame[3 * k] = frame[3 * k + 1] = frame[3 * k + 2] = kNaN;
      }
      const Recognition r = recogniser->step(frame);
      if (j < kSettleFrames) continue;
      ASSERT_TRUE(r.valid);
      EXPECT_EQ(r.primitive.motion, 2u) << "primitive " << p << " frame " << j;
      EXPECT_EQ(r.primitive.primitive, p) << "frame " << j;
    }
  }
}

TEST_P(RecogniserContract, NeverReturnsAnOutOfRangePrimitive) {
  auto recogniser = make();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coordinate(-3000.0, 3000.0);
  std::size_t valid = 0;
  for (int i = 0; i < 3000; ++i) {
    std::vector<double> frame(markers() * 3);
    for (double& v : frame) {
      switch (rng() % 16) {
        case 0: v = kNaN; break;
        case 1: v = std::numeric_limits<double>::infinity(); break;
        case 2: v = -1.0e200; break;
        default: v = coordinate(rng);
      }
    }
    if (rng() % 50 == 0) frame.resize(rng() % frame.size());  // a short frame
    const Recognition r = recogniser->step(frame);
    if (!r.valid) continue;
    ++valid;
    ASSERT_LT(r.primitive.motion, tables_.motions.size());
    const MotionTable& motion = tables_.motions[r.primitive.motion];
    ASSERT_LT(r.primitive.primitive, motion.primitives.size());
    ASSERT_LT(r.reference_frame, motion.primitives[r.primitive.primitive].reference_frames);
    ASSERT_TRUE(std::isfinite(r.distance));
    ASSERT_GE(r.distance, 0.0f);
  }
  EXPECT_GT(valid, 2500u);
}

TEST_P(RecogniserContract, ReferencePatternsWithInvalidMarkersAreMatchedOnTheRest) {
  // Occlusion in the user's own reference recording: NaN in the tables.
  for (std::size_t j = 0; j < 20; j += 2) {
    float* values = &tables_.motions[0].primitives[1].reference[j * markers() * 3];
    values[0] = values[1] = values[2] = std::numeric_limits<float>::quiet_NaN();
  }
  ASSERT_EQ(validate_tables(tables_), "");
  auto recogniser = make();
  Recognition r;
  for (std::size_t j = 0; j < 20; ++j) r = recogniser->step(test::reference_frame(tables_, 0, 1, j));
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.primitive.motion, 0u);
  EXPECT_EQ(r.primitive.primitive, 1u);
}

INSTANTIATE_TEST_SUITE_P(AllKinds, RecogniserContract,
                         ::testing::Values(RecogniserKind::kInstant, RecogniserKind::kOnePassDp,
                                           RecogniserKind::kSmoothed),
                         [](const auto& info) { return std::string(to_string(info.param)); });

}  // namespace
}  // namespace kata

namespace kata {
namespace {

TEST(RecogniserParams, OutOfRangeParametersAreRefusedAtConstruction) {
  const Tables tables = test::recognition_tables(1, 1, 5, 3);
  const auto refused = [&](RecogniserParams p, const char* words) {
    try {
      make_recogniser(tables, p);
      ADD_FAILURE() << "accepted: " << words;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  RecogniserParams p;
  p.kind = RecogniserKind::kOnePassDp;
  p.one_pass_dp_lag = -1;
  refused(p, "lag -1");
  p.kind = RecogniserKind::kSmoothed;
  p.smoothed_memory = 1.0f;
  refused(p, "memory");
  p.smoothed_memory = 0.5f;
  p.smoothed_switch_margin_mm = std::numeric_limits<float>::quiet_NaN();
  refused(p, "switch margin");
  p.smoothed_switch_margin_mm = 0.0f;
  p.smoothed_velocity_horizon_s = -0.1f;
  refused(p, "velocity horizon");
}

// A motion whose second primitive passes through the first one's poses in opposite
// order, 300 mm further from the user (as bk's leg back is from its reference pattern):
// by pose alone the user coming back is closer to the way out; by pose and velocity the
// smoothed recogniser shows the primitive whose poses run the way the user moves.
TEST(SmoothedMatcher, TellsPrimitivesThroughTheSamePosesInOppositeOrderByTheirVelocity) {
  Tables tables = test::recognition_tables(1, 2, 20, 4);
  PrimitiveTable& out = tables.motions[0].primitives[0];
  PrimitiveTable& back = tables.motions[0].primitives[1];
  const std::size_t values = 4 * 3;
  for (std::size_t j = 0; j < 20; ++j) {
    for (std::size_t k = 0; k < values; ++k) {
      back.reference[j * values + k] = out.reference[(19 - j) * values + k] + 300.0f;
    }
  }
  ASSERT_EQ(validate_tables(tables), "");
  for (float horizon : {0.0f, RecogniserParams{}.smoothed_velocity_horizon_s}) {
    RecogniserParams p;
    p.kind = RecogniserKind::kSmoothed;
    p.smoothed_velocity_horizon_s = horizon;
    auto recogniser = make_recogniser(tables, p);
    std::size_t shown_back = 0;
    // The way out, then back through the same poses (the way out's, not the 300 mm
    // further ones of the pattern).
    for (std::size_t j = 0; j < 20; ++j) recogniser->step(test::reference_frame(tables, 0, 0, j));
    for (std::size_t j = 0; j < 20; ++j) {
      const Recognition r = recogniser->step(test::reference_frame(tables, 0, 0, 19 - j));
      ASSERT_TRUE(r.valid);
      shown_back += r.primitive.primitive == 1 ? 1 : 0;
    }
    if (horizon == 0.0f) {
      EXPECT_LT(shown_back, 5u) << "pose alone";
    } else {
      EXPECT_GE(shown_back, 15u) << "pose and velocity";
    }
  }
}

// The pose + velocity paths run over the recognised motion only: when the motion
// changes they start from its pose paths, and still tell its primitives apart.
TEST(SmoothedMatcher, TellsPrimitivesByVelocityInAMotionRecognisedAfterAnother) {
  Tables tables = test::recognition_tables(2, 2, 20, 4);
  PrimitiveTable& out = tables.motions[1].primitives[0];
  PrimitiveTable& back = tables.motions[1].primitives[1];
  const std::size_t values = 4 * 3;
  for (std::size_t j = 0; j < 20; ++j) {
    for (std::size_t k = 0; k < values; ++k)
      back.reference[j * values + k] = out.reference[(19 - j) * values + k] + 300.0f;
  }
  // Motion 0 well away from motion 1's poses, so that the motion (decided on pose) is
  // never in doubt and the test is about the primitive.
  for (PrimitiveTable& other : tables.motions[0].primitives) {
    for (float& v : other.reference) v += 2000.0f;
  }
  ASSERT_EQ(validate_tables(tables), "");
  RecogniserParams p;
  p.kind = RecogniserKind::kSmoothed;
  auto recogniser = make_recogniser(tables, p);
  for (std::size_t primitive = 0; primitive < 2; ++primitive) {
    for (std::size_t j = 0; j < 20; ++j) {
      const Recognition r = recogniser->step(test::reference_frame(tables, 0, primitive, j));
      ASSERT_TRUE(r.valid);
      EXPECT_EQ(r.primitive.motion, 0u) << "motion 0, primitive " << primitive << ", frame " << j;
    }
  }
  for (std::size_t j = 0; j < 20; ++j) recogniser->step(test::reference_frame(tables, 1, 0, j));
  std::size_t shown_back = 0;
  for (std::size_t j = 0; j < 20; ++j) {
    const Recognition r = recogniser->step(test::reference_frame(tables, 1, 0, 19 - j));
    ASSERT_TRUE(r.valid);
    EXPECT_EQ(r.primitive.motion, 1u) << "frame " << j << " of the way back";
    shown_back += r.primitive.primitive == 1 ? 1 : 0;
  }
  EXPECT_GE(shown_back, 15u);
}

}  // namespace
}  // namespace kata
