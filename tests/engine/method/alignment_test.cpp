// Alignment against a known answer: synthetic users of the embedded punch actor whose
// true actor frame is known for every frame (warp, lag, noise), scaled and turned
// bodies, an unrelated motion, and inputs too poor to align.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "engine/core/resample.hpp"
#include "engine/method/alignment.hpp"
#include "engine/synth/minimum_jerk_actor.hpp"
#include "engine/synth/synthetic_user.hpp"

namespace kata {
namespace {

constexpr double kRate = 30.0;
constexpr int kWindow = 5;

struct Actor {
  Recording recording;
  ResolvedGroups groups;
  GroupSeries series;
};

Actor punch_actor(int repetitions = 2) {
  Actor a;
  a.recording = resample(synthesize_punch_actor({120.0, repetitions}), kRate);
  a.groups = resolve_groups(*guess_group_set(a.recording.layout()), a.recording.layout());
  a.series = group_series(a.recording, a.groups, kWindow);
  return a;
}

// The user imitates fully with the actor's body: only time (warp, lag) and noise differ.
SyntheticUserParams same_body(std::uint32_t seed) {
  SyntheticUserParams p;
  p.seed = seed;
  p.body_scale = 1.0;
  p.segment_scale_jitter = 0.0;
  p.range_of_motion = 1.0;
  return p;
}

// |paired actor frame - true actor frame| for every user frame that has a truth.
std::vector<double> pairing_errors(const FramePairs& pairs, const std::vector<double>& truth) {
  std::vector<double> err;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const double t = truth[pairs.user_frame[k]];
    if (t >= 0) err.push_back(std::abs(static_cast<double>(pairs.actor_frame[k]) - t));
  }
  std::sort(err.begin(), err.end());
  return err;
}

double quantile(const std::vector<double>& sorted, double q) {
  return sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(q * static_cast<double>(sorted.size())))];
}

GroupSeries transformed(GroupSeries s, const Eigen::Matrix3d& m) {
  for (auto& group : s.position) {
    for (Eigen::Vector3d& p : group) p = m * p;
  }
  return s;
}

void expect_monotone_and_complete(const FramePairs& pairs, std::size_t user_frames, std::size_t actor_frames) {
  // The ends: the path joins the first frames and the last, but each user frame gets the
  // middle of its run of actor frames, so the ends may sit a little inside.
  ASSERT_EQ(pairs.size(), user_frames);
  EXPECT_LE(pairs.actor_frame.front(), 3u);
  EXPECT_LT(pairs.actor_frame.back(), actor_frames);
  EXPECT_GE(pairs.actor_frame.back() + 4, actor_frames);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    EXPECT_EQ(pairs.user_frame[k], k);
    if (k > 0) {
      EXPECT_GE(pairs.actor_frame[k], pairs.actor_frame[k - 1]) << k;
    }
  }
}

// DTW of the synthetic user `p` against the actor: the pairs are complete and monotone,
// and within the given error quantiles (frames) of the truth.
void expect_dtw_recovers_the_truth(const Actor& actor, const SyntheticUserParams& p, double median, double p90,
                                   double max_cost, const DtwParams& params = {}) {
  const SyntheticUser user = synthesize_user(actor.recording, actor.groups, p);
  const FramePairs pairs = align_dtw(group_series(user.user, actor.groups, kWindow), actor.series, params);
  expect_monotone_and_complete(pairs, user.user.frame_count(), actor.series.frames());
  const std::vector<double> err = pairing_errors(pairs, user.actor_frame);
  EXPECT_LE(quantile(err, 0.5), median);
  EXPECT_LE(quantile(err, 0.9), p90);
  EXPECT_LT(pairs.mean_cost, max_cost);
}

// The actor's body with a known time warp, lag and noise.
SyntheticUserParams warped_same_body(std::uint32_t seed) {
  SyntheticUserParams p = same_body(seed);
  p.time_warp = 0.2;
  p.reaction_lag_s = 0.2;
  p.noise_mm = 3.0;
  return p;
}

TEST(AlignDtw, RecoversAKnownTimeWarpWithLagAndNoise) {
  const Actor actor = punch_actor();
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    expect_dtw_recovers_the_truth(actor, warped_same_body(seed), 1.0, 4.0, 0.1);
  }
}

TEST(AlignDtw, RecoversTheWarpOfAShorterStifferUser) {
  // The default synthetic user: 0.85 of the actor's size with +-10 % per segment, 60 %
  // of the range of motion, 15 % tempo change, 0.2 s lag, 3 mm noise.
  const Actor actor = punch_actor();
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    SyntheticUserParams p;
    p.seed = seed;
    expect_dtw_recovers_the_truth(actor, p, 2.0, 4.0, 0.6);
  }
}

// The pose path (training's default, DtwPath::kPose) pairs frames that look alike. A
// user with the actor's body and range of motion looks like the actor at the same
// phase, so it recovers the true frames as the phase path does.
TEST(AlignDtw, ThePosePathRecoversAKnownTimeWarpOfTheActorsOwnBody) {
  const Actor actor = punch_actor();
  DtwParams pose;
  pose.path = DtwPath::kPose;
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    // Measured: median at most 1, p90 up to 5.9 frames (three of the five seeds above 4,
    // where the phase path stays within 4: the pose path has no velocity term to tell
    // apart frames that look alike).
    expect_dtw_recovers_the_truth(actor, warped_same_body(seed), 1.0, 6.0, 0.1, pose);
  }
}

TEST(AlignDtw, PairsStayInsideTheBand) {
  const Actor actor = punch_actor();
  SyntheticUserParams p = same_body(3);
  p.time_warp = 0.3;
  const SyntheticUser user = synthesize_user(actor.recording, actor.groups, p);
  DtwParams params;
  params.band_fraction = 0.05;
  const FramePairs pairs = align_dtw(group_series(user.user, actor.groups, kWindow), actor.series, params);
  const double n = static_cast<double>(pairs.size()), m = static_cast<double>(actor.series.frames());
  const double slope = (m - 1) / (n - 1), half_width = std::ceil(params.band_fraction * std::max(n, m));
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    EXPECT_LE(std::abs(static_cast<double>(pairs.actor_frame[k]) - slope * static_cast<double>(k)), half_width + 1)
        << k;
  }
}

// The band's limits against their definition, checked by multiplication rather than
// by the division dtw_band uses: lo = max(0, floor(c) - w), hi = min(m-1, ceil(c) + w),
// c = i (m-1) / (n-1), for every shape up to 160 x 160 frames.
TEST(DtwBand, LimitsAreTheExactFloorAndCeilingOfTheDiagonalForEveryShape) {
  for (std::size_t n = 2; n <= 160; ++n) {
    for (std::size_t m = 2; m <= 160; ++m) {
      const DtwBand band = dtw_band(n, m, 0.25);
      ASSERT_EQ(band.lo.size(), n);
      ASSERT_EQ(band.hi.size(), n);
      // w: the smallest k >= 1 with k (n-1) >= m-1 and k >= max(n, m) / 4.
      std::size_t w = 1;
      while (w * (n - 1) < m - 1 || 4 * w < std::max(n, m)) ++w;
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t numerator = i * (m - 1), denominator = n - 1;
        std::size_t floor_c = 0;
        while ((floor_c + 1) * denominator <= numerator) ++floor_c;
        const std::size_t ceil_c = floor_c * denominator == numerator ? floor_c : floor_c + 1;
        ASSERT_EQ(band.lo[i], floor_c > w ? floor_c - w : 0) << n << " x " << m << ", row " << i;
        ASSERT_EQ(band.hi[i], std::min(m - 1, ceil_c + w)) << n << " x " << m << ", row " << i;
      }
      ASSERT_EQ(band.lo.front(), 0u);
      ASSERT_EQ(band.hi.back(), m - 1);
    }
  }
  // The shape that overran the cost array on aarch64 (kata train, HDM05 bk's throw as a
  // user take of bd's kick at 30 Hz): row 120's c is exactly 40.
  const DtwBand band = dtw_band(121, 41, 0.25);
  EXPECT_EQ(band.lo[120], 9u);
  EXPECT_EQ(band.hi[120], 40u);
}

TEST(DtwBand, RefusesFewerThanTwoFramesAndANonPositiveFraction) {
  EXPECT_THROW(dtw_band(1, 10, 0.25), std::invalid_argument);
  EXPECT_THROW(dtw_band(10, 1, 0.25), std::invalid_argument);
  EXPECT_THROW(dtw_band(10, 10, 0.0), std::invalid_argument);
  EXPECT_THROW(dtw_band(10, 10, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  // A huge fraction is the whole matrix, not an overflow.
  const DtwBand whole = dtw_band(10, 20, 1e300);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(whole.lo[i], 0u);
    EXPECT_EQ(whole.hi[i], 19u);
  }
}

TEST(AlignSync, RecoversAKnownLag) {
  const Actor actor = punch_actor();
  for (const double lag_s : {0.0, 0.1, 0.2, 0.4}) {
    SCOPED_TRACE(lag_s);
    SyntheticUserParams p;  // other body, smaller range of motion, noise; no tempo change
    p.seed = 11;
    p.time_warp = 0.0;
    p.reaction_lag_s = lag_s;
    const SyntheticUser user = synthesize_user(actor.recording, actor.groups, p);
    const FramePairs pairs = align_sync(group_series(user.user, actor.groups, kWindow), actor.series, 20);
    const double truth = lag_s * kRate;
    EXPECT_NEAR(pairs.lag_frames, truth, 1.0);
    const auto lag = static_cast<std::size_t>(std::lround(pairs.lag_frames));
    ASSERT_FALSE(pairs.user_frame.empty());
    EXPECT_EQ(pairs.user_frame.front(), lag);
    for (std::size_t k = 0; k < pairs.size(); ++k) EXPECT_EQ(pairs.user_frame[k] - pairs.actor_frame[k], lag);
    EXPECT_GE(pairs.evidence.energy_agreement, kMinEnergyAgreement);
    EXPECT_LE(pairs.evidence.path_disagreement, kMaxPathDisagreement);
  }
}

TEST(AlignSync, RefusesALagOutsideItsRangeByTheCost) {
  // The true lag (0.6 s = 18 frames) is beyond the 5 frames searched: the best lag
  // found is the largest allowed one, and it is worse than the true one.
  const Actor actor = punch_actor();
  SyntheticUserParams p = same_body(2);
  p.time_warp = 0.0;
  p.reaction_lag_s = 0.6;
  const SyntheticUser user = synthesize_user(actor.recording, actor.groups, p);
  const GroupSeries user_series = group_series(user.user, actor.groups, kWindow);
  AlignmentCriteria any;
  any.min_energy_agreement = 0;
  any.max_path_disagreement = std::numeric_limits<double>::infinity();
  const FramePairs short_search = align_sync(user_series, actor.series, 5, any);
  const FramePairs full_search = align_sync(user_series, actor.series, 25, any);
  EXPECT_NEAR(short_search.lag_frames, 5.0, 0.5);
  EXPECT_NEAR(full_search.lag_frames, 18.0, 1.0);
  EXPECT_GT(short_search.mean_cost, 2 * full_search.mean_cost);
  EXPECT_THROW(align_sync(user_series, actor.series, -1), std::invalid_argument);
}

TEST(AlignFeatures, ABodyScaledBy1_3GivesTheSamePairing) {
  const Actor actor = punch_actor();
  SyntheticUserParams p;
  p.seed = 5;
  const GroupSeries user = group_series(synthesize_user(actor.recording, actor.groups, p).user, actor.groups, kWindow);
  const GroupSeries tall = transformed(user, 1.3 * Eigen::Matrix3d::Identity());
  const FramePairs a = align_dtw(user, actor.series), b = align_dtw(tall, actor.series);
  EXPECT_EQ(a.actor_frame, b.actor_frame);
  EXPECT_NEAR(a.mean_cost, b.mean_cost, 1e-9);
  const FramePairs sa = align_sync(user, actor.series, 15), sb = align_sync(tall, actor.series, 15);
  EXPECT_EQ(sa.actor_frame, sb.actor_frame);
  EXPECT_NEAR(sa.lag_frames, sb.lag_frames, 1e-9);
}

TEST(AlignFeatures, ASyntheticUserScaledBy1_3AlignsLikeOneOfTheActorsSize) {
  // Through the synthetic user: every segment x1.3 (no jitter) against x1.0, same seed.
  const Actor actor = punch_actor();
  SyntheticUserParams p;
  p.seed = 9;
  p.segment_scale_jitter = 0;
  p.body_scale = 1.0;
  const SyntheticUser normal = synthesize_user(actor.recording, actor.groups, p);
  p.body_scale = 1.3;
  const SyntheticUser tall = synthesize_user(actor.recording, actor.groups, p);
  const FramePairs a = align_dtw(group_series(normal.user, actor.groups, kWindow), actor.series);
  const FramePairs b = align_dtw(group_series(tall.user, actor.groups, kWindow), actor.series);
  ASSERT_EQ(a.size(), b.size());
  std::size_t same = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    same += a.actor_frame[k] == b.actor_frame[k] ? 1 : 0;
    EXPECT_LE(std::abs(static_cast<double>(a.actor_frame[k]) - static_cast<double>(b.actor_frame[k])), 2.0) << k;
  }
  // The noise (3 mm on smaller and larger segments) is all that differs.
  EXPECT_GE(static_cast<double>(same), 0.9 * static_cast<double>(a.size()));
  EXPECT_NEAR(a.mean_cost, b.mean_cost, 0.02);
}

TEST(AlignFeatures, FacingAnotherWayGivesTheSamePairing) {
  const Actor actor = punch_actor();
  SyntheticUserParams p;
  p.seed = 4;
  const GroupSeries user = group_series(synthesize_user(actor.recording, actor.groups, p).user, actor.groups, kWindow);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const GroupSeries turned = transformed(user, turn);
  const AlignmentFeatures f = alignment_features(user, group_segment_tree());
  const AlignmentFeatures g = alignment_features(turned, group_segment_tree());
  EXPECT_NEAR(std::remainder(g.heading_rad - f.heading_rad - 2.0, 2 * std::numbers::pi), 0.0, 1e-9);
  for (std::size_t i = 0; i < f.change.size(); ++i) EXPECT_LT((f.change[i] - g.change[i]).norm(), 1e-9);
  const FramePairs a = align_dtw(user, actor.series), b = align_dtw(turned, actor.series);
  EXPECT_EQ(a.actor_frame, b.actor_frame);
  EXPECT_NEAR(a.mean_cost, b.mean_cost, 1e-9);
}

TEST(AlignFeatures, TheActorsOwnSeriesCostsNothing) {
  const Actor actor = punch_actor();
  const FramePairs pairs = align_dtw(actor.series, actor.series);
  for (std::size_t k = 0; k < pairs.size(); ++k) EXPECT_EQ(pairs.actor_frame[k], k);
  EXPECT_LT(pairs.mean_cost, 1e-12);
  const FramePairs sync = align_sync(actor.series, actor.series, 10);
  EXPECT_EQ(sync.lag_frames, 0.0);
  EXPECT_EQ(sync.size(), actor.series.frames());
}

TEST(AlignFeatures, WeightsFavourTheSegmentsThatMove) {
  const Actor actor = punch_actor();
  const AlignmentFeatures f = alignment_features(actor.series, group_segment_tree());
  const std::vector<double> w = segment_weights(f, f);
  double sum = 0;
  for (double x : w) sum += x;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  const auto weight_of = [&](const char* child) {
    for (std::size_t s = 0; s < f.segments.size(); ++s) {
      if (std::string(f.segments[s].child) == child) return w[s];
    }
    return -1.0;
  };
  // The punching forearm moves; the left shank, longer, hardly does (the knees bend by
  // 8 degrees).
  EXPECT_GT(weight_of("right_forearm"), 5 * weight_of("left_shank"));
}

// A figure standing in the punch actor's first pose that swings its straight left leg
// forward and up by `amplitude` radians and back (thigh, shank and foot turn together
// about the pelvis centre): a kick, not a punch.
GroupSeries leg_swing(const GroupSeries& pose, std::size_t frames, double amplitude) {
  GroupSeries s;
  s.rate_hz = pose.rate_hz;
  s.names = pose.names;
  s.position.assign(pose.names.size(), std::vector<Eigen::Vector3d>(frames));
  s.speed.assign(pose.names.size(), std::vector<double>(frames, 0.0));
  const auto index = [&](const char* name) {
    return static_cast<std::size_t>(std::find(s.names.begin(), s.names.end(), name) - s.names.begin());
  };
  const std::size_t pelvis = index("pelvis");
  const std::vector<std::size_t> leg = {index("left_thigh"), index("left_shank"), index("left_foot")};
  for (std::size_t f = 0; f < frames; ++f) {
    const double tau = static_cast<double>(f) / static_cast<double>(frames - 1);
    const double angle = amplitude * (minimum_jerk(2 * tau) - minimum_jerk(2 * tau - 1));  // up, then down
    const Eigen::Matrix3d lift = Eigen::AngleAxisd(-angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
    for (std::size_t g = 0; g < s.names.size(); ++g) {
      const Eigen::Vector3d& p = pose.position[g][0];
      const bool swings = std::find(leg.begin(), leg.end(), g) != leg.end();
      s.position[g][f] = swings ? Eigen::Vector3d(pose.position[pelvis][0] + lift * (p - pose.position[pelvis][0])) : p;
    }
  }
  return s;
}

TEST(AlignFailure, AnUnrelatedMotionThrowsAlignmentError) {
  const Actor actor = punch_actor(1);
  const GroupSeries swing = leg_swing(actor.series, actor.series.frames(), 2.0);  // 115 degrees
  try {
    align_dtw(swing, actor.series);
    FAIL() << "a leg swing aligned with a punch";
  } catch (const AlignmentError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("do not show the same motion"), std::string::npos) << what;
    // The evidence is named: which parts move in each, and where the path is worst.
    EXPECT_NE(what.find("energy agreement"), std::string::npos) << what;
    EXPECT_NE(what.find("is below the limit 0.690"), std::string::npos) << what;
    EXPECT_NE(what.find("the user moves left_thigh->left_shank"), std::string::npos) << what;
    EXPECT_NE(what.find("worst at user frames"), std::string::npos) << what;
  }
  EXPECT_THROW(align_sync(swing, actor.series, 10), AlignmentError);
  // A smaller swing of the same leg is no more the punch: the energy goes to the leg
  // whatever its amplitude, while the path disagreement grows with it.
  DtwParams any;
  any.criteria.min_energy_agreement = 0;
  any.criteria.max_path_disagreement = std::numeric_limits<double>::infinity();
  const FramePairs high = align_dtw(swing, actor.series, any);
  const FramePairs low = align_dtw(leg_swing(actor.series, actor.series.frames(), 1.4), actor.series, any);
  EXPECT_LT(high.evidence.energy_agreement, kMinEnergyAgreement);
  EXPECT_LT(low.evidence.energy_agreement, kMinEnergyAgreement);
  EXPECT_LT(low.evidence.path_disagreement, high.evidence.path_disagreement);
  EXPECT_GT(low.evidence.path_disagreement, 0.5);
}

TEST(AlignFailure, TooShortRecordingsThrowAlignmentError) {
  const Actor actor = punch_actor(1);
  GroupSeries short_one = actor.series;
  for (auto& p : short_one.position) p.resize(kMinAlignmentFrames - 1);
  for (auto& v : short_one.speed) v.resize(kMinAlignmentFrames - 1);
  EXPECT_THROW(align_dtw(short_one, actor.series), AlignmentError);
  EXPECT_THROW(align_dtw(actor.series, short_one), AlignmentError);
  EXPECT_THROW(align_sync(short_one, actor.series, 3), AlignmentError);
  try {
    align_dtw(short_one, actor.series);
  } catch (const AlignmentError& e) {
    EXPECT_NE(std::string(e.what()).find("user recording is too short: 9 frames"), std::string::npos) << e.what();
  }
}

TEST(AlignFailure, MissingGroupsThrowAlignmentError) {
  const Actor actor = punch_actor(1);
  const auto keep_only = [&](const std::vector<std::string>& names) {
    GroupSeries s;
    s.rate_hz = actor.series.rate_hz;
    for (std::size_t g = 0; g < actor.series.names.size(); ++g) {
      if (std::find(names.begin(), names.end(), actor.series.names[g]) == names.end()) continue;
      s.names.push_back(actor.series.names[g]);
      s.position.push_back(actor.series.position[g]);
      s.speed.push_back(actor.series.speed[g]);
    }
    return s;
  };
  // Trunk only: two segments.
  EXPECT_THROW(align_dtw(keep_only({"pelvis", "torso", "head"}), actor.series), AlignmentError);
  // Both arms and the trunk, but no left/right pair to find the heading from... the
  // upper arms are a pair, so this one aligns with itself:
  const GroupSeries upper = keep_only({"pelvis", "torso", "head", "left_upper_arm", "right_upper_arm", "left_forearm"});
  EXPECT_NO_THROW(align_dtw(upper, upper));
  // ...while a left side only has no heading.
  const GroupSeries left =
      keep_only({"pelvis", "torso", "head", "left_upper_arm", "left_forearm", "left_thigh", "left_shank"});
  EXPECT_THROW(align_dtw(left, left), AlignmentError);
  // Groups of other names share no segment with the standard ones.
  GroupSeries renamed = actor.series;
  for (std::string& name : renamed.names) name = "part_" + name;
  EXPECT_THROW(align_dtw(renamed, actor.series), AlignmentError);
}

}  // namespace
}  // namespace kata
