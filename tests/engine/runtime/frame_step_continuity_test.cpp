// Continuity of the output animation for each retrieval rule, on synthetic
// users imitating the punch the tables were trained on, with sensor noise: the marker
// jump between consecutive output frames (mean over actor markers of the displacement,
// mm), its mean and maximum over the take, and the backward jumps (the actor frame going
// back inside a primitive).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/runtime/frame_step.hpp"
#include "tests/engine/runtime/punch_tables.hpp"

namespace kata {
namespace {

struct Continuity {
  double mean_jump_mm = 0;
  double max_jump_mm = 0;
  double max_jump_in_primitive_mm = 0;  // leaving out the steps from one primitive to the next
  int backward_jumps = 0;
  std::size_t steps = 0;
};

double pose_jump_mm(const Tables& t, std::uint16_t motion, std::uint32_t a, std::uint32_t b) {
  const std::size_t markers = t.actor_markers.size();
  const std::vector<float>& pos = t.motions[motion].actor_positions;
  double sum = 0;
  int count = 0;
  for (std::size_t m = 0; m < markers; ++m) {
    double d2 = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      const double d = static_cast<double>(pos[(a * markers + m) * 3 + k]) - pos[(b * markers + m) * 3 + k];
      d2 += d * d;
    }
    if (std::isfinite(d2)) {
      sum += std::sqrt(d2);
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.0;
}

Continuity continuity(const Tables& t, const std::vector<SyntheticUser>& users, RetrieverKind retriever) {
  FrameStepParams params;
  params.retriever.kind = retriever;
  FrameStep step(t, params);
  Continuity c;
  for (const SyntheticUser& user : users) {
    step.reset();
    PoseOutput previous;
    for (std::size_t u = 0; u < user.user.frame_count(); ++u) {
      const PoseOutput out = step.step(user.user.frame(u));
      if ((out.flags & kPoseValid) == 0) continue;
      if ((previous.flags & kPoseValid) != 0 && previous.motion == out.motion) {
        const double jump = pose_jump_mm(t, out.motion, previous.actor_frame, out.actor_frame);
        c.mean_jump_mm += jump;
        c.max_jump_mm = std::max(c.max_jump_mm, jump);
        if (previous.primitive == out.primitive) {
          c.max_jump_in_primitive_mm = std::max(c.max_jump_in_primitive_mm, jump);
          if (out.actor_frame < previous.actor_frame) ++c.backward_jumps;
        }
        ++c.steps;
      }
      previous = out;
    }
  }
  if (c.steps > 0) c.mean_jump_mm /= static_cast<double>(c.steps);
  return c;
}

TEST(FrameStepContinuity, OnNoisySyntheticUsersPqIsSmootherThanNearestAndPredictedJumpsNoFurther) {
  const test::PunchTables& trained = test::punch_tables();
  const ResolvedGroups groups = resolve_groups(*builtin_group_set("cmu41"), trained.actor.layout());
  for (double noise_mm : {3.0, 15.0}) {
    std::vector<SyntheticUser> users;
    for (std::uint32_t seed = 3; seed <= 10; ++seed) {
      SyntheticUserParams params;
      params.seed = seed;
      params.noise_mm = noise_mm;
      users.push_back(synthesize_user(trained.actor, groups, params));
    }
    const Continuity nearest = continuity(trained.tables, users, RetrieverKind::kNearest);
    const Continuity pq = continuity(trained.tables, users, RetrieverKind::kPq);
    const Continuity predicted = continuity(trained.tables, users, RetrieverKind::kPredicted);
    for (const auto& [name, c] :
         {std::pair{"nearest", nearest}, std::pair{"pq", pq}, std::pair{"predicted", predicted}}) {
      std::printf(
          "noise %4.1f mm  %-9s steps %zu  mean jump %6.2f mm  max jump %6.1f mm (in a primitive %6.1f)  "
          "backward %d\n",
          noise_mm, name, c.steps, c.mean_jump_mm, c.max_jump_mm, c.max_jump_in_primitive_mm, c.backward_jumps);
    }
    // Measured (8 users, 576 steps, smoothed recogniser, primitive by pose and velocity
    // over 0.25 s): mean jump nearest 3.75 / pq 2.07 / predicted 2.90 mm at 3 mm noise,
    // 9.46 / 5.98 / 6.83 mm at 15 mm; max jump 33.3 / 42.9 / 31.3 and 67.6 / 51.2 / 42.8
    // mm; backward jumps 79 / 5 / 35 and 128 / 48 / 56 (docs/runtime.md, "Retrieval").
    EXPECT_LT(pq.mean_jump_mm, nearest.mean_jump_mm) << "noise " << noise_mm;
    EXPECT_LE(pq.backward_jumps, nearest.backward_jumps) << "noise " << noise_mm;
    EXPECT_LT(predicted.mean_jump_mm, nearest.mean_jump_mm) << "noise " << noise_mm;
    EXPECT_LE(predicted.backward_jumps, nearest.backward_jumps) << "noise " << noise_mm;
    EXPECT_LE(predicted.max_jump_mm, nearest.max_jump_mm) << "noise " << noise_mm;
    EXPECT_LE(predicted.max_jump_in_primitive_mm, nearest.max_jump_in_primitive_mm) << "noise " << noise_mm;
  }
}

}  // namespace
}  // namespace kata
