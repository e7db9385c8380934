// The synthetic user against what it promises: reproducible, bone lengths as asked, a
// smaller range of motion, a truth mapping consistent with the warp and the lag, and
// noise and occlusion of the stated statistics.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "engine/core/resample.hpp"
#include "engine/method/segmentation.hpp"
#include "engine/synth/minimum_jerk_actor.hpp"
#include "engine/synth/synthetic_user.hpp"

namespace kata {
namespace {

struct Actor {
  Recording recording;
  ResolvedGroups groups;
};

Actor punch_actor(int repetitions = 2, double rate = 30.0) {
  Actor a;
  a.recording = resample(synthesize_punch_actor({120.0, repetitions}), rate);
  a.groups = resolve_groups(*guess_group_set(a.recording.layout()), a.recording.layout());
  return a;
}

// Only the body changes: no tempo change, no lag, no noise, full range of motion.
SyntheticUserParams body_only(double scale, double jitter) {
  SyntheticUserParams p;
  p.body_scale = scale;
  p.segment_scale_jitter = jitter;
  p.range_of_motion = 1.0;
  p.time_warp = 0;
  p.reaction_lag_s = 0;
  p.noise_mm = 0;
  return p;
}

// Group centres without smoothing.
GroupSeries centres(const Recording& r, const ResolvedGroups& g) { return group_series(r, g, 1); }

bool same_recording(const Recording& a, const Recording& b) {
  if (a.frame_count() != b.frame_count() || a.marker_count() != b.marker_count()) return false;
  for (std::size_t f = 0; f < a.frame_count(); ++f) {
    for (std::size_t m = 0; m < a.marker_count(); ++m) {
      if (a.valid(f, m) != b.valid(f, m)) return false;
      if (a.valid(f, m) && a.position(f, m) != b.position(f, m)) return false;
    }
  }
  return true;
}

TEST(SynthUser, TheSameSeedGivesTheSameUserAndAnotherSeedAnother) {
  const Actor actor = punch_actor();
  SyntheticUserParams p;
  p.occlusion_rate = 0.05;
  p.seed = 42;
  const SyntheticUser a = synthesize_user(actor.recording, actor.groups, p);
  const SyntheticUser b = synthesize_user(actor.recording, actor.groups, p);
  EXPECT_TRUE(same_recording(a.user, b.user));
  EXPECT_EQ(a.actor_frame, b.actor_frame);
  EXPECT_EQ(a.segment_scale, b.segment_scale);
  p.seed = 43;
  const SyntheticUser c = synthesize_user(actor.recording, actor.groups, p);
  EXPECT_FALSE(same_recording(a.user, c.user));
  EXPECT_NE(a.segment_scale, c.segment_scale);
  EXPECT_EQ(a.user.layout().labels, actor.recording.layout().labels);
  EXPECT_DOUBLE_EQ(a.user.rate_hz(), actor.recording.rate_hz());
}

TEST(SynthUser, BoneLengthsAreScaledAsAsked) {
  const Actor actor = punch_actor();
  const GroupSeries a = centres(actor.recording, actor.groups);
  for (const auto& [scale, jitter] : {std::pair{0.85, 0.0}, std::pair{1.3, 0.0}, std::pair{0.85, 0.1}}) {
    SCOPED_TRACE(scale);
    SCOPED_TRACE(jitter);
    const SyntheticUser user = synthesize_user(actor.recording, actor.groups, body_only(scale, jitter));
    ASSERT_EQ(user.user.frame_count(), actor.recording.frame_count());
    const GroupSeries u = centres(user.user, actor.groups);
    bool some_jitter = false;
    for (const GroupSegment& s : group_segment_tree()) {
      const auto parent = static_cast<std::size_t>(actor.groups.index_of(s.parent));
      const auto child = static_cast<std::size_t>(actor.groups.index_of(s.child));
      const double expected = user.segment_scale[child];
      EXPECT_GE(expected, scale * (1 - jitter) - 1e-12);
      EXPECT_LE(expected, scale * (1 + jitter) + 1e-12);
      if (std::abs(expected - scale) > 1e-3) some_jitter = true;
      for (std::size_t f = 0; f < u.frames(); f += 7) {
        const double actor_length = (a.position[child][f] - a.position[parent][f]).norm();
        const double user_length = (u.position[child][f] - u.position[parent][f]).norm();
        EXPECT_NEAR(user_length, expected * actor_length, 1e-3 * actor_length)
            << s.parent << "->" << s.child << " " << f;
      }
    }
    EXPECT_EQ(some_jitter, jitter > 0);
    // The pelvis keeps its place on the floor, its height scaled.
    const auto pelvis = static_cast<std::size_t>(actor.groups.index_of("pelvis"));
    EXPECT_NEAR(u.position[pelvis][0].z(), scale * a.position[pelvis][0].z(), 1e-2);
    EXPECT_NEAR(u.position[pelvis][0].x(), a.position[pelvis][0].x(), 1e-2);
  }
}

TEST(SynthUser, MarkersKeepTheirScaledOffsetsFromTheirGroupCentre) {
  const Actor actor = punch_actor();
  const SyntheticUser user = synthesize_user(actor.recording, actor.groups, body_only(1.2, 0.0));
  const GroupSeries a = centres(actor.recording, actor.groups), u = centres(user.user, actor.groups);
  for (std::size_t g = 0; g < actor.groups.size(); ++g) {
    for (std::size_t m : actor.groups.markers[g]) {
      for (std::size_t f = 0; f < u.frames(); f += 11) {
        const Eigen::Vector3d actor_offset = actor.recording.position(f, m).cast<double>() - a.position[g][f];
        const Eigen::Vector3d user_offset = user.user.position(f, m).cast<double>() - u.position[g][f];
        EXPECT_LT((user_offset - 1.2 * actor_offset).norm(), 1e-2) << actor.groups.names[g] << " " << f;
      }
    }
  }
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(SynthUser, AReducedRangeOfMotionTurnsEverySegmentLess) {
  const Actor actor = punch_actor();
  SyntheticUserParams p = body_only(1.0, 0.0);
  p.range_of_motion = 0.6;
  const SyntheticUser user = synthesize_user(actor.recording, actor.groups, p);
  const GroupSeries a = centres(actor.recording, actor.groups), u = centres(user.user, actor.groups);
  for (const GroupSegment& s : group_segment_tree()) {
    const auto parent = static_cast<std::size_t>(actor.groups.index_of(s.parent));
    const auto child = static_cast<std::size_t>(actor.groups.index_of(s.child));
    const Eigen::Vector3d a0 = a.position[child][0] - a.position[parent][0];
    const Eigen::Vector3d u0 = u.position[child][0] - u.position[parent][0];
    for (std::size_t f = 0; f < a.frames(); ++f) {
      // Slerp: the user's turn from the rest direction is 0.6 of the actor's.
      const double actor_turn = angle_between(a0, a.position[child][f] - a.position[parent][f]);
      const double user_turn = angle_between(u0, u.position[child][f] - u.position[parent][f]);
      EXPECT_NEAR(user_turn, 0.6 * actor_turn, 1e-3) << s.parent << "->" << s.child << " " << f;
    }
  }
}

TEST(SynthUser, TheLessRangeTheShorterThePunch) {
  // The fist's forward travel. Not proportional to the range: the elbow opens as the
  // shoulder lifts, and part of each compensates the other (measured: 0.85 of the
  // actor's at 0.6, 0.61 at 0.3). A kick loses more (synthetic_user_realdata_test).
  const Actor actor = punch_actor();
  const auto hand = static_cast<std::size_t>(actor.groups.index_of("right_hand"));
  const auto reach = [&](double range) {
    SyntheticUserParams p = body_only(1.0, 0.0);
    p.range_of_motion = range;
    const GroupSeries u = centres(synthesize_user(actor.recording, actor.groups, p).user, actor.groups);
    double forward = 0;
    for (std::size_t f = 0; f < u.frames(); ++f)
      forward = std::max(forward, u.position[hand][f].y() - u.position[hand][0].y());
    return forward;
  };
  const double full = reach(1.0), most = reach(0.6), little = reach(0.3);
  EXPECT_GT(full, 200.0);
  EXPECT_LT(most, 0.9 * full);
  EXPECT_LT(little, 0.7 * full);
  EXPECT_LT(little, most);
  // At 0 no segment turns; what is left comes from the distances between group centres,
  // which are not joints and change as the elbow opens (measured 51 mm).
  EXPECT_LT(reach(0.0), 0.3 * full);
}

TEST(SynthUser, TheTruthIsMonotoneAndFollowsTheWarpAndTheLag) {
  const Actor actor = punch_actor();
  const double rate = actor.recording.rate_hz();
  const auto last = static_cast<double>(actor.recording.frame_count() - 1);
  SyntheticUserParams p;
  p.reaction_lag_s = 0.3;
  p.time_warp = 0.2;
  const SyntheticUser user = synthesize_user(actor.recording, actor.groups, p);
  ASSERT_EQ(user.actor_frame.size(), user.user.frame_count());
  const double lag_frames = p.reaction_lag_s * rate;  // 9
  EXPECT_EQ(user.user.frame_count(), static_cast<std::size_t>(std::floor(lag_frames + last + 1e-9)) + 1);
  double largest_shift = 0;
  for (std::size_t k = 0; k < user.actor_frame.size(); ++k) {
    const double t = user.actor_frame[k];
    if (static_cast<double>(k) < lag_frames - 1e-9) {
      EXPECT_EQ(t, -1.0) << k;
      continue;
    }
    ASSERT_GE(t, 0.0) << k;
    if (k > 0 && user.actor_frame[k - 1] >= 0) {
      EXPECT_GT(t, user.actor_frame[k - 1]) << k;
    }
    // The warp moves the actor's clock by at most A T / (2 pi) each way (twice that in
    // total, from sin(.) - sin(phase)), and its local rate stays within 1 +- A.
    largest_shift = std::max(largest_shift, std::abs(t - (static_cast<double>(k) - lag_frames)));
    if (k > 0 && user.actor_frame[k - 1] >= 0) {
      const double step = t - user.actor_frame[k - 1];
      EXPECT_GE(step, 1 - p.time_warp - 1e-9);
      EXPECT_LE(step, 1 + p.time_warp + 1e-9);
    }
  }
  EXPECT_EQ(user.actor_frame[static_cast<std::size_t>(lag_frames)], 0.0);
  EXPECT_NEAR(user.actor_frame.back(), last, 1.0);
  const double bound = 2 * p.time_warp * last / (2 * std::numbers::pi);
  EXPECT_LE(largest_shift, bound + 1e-6);
  EXPECT_GT(largest_shift, 0.25 * bound);  // the warp does warp
}

TEST(SynthUser, EachFrameShowsTheActorAtItsTrueFrame) {
  // With the actor's body and no noise, user frame k is the actor interpolated at the
  // truth (the starting pose during the lag).
  const Actor actor = punch_actor();
  SyntheticUserParams p = body_only(1.0, 0.0);
  p.time_warp = 0.15;
  p.reaction_lag_s = 0.2;
  const SyntheticUser user = synthesize_user(actor.recording, actor.groups, p);
  for (std::size_t k = 0; k < user.user.frame_count(); ++k) {
    const double t = std::max(0.0, user.actor_frame[k]);
    const auto f0 = static_cast<std::size_t>(std::floor(t));
    const std::size_t f1 = std::min(actor.recording.frame_count() - 1, f0 + 1);
    const double w = t - static_cast<double>(f0);
    for (std::size_t m = 0; m < user.user.marker_count(); ++m) {
      const Eigen::Vector3d expected =
          (1 - w) * actor.recording.position(f0, m).cast<double>() + w * actor.recording.position(f1, m).cast<double>();
      EXPECT_LT((user.user.position(k, m).cast<double>() - expected).norm(), 1e-2) << k << " " << m;
    }
  }
}

TEST(SynthUser, NoiseHasTheStatedStandardDeviation) {
  const Actor actor = punch_actor(5);
  SyntheticUserParams p;
  p.noise_mm = 0;
  const SyntheticUser clean = synthesize_user(actor.recording, actor.groups, p);
  p.noise_mm = 3;
  const SyntheticUser noisy = synthesize_user(actor.recording, actor.groups, p);
  ASSERT_EQ(clean.user.frame_count(), noisy.user.frame_count());
  double sum = 0, sum_sq = 0;
  std::size_t count = 0;
  for (std::size_t f = 0; f < clean.user.frame_count(); ++f) {
    for (std::size_t m = 0; m < clean.user.marker_count(); ++m) {
      const Eigen::Vector3f d = noisy.user.position(f, m) - clean.user.position(f, m);
      for (int axis = 0; axis < 3; ++axis) {
        sum += d[axis];
        sum_sq += static_cast<double>(d[axis]) * d[axis];
        ++count;
      }
    }
  }
  const double mean = sum / static_cast<double>(count);
  const double sd = std::sqrt(sum_sq / static_cast<double>(count) - mean * mean);
  EXPECT_GT(count, 30000u);
  EXPECT_NEAR(mean, 0.0, 0.1);
  EXPECT_NEAR(sd, 3.0, 0.1);
}

TEST(SynthUser, OcclusionHitsTheStatedFractionInBursts) {
  const Actor actor = punch_actor(10);
  SyntheticUserParams p;
  EXPECT_EQ(synthesize_user(actor.recording, actor.groups, p).user.invalid_sample_count(), 0u);
  for (const double rate : {0.05, 0.2}) {
    SCOPED_TRACE(rate);
    p.occlusion_rate = rate;
    const SyntheticUser user = synthesize_user(actor.recording, actor.groups, p);
    const double samples = static_cast<double>(user.user.frame_count() * user.user.marker_count());
    EXPECT_NEAR(static_cast<double>(user.user.invalid_sample_count()) / samples, rate, 0.25 * rate);
    // Bursts: runs of invalid frames per marker, mean about 0.2 s = 6 frames at 30 Hz.
    std::size_t runs = 0, run_frames = 0;
    for (std::size_t m = 0; m < user.user.marker_count(); ++m) {
      for (std::size_t f = 0; f < user.user.frame_count(); ++f) {
        if (user.user.valid(f, m)) continue;
        ++run_frames;
        if (f == 0 || user.user.valid(f - 1, m)) ++runs;
      }
    }
    ASSERT_GT(runs, 0u);
    const double mean_run = static_cast<double>(run_frames) / static_cast<double>(runs);
    EXPECT_GT(mean_run, 4.0);
    EXPECT_LT(mean_run, 8.0);
  }
}

TEST(SynthUser, RefusesParametersOutOfRange) {
  const Actor actor = punch_actor(1);
  const auto with = [](auto change) {
    SyntheticUserParams p;
    change(p);
    return p;
  };
  EXPECT_THROW(synthesize_user(actor.recording, actor.groups, with([](auto& p) { p.body_scale = 0; })),
               std::invalid_argument);
  EXPECT_THROW(synthesize_user(actor.recording, actor.groups, with([](auto& p) { p.range_of_motion = 1.5; })),
               std::invalid_argument);
  EXPECT_THROW(synthesize_user(actor.recording, actor.groups, with([](auto& p) { p.time_warp = 1.0; })),
               std::invalid_argument);
  EXPECT_THROW(synthesize_user(actor.recording, actor.groups, with([](auto& p) { p.reaction_lag_s = -0.1; })),
               std::invalid_argument);
  EXPECT_THROW(synthesize_user(actor.recording, actor.groups, with([](auto& p) { p.noise_mm = -1; })),
               std::invalid_argument);
  EXPECT_THROW(synthesize_user(actor.recording, actor.groups, with([](auto& p) { p.occlusion_rate = 0.95; })),
               std::invalid_argument);
  EXPECT_THROW(
      synthesize_user(actor.recording, actor.groups, with([](auto& p) { p.segment_scale_jitter = std::nan(""); })),
      std::invalid_argument);
  EXPECT_THROW(synthesize_user(slice_frames(actor.recording, 0, 1), actor.groups, {}), std::invalid_argument);
}

}  // namespace
}  // namespace kata
