// Alignment on real recordings: HDM05 left front kicks by three actors (bd, bk, dg)
// against each other and against HDM05 basketball throws, at the paper's 30 Hz. These
// tests re-measure the calibration of kMaxMeanAlignmentCost stated in alignment.hpp.
#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/resample.hpp"
#include "engine/io/asf_amc.hpp"
#include "engine/method/alignment.hpp"
#include "engine/synth/synthetic_user.hpp"
#include "tests/support/mocap_data.hpp"

namespace kata {
namespace {

struct Clip {
  std::string name;  // e.g. "bd kick 002"
  std::string actor;
  GroupSeries series;
  std::size_t kick_peak = 0;  // frame of the highest left foot
};

class AlignRealData : public test::RealData {
 protected:
  Clip load(const std::string& motion, const std::string& actor, int take) {
    const std::string dir = motion == "kick" ? "asfamc/hdm05_kickLFront/" : "asfamc/hdm05_throwBasketball/";
    const std::string cls = motion == "kick" ? "kickLFront1Reps" : "throwBasketball";
    char number[16];
    std::snprintf(number, sizeof number, "%03d", take);
    const AsfSkeleton skeleton = read_asf(path(dir + "HDM_" + actor + ".asf"));
    const Recording r =
        resample(read_amc(path(dir + "HDM_" + actor + "_" + cls + "_" + number + "_120.amc"), skeleton, 120.0), 30.0);
    const ResolvedGroups groups = resolve_groups(*guess_group_set(r.layout()), r.layout());
    Clip c{actor + " " + motion + " " + number, actor, group_series(r, groups, 5), 0};
    const auto foot = static_cast<std::size_t>(groups.index_of("left_foot"));
    for (std::size_t f = 0; f < c.series.frames(); ++f) {
      if (c.series.position[foot][f].z() > c.series.position[foot][c.kick_peak].z()) c.kick_peak = f;
    }
    return c;
  }
  // Takes as numbered in the README: kicks bd 1-6, bk 7-12, dg 13-18; throws bd 1-3,
  // bk 4-6, dg 7-9.
  std::vector<Clip> clips(const std::string& motion, const std::string& actor) {
    const int per_actor = motion == "kick" ? 6 : 3;
    const int first = 1 + per_actor * (actor == "bd" ? 0 : actor == "bk" ? 1 : 2);
    std::vector<Clip> out;
    for (int take = first; take < first + per_actor; ++take) out.push_back(load(motion, actor, take));
    return out;
  }
  std::vector<Clip> all(const std::string& motion) {
    std::vector<Clip> out;
    for (const char* actor : {"bd", "bk", "dg"}) {
      for (Clip& c : clips(motion, actor)) out.push_back(std::move(c));
    }
    return out;
  }
};

DtwParams unlimited() {
  DtwParams p;
  p.criteria.max_mean_cost = std::numeric_limits<double>::infinity();
  return p;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

void expect_monotone_and_complete(const FramePairs& pairs, const Clip& user, const Clip& actor) {
  // Every user frame once, in order; actor frames in range and never going back. (The
  // path runs from the first pair of frames to the last, but a user frame paired with a
  // run of actor frames gets the run's middle, so the ends need not be 0 and m - 1.)
  ASSERT_EQ(pairs.size(), user.series.frames());
  for (std::size_t k = 0; k < pairs.size(); ++k) EXPECT_EQ(pairs.user_frame[k], k);
  EXPECT_LT(pairs.actor_frame.back(), actor.series.frames());
  for (std::size_t k = 1; k < pairs.size(); ++k) EXPECT_GE(pairs.actor_frame[k], pairs.actor_frame[k - 1]);
}

TEST_F(AlignRealData, AKickByBdAlignsWithAKickByBk) {
  const Clip user = load("kick", "bd", 2), actor = load("kick", "bk", 9);
  const FramePairs pairs = align_dtw(user.series, actor.series);
  expect_monotone_and_complete(pairs, user, actor);
  EXPECT_LT(pairs.mean_cost, kMaxMeanAlignmentCost);
  // The top of bd's kick is paired with the top of bk's.
  EXPECT_LE(std::abs(static_cast<double>(pairs.actor_frame[user.kick_peak]) - static_cast<double>(actor.kick_peak)), 2.0)
      << "bd peak " << user.kick_peak << " -> " << pairs.actor_frame[user.kick_peak] << ", bk peak " << actor.kick_peak;
}

TEST_F(AlignRealData, MostKicksByBdAlignWithKicksByBkAndTheirPeaksPair) {
  const std::vector<Clip> users = clips("kick", "bd"), actors = clips("kick", "bk");
  std::size_t aligned = 0, pairs_tried = 0;
  for (const Clip& user : users) {
    for (const Clip& actor : actors) {
      SCOPED_TRACE(user.name + " vs " + actor.name);
      ++pairs_tried;
      try {
        const FramePairs pairs = align_dtw(user.series, actor.series);
        ++aligned;
        expect_monotone_and_complete(pairs, user, actor);
        const double peak_error =
            std::abs(static_cast<double>(pairs.actor_frame[user.kick_peak]) - static_cast<double>(actor.kick_peak));
        EXPECT_LE(peak_error, 4.0) << "cost " << pairs.mean_cost;
      } catch (const AlignmentError& e) {
        std::printf("  refused: %s vs %s: %s\n", user.name.c_str(), actor.name.c_str(), e.what());
      }
    }
  }
  // Measured: 29 of the 36 (81 %); see the calibration in alignment.hpp.
  EXPECT_GE(aligned, 27u) << aligned << " of " << pairs_tried;
}

TEST_F(AlignRealData, AKickAgainstABasketballThrowFails) {
  const Clip kick = load("kick", "bd", 2), basketball = load("throw", "bd", 1);
  EXPECT_THROW(align_dtw(kick.series, basketball.series), AlignmentError);
  EXPECT_THROW(align_dtw(basketball.series, kick.series), AlignmentError);
  EXPECT_THROW(align_sync(kick.series, basketball.series, 15), AlignmentError);
  const Clip other_kick = load("kick", "dg", 14), other_throw = load("throw", "bk", 5);
  EXPECT_THROW(align_dtw(other_kick.series, other_throw.series), AlignmentError);
}

TEST_F(AlignRealData, TheThresholdLiesBetweenSameAndDifferentMotions) {
  const std::vector<Clip> kicks = all("kick"), throws = all("throw");
  std::vector<double> same, kick_vs_throw, throw_vs_kick;
  for (const Clip& a : kicks) {
    for (const Clip& b : kicks) {
      if (a.actor != b.actor) same.push_back(align_dtw(a.series, b.series, unlimited()).mean_cost);
    }
    for (const Clip& b : throws) {
      kick_vs_throw.push_back(align_dtw(a.series, b.series, unlimited()).mean_cost);
      throw_vs_kick.push_back(align_dtw(b.series, a.series, unlimited()).mean_cost);
    }
  }
  const auto share_above = [](const std::vector<double>& v, double limit) {
    return static_cast<double>(std::count_if(v.begin(), v.end(), [&](double c) { return c > limit; })) /
           static_cast<double>(v.size());
  };
  std::printf("same motion (%zu pairs): median %.3f p90 %.3f max %.3f\n", same.size(), quantile(same, 0.5),
              quantile(same, 0.9), quantile(same, 1.0));
  std::printf("kick vs throw (%zu): min %.3f p10 %.3f median %.3f; throw vs kick: min %.3f median %.3f\n",
              kick_vs_throw.size(), quantile(kick_vs_throw, 0.0), quantile(kick_vs_throw, 0.1),
              quantile(kick_vs_throw, 0.5), quantile(throw_vs_kick, 0.0), quantile(throw_vs_kick, 0.5));
  ASSERT_EQ(same.size(), 216u);
  ASSERT_EQ(kick_vs_throw.size(), 162u);
  // The numbers written in alignment.hpp.
  EXPECT_NEAR(quantile(same, 0.5), 0.50, 0.01);
  EXPECT_NEAR(quantile(same, 0.9), 0.63, 0.01);
  EXPECT_NEAR(quantile(kick_vs_throw, 0.0), 0.56, 0.01);
  EXPECT_NEAR(quantile(kick_vs_throw, 0.5), 0.91, 0.01);
  EXPECT_NEAR(quantile(throw_vs_kick, 0.5), 0.79, 0.01);
  EXPECT_LT(quantile(same, 0.5), kMaxMeanAlignmentCost);
  EXPECT_GT(quantile(kick_vs_throw, 0.1), kMaxMeanAlignmentCost);
  EXPECT_GT(quantile(throw_vs_kick, 0.1), kMaxMeanAlignmentCost);
  EXPECT_LT(share_above(same, kMaxMeanAlignmentCost), 0.10);
  EXPECT_GT(share_above(kick_vs_throw, kMaxMeanAlignmentCost), 0.93);
  EXPECT_GT(share_above(throw_vs_kick, kMaxMeanAlignmentCost), 0.90);
}

TEST_F(AlignRealData, ASyntheticUserOfARealKickIsPairedWithItsTrueFrames) {
  const std::string dir = "asfamc/hdm05_kickLFront/";
  const Recording actor = resample(
      read_amc(path(dir + "HDM_bk_kickLFront1Reps_010_120.amc"), read_asf(path(dir + "HDM_bk.asf")), 120.0), 30.0);
  const ResolvedGroups groups = resolve_groups(*guess_group_set(actor.layout()), actor.layout());
  const GroupSeries actor_series = group_series(actor, groups, 5);
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    SyntheticUserParams p;  // smaller, stiffer, uneven tempo, late, noisy
    p.seed = seed;
    p.occlusion_rate = 0.05;
    const SyntheticUser user = synthesize_user(actor, groups, p);
    const GroupSeries user_series = group_series(user.user, groups, 5);
    const FramePairs dtw = align_dtw(user_series, actor_series);
    DtwParams matched_params;
    matched_params.match_amplitude = true;
    const FramePairs matched = align_dtw(user_series, actor_series, matched_params);
    std::vector<double> err, matched_err;
    for (std::size_t k = 0; k < dtw.size(); ++k) {
      if (user.actor_frame[k] < 0) continue;
      err.push_back(std::abs(static_cast<double>(dtw.actor_frame[k]) - user.actor_frame[k]));
      matched_err.push_back(std::abs(static_cast<double>(matched.actor_frame[k]) - user.actor_frame[k]));
    }
    std::printf("seed %u: dtw error median %.2f p90 %.2f max %.2f frames (cost %.3f); amplitude matched: median %.2f "
                "p90 %.2f max %.2f (cost %.3f)\n",
                seed, quantile(err, 0.5), quantile(err, 0.9), quantile(err, 1.0), dtw.mean_cost,
                quantile(matched_err, 0.5), quantile(matched_err, 0.9), quantile(matched_err, 1.0), matched.mean_cost);
    // Measured (seeds 1-3): median 1.0-1.3, 90th percentile 2.0-3.8, max 2.7-3.9 frames.
    EXPECT_LE(quantile(err, 0.5), 1.5);
    EXPECT_LE(quantile(err, 0.9), 4.0);
    EXPECT_LE(quantile(err, 1.0), 5.0);
    // The user moves through 60 % of the actor's range: matched by amplitude, the pairs
    // follow the phase of the motion (what training uses, TrainingParams::dtw). Measured
    // (seeds 1-3): median 0.35-0.40, 90th percentile 0.79-0.81, max 0.94-1.19 frames.
    EXPECT_LT(quantile(matched_err, 0.5), quantile(err, 0.5));
    EXPECT_LE(quantile(matched_err, 0.9), quantile(err, 0.9));
    p.time_warp = 0;
    const SyntheticUser synced = synthesize_user(actor, groups, p);
    const FramePairs sync = align_sync(group_series(synced.user, groups, 5), actor_series, 15);
    EXPECT_NEAR(sync.lag_frames, p.reaction_lag_s * 30.0, 1.0);
  }
}

}  // namespace
}  // namespace kata
