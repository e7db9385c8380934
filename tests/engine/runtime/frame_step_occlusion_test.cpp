// Occlusion acceptance on synthetic truth: tables trained by kata::train on
// two synthetic users of the embedded punch actor; eight other users (training did not
// see them, their true actor frame is known for every frame, pooled for enough frames)
// are stepped through the frame step once as captured and once with one selected marker
// occluded in 20 % of the frames. One punch: repeated punches look alike, so recognition
// could not tell which repetition a frame belongs to. The subset regressions must keep
// the median frame error within 2 frames of the unoccluded run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "engine/runtime/frame_step.hpp"
#include "engine/synth/synthetic_user.hpp"
#include "tests/engine/runtime/punch_tables.hpp"

namespace kata {
namespace {

struct RunScore {
  std::size_t scored = 0;    // frames whose truth lies in a primitive and whose output is valid
  std::size_t degraded = 0;  // of those, estimated by a subset regression
  double median_error = 0;   // |actor frame - true actor frame|
};

// The primitive (of motion 0) the true actor frame lies in, or -1.
int true_primitive(const Tables& t, double truth) {
  const auto& prims = t.motions[0].primitives;
  for (std::size_t p = 0; p < prims.size(); ++p) {
    if (truth >= prims[p].actor_start && truth < prims[p].actor_end) return static_cast<int>(p);
  }
  return -1;
}

RunScore run(const Tables& t, const std::vector<SyntheticUser>& users, RetrieverKind retriever,
             double occluded_fraction) {
  FrameStepParams params;
  params.retriever.kind = retriever;
  FrameStep step(t, params);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<double> errors;
  RunScore score;
  for (const SyntheticUser& user : users) {
    step.reset();
    for (std::size_t u = 0; u < user.user.frame_count(); ++u) {
      Frame frame = user.user.frame(u);
      const double truth = user.actor_frame[u];
      const int primitive = truth >= 0 ? true_primitive(t, truth) : -1;
      // One of the selected markers of the primitive being performed (its first variable's).
      if (uniform(rng) < occluded_fraction) {
        const PrimitiveTable& p = t.motions[0].primitives[primitive >= 0 ? static_cast<std::size_t>(primitive) : 0];
        frame.valid[p.variables.front().marker] = false;
      }
      const PoseOutput out = step.step(frame);
      if (primitive < 0 || (out.flags & kPoseValid) == 0) continue;
      errors.push_back(std::abs(static_cast<double>(out.actor_frame) - truth));
      score.degraded += (out.flags & kPoseDegraded) != 0;
    }
  }
  score.scored = errors.size();
  if (!errors.empty()) {
    std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(errors.size() / 2), errors.end());
    score.median_error = errors[errors.size() / 2];
  }
  return score;
}

TEST(FrameStepOcclusion, OneSelectedMarkerOccludedInTwentyPercentOfFramesKeepsTheMedianErrorWithinTwoFrames) {
  const test::PunchTables& trained = test::punch_tables();
  const Tables& t = trained.tables;
  // The occluded marker must not be a root marker (that would remove the frame, not a variable).
  for (const PrimitiveTable& p : t.motions[0].primitives) {
    ASSERT_GE(p.variables.size(), 2u) << "a primitive without a subset to fall back on";
    for (std::uint16_t root : t.user_root_markers) ASSERT_NE(p.variables.front().marker, root);
  }
  const ResolvedGroups groups = resolve_groups(*builtin_group_set("cmu41"), trained.actor.layout());
  std::vector<SyntheticUser> users;
  for (std::uint32_t seed = 3; seed <= 10; ++seed) {  // takes training did not see
    SyntheticUserParams params;
    params.seed = seed;
    users.push_back(synthesize_user(trained.actor, groups, params));
    ASSERT_EQ(users.back().user.layout().labels, t.user_markers);
  }
  for (RetrieverKind retriever : {RetrieverKind::kNearest, RetrieverKind::kPq, RetrieverKind::kPredicted}) {
    const RunScore clean = run(t, users, retriever, 0.0);
    const RunScore occluded = run(t, users, retriever, 0.2);
    RecordProperty(std::string(to_string(retriever)) + "_median_error_clean", std::to_string(clean.median_error));
    RecordProperty(std::string(to_string(retriever)) + "_median_error_occluded", std::to_string(occluded.median_error));
    std::printf("%-9s clean: %zu frames scored, median error %.1f; occluded: %zu scored, %zu degraded, median %.1f\n",
                std::string(to_string(retriever)).c_str(), clean.scored, clean.median_error, occluded.scored,
                occluded.degraded, occluded.median_error);
    // The occlusions really happened and were bridged by subset regressions, not dropped.
    EXPECT_EQ(clean.degraded, 0u);
    EXPECT_GT(occluded.degraded, occluded.scored / 10) << to_string(retriever);
    EXPECT_GE(occluded.scored, clean.scored * 95 / 100) << to_string(retriever);
    EXPECT_GT(clean.scored, 100u);
    // Measured: medians 1.3-1.4 frames clean, 1.4-1.5 occluded (33 of 150 frames degraded).
    EXPECT_LE(occluded.median_error, clean.median_error + 2.0) << to_string(retriever);
  }
}

}  // namespace
}  // namespace kata
