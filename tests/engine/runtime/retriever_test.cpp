// The three retrieval rules (method section 7): the nearest index, the paper's P/Q
// rule, and kata's predicted-continuity rule, on constructed primitives whose actor
// poses move linearly with the frame (so a marker jump is proportional to a frame jump).
#include "engine/runtime/retriever.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <random>
#include <stdexcept>

#include "engine/method/evaluation.hpp"
#include "tests/engine/runtime/step_tables.hpp"

namespace kata {
namespace {

using test::StepTablesShape;

std::unique_ptr<Retriever> retriever(const Tables& t, RetrieverKind kind, int n = 5) {
  RetrieverParams p;
  p.kind = kind;
  p.candidates = n;
  return make_retriever(t, p);
}

// Continuity of a sequence of shown frames, as `kata eval` reports it.
struct Continuity {
  double mean_jump = 0;  // frames
  int max_jump = 0;
  int backward = 0;
};

Continuity continuity(const std::vector<std::uint32_t>& frames) {
  Continuity c;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const int d = static_cast<int>(frames[i]) - static_cast<int>(frames[i - 1]);
    c.mean_jump += std::abs(d);
    c.max_jump = std::max(c.max_jump, std::abs(d));
    if (d < 0) ++c.backward;
  }
  c.mean_jump /= static_cast<double>(frames.size() - 1);
  return c;
}

// Shown frames when the estimate follows objective_at(step) through primitive (0, 0).
template <class Estimate>
std::vector<std::uint32_t> play(Retriever& r, int steps, Estimate objective_at) {
  std::vector<std::uint32_t> shown;
  for (int i = 0; i < steps; ++i) shown.push_back(r.retrieve(0, 0, objective_at(i)).actor_frame);
  return shown;
}

TEST(Retriever, NearestIsTheOfflineNearestIndexRuleOnAnUnorderedObjective) {
  StepTablesShape shape;
  shape.motions = 1;
  shape.primitives = 2;
  Tables t = test::step_tables(shape);
  // An objective that goes up and down again, with ties: by_objective is then a true permutation.
  PrimitiveTable& p = t.motions[0].primitives[1];
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> level(0, 25);
  for (float& y : p.objective) y = 10.0f * static_cast<float>(level(rng));
  std::sort(p.by_objective.begin(), p.by_objective.end(), [&](std::uint32_t a, std::uint32_t b) {
    return p.objective[a - p.actor_start] < p.objective[b - p.actor_start];
  });
  ASSERT_EQ(validate_tables(t), "");
  auto r = retriever(t, RetrieverKind::kNearest);
  EXPECT_EQ(r->name(), "nearest");
  for (double y = -50.0; y <= 300.0; y += 1.7) {
    const Retrieval got = r->retrieve(0, 1, y);
    const std::uint32_t want = nearest_index_frame(p, y);
    // Ties between equal objectives may pick either frame: compare the objective.
    EXPECT_EQ(p.objective[got.actor_frame - p.actor_start], p.objective[want - p.actor_start]) << "y " << y;
    EXPECT_GE(got.actor_frame, p.actor_start);
    EXPECT_LT(got.actor_frame, p.actor_end);
    EXPECT_FLOAT_EQ(got.score, static_cast<float>(std::abs(p.objective[got.actor_frame - p.actor_start] - y)));
  }
}

TEST(Retriever, WithoutAPreviousFrameInThePrimitivePqAndPredictedAreTheNearestIndex) {
  const Tables t = test::step_tables(StepTablesShape{});
  for (RetrieverKind kind : {RetrieverKind::kPq, RetrieverKind::kPredicted}) {
    auto r = retriever(t, kind);
    // Q = 0 for every candidate: the smallest P, i.e. the nearest objective, wins.
    EXPECT_EQ(r->retrieve(0, 0, 123.0).actor_frame, 12u) << to_string(kind);
    // Another primitive: no previous frame there either.
    EXPECT_EQ(r->retrieve(0, 1, 47.0).actor_frame, 40u + 5u) << to_string(kind);
    EXPECT_EQ(r->retrieve(1, 1, 301.0).actor_frame, 40u + 30u) << to_string(kind);
    r->reset();
    EXPECT_EQ(r->retrieve(1, 1, 88.0).actor_frame, 40u + 9u) << to_string(kind);
  }
}

TEST(Retriever, PqIsEquationOneOverTheFiveNearestCandidates) {
  const Tables t = test::step_tables(StepTablesShape{});
  auto r = retriever(t, RetrieverKind::kPq);
  EXPECT_EQ(r->name(), "pq");
  ASSERT_EQ(r->retrieve(0, 0, 100.0).actor_frame, 10u);
  // y^ = 108 mm after frame 10: candidates 11, 10, 12, 9, 13 (objective 10 k), P = 2, 8,
  // 12, 18, 22; Q proportional to |k - 10| (poses linear in the frame) = 1, 0, 2, 1, 3.
  // z(P) = (P - 12.4) / 7.088, z(Q) = (Q - 1.4) / 1.0198: R(11) = -1.859, R(10) = -1.994:
  // the frame shown before wins over the nearest one.
  const Retrieval got = r->retrieve(0, 0, 108.0);
  EXPECT_EQ(got.actor_frame, 10u);
  EXPECT_NEAR(got.score, -1.9936, 1e-3);
  auto nearest = retriever(t, RetrieverKind::kNearest);
  EXPECT_EQ(nearest->retrieve(0, 0, 108.0).actor_frame, 11u);
}

TEST(Retriever, PqLagsBehindASteadyEstimateWhereThePredictedRuleFollowsIt) {
  StepTablesShape shape;
  shape.frames = 400;
  const Tables t = test::step_tables(shape);
  // The estimate moves at a steady 0.4 actor frames per step through the primitive.
  constexpr int kSteps = 990;
  const auto ramp = [](int i) { return 4.0 * i; };
  const auto max_lag = [&](const std::vector<std::uint32_t>& shown) {
    double lag = 0;
    for (int i = 0; i < kSteps; ++i) lag = std::max(lag, std::abs(shown[static_cast<std::size_t>(i)] - 0.4 * i));
    return lag;
  };
  auto nearest = retriever(t, RetrieverKind::kNearest);
  auto pq = retriever(t, RetrieverKind::kPq);
  auto predicted = retriever(t, RetrieverKind::kPredicted);
  const std::vector<std::uint32_t> n = play(*nearest, kSteps, ramp), q = play(*pq, kSteps, ramp),
                                   k = play(*predicted, kSteps, ramp);
  // Rounding alone: the nearest index is never more than half a frame off.
  EXPECT_LE(max_lag(n), 0.5);
  // The paper's rule: Q = 0 for the frame shown, so it stays on it after the estimate has
  // passed the midpoint to the next frame (measured: 0.8 frames behind). On these linear
  // poses it catches up by single frames; on real poses the lag builds up to jumps.
  EXPECT_GE(max_lag(q), 0.75);
  // The predicted rule measures continuity against the frame one step on: no lag.
  EXPECT_LE(max_lag(k), 0.5);
  for (const auto* shown : {&n, &q, &k}) {
    EXPECT_EQ(continuity(*shown).max_jump, 1);
    EXPECT_EQ(continuity(*shown).backward, 0);
  }
}

TEST(Retriever, OnANoisyEstimatePqIsSmootherThanNearestAndPredictedJumpsNoFurther) {
  StepTablesShape shape;
  shape.frames = 400;
  const Tables t = test::step_tables(shape);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 15.0);  // 1.5 actor frames of estimate noise
  std::vector<double> y(399);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = 10.0 * static_cast<double>(i) + noise(rng);
  const auto estimate = [&](int i) { return y[static_cast<std::size_t>(i)]; };
  auto nearest = retriever(t, RetrieverKind::kNearest);
  auto pq = retriever(t, RetrieverKind::kPq);
  auto predicted = retriever(t, RetrieverKind::kPredicted);
  const Continuity n = continuity(play(*nearest, 399, estimate));
  const Continuity q = continuity(play(*pq, 399, estimate));
  const Continuity k = continuity(play(*predicted, 399, estimate));
  RecordProperty("nearest",
                 testing::PrintToString(std::vector<double>{n.mean_jump, 1.0 * n.max_jump, 1.0 * n.backward}));
  RecordProperty("pq", testing::PrintToString(std::vector<double>{q.mean_jump, 1.0 * q.max_jump, 1.0 * q.backward}));
  RecordProperty("predicted",
                 testing::PrintToString(std::vector<double>{k.mean_jump, 1.0 * k.max_jump, 1.0 * k.backward}));
  EXPECT_LT(q.mean_jump, n.mean_jump);
  EXPECT_LE(q.backward, n.backward);
  EXPECT_LT(k.mean_jump, n.mean_jump);
  EXPECT_LE(k.max_jump, n.max_jump);
  EXPECT_LE(k.backward, n.backward);
}

TEST(Retriever, AFlatObjectiveOrASingleCandidateGivesAFiniteScoreInsideThePrimitive) {
  StepTablesShape shape;
  shape.frames = 3;
  Tables t = test::step_tables(shape);
  for (float& y : t.motions[0].primitives[0].objective) y = 7.0f;  // P equal for all: sd 0
  ASSERT_EQ(validate_tables(t), "");
  for (RetrieverKind kind : {RetrieverKind::kNearest, RetrieverKind::kPq, RetrieverKind::kPredicted}) {
    for (int n : {1, 5}) {  // 5 candidates asked of a 3-frame primitive
      auto r = retriever(t, kind, n);
      for (double y : {-1e6, 7.0, 1e6}) {
        const Retrieval got = r->retrieve(0, 0, y);
        EXPECT_LT(got.actor_frame, 3u) << to_string(kind) << " n " << n;
        EXPECT_TRUE(std::isfinite(got.score)) << to_string(kind) << " n " << n;
      }
    }
  }
}

TEST(Retriever, CandidatesOutsideOneToThirtyTwoAreRefused) {
  const Tables t = test::step_tables(StepTablesShape{});
  EXPECT_THROW(retriever(t, RetrieverKind::kPq, 0), std::invalid_argument);
  EXPECT_THROW(retriever(t, RetrieverKind::kPredicted, 33), std::invalid_argument);
  EXPECT_NO_THROW(retriever(t, RetrieverKind::kPq, 32));
  EXPECT_EQ(to_string(RetrieverKind::kPredicted), "predicted");
}

}  // namespace
}  // namespace kata
