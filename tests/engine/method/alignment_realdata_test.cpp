// Alignment on real recordings: HDM05 left front kicks by three actors (bd, bk, dg)
// against each other and against HDM05 basketball throws, at the paper's 30 Hz. These
// tests re-measure the calibration of the motion check stated in alignment.hpp
// (kMinEnergyAgreement, kMaxPathDisagreement).
#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/resample.hpp"
#include "engine/io/asf_amc.hpp"
#include "engine/method/alignment.hpp"
#include "engine/method/training.hpp"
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

// Training's DTW (pairing by phase) with the motion check off, to measure any pair.
DtwParams unchecked() {
  DtwParams p;
  p.match_amplitude = true;
  p.criteria.min_energy_agreement = 0;
  p.criteria.max_path_disagreement = std::numeric_limits<double>::infinity();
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
  EXPECT_GE(pairs.evidence.energy_agreement, kMinEnergyAgreement);
  // The top of bd's kick is paired with the top of bk's.
  EXPECT_LE(std::abs(static_cast<double>(pairs.actor_frame[user.kick_peak]) - static_cast<double>(actor.kick_peak)),
            2.0)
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
  // Every one (with the absolute cost limit that came before the motion check: 29 of 36).
  EXPECT_EQ(aligned, pairs_tried);
}

TEST_F(AlignRealData, AKickAgainstABasketballThrowFails) {
  const Clip kick = load("kick", "bd", 2), basketball = load("throw", "bd", 1);
  EXPECT_THROW(align_dtw(kick.series, basketball.series), AlignmentError);
  EXPECT_THROW(align_dtw(basketball.series, kick.series), AlignmentError);
  EXPECT_THROW(align_sync(kick.series, basketball.series, 15), AlignmentError);
  const Clip other_kick = load("kick", "dg", 14), other_throw = load("throw", "bk", 5);
  EXPECT_THROW(align_dtw(other_kick.series, other_throw.series), AlignmentError);
}

struct CheckedPair {
  std::string user_person, actor_person;
  bool same_motion;
  MotionEvidence evidence;
};

TEST_F(AlignRealData, TheMotionCheckSeparatesSameAndOtherMotionsAcrossPeople) {
  std::vector<Clip> takes = all("kick");
  for (Clip& c : all("throw")) takes.push_back(std::move(c));
  std::vector<CheckedPair> pairs;
  for (const Clip& actor : takes) {
    for (const Clip& user : takes) {
      const bool same = actor.name.substr(3, 4) == user.name.substr(3, 4);  // "kick" or "thro"
      if (same && actor.actor == user.actor) continue;                      // genuine pairs are across people
      pairs.push_back({user.actor, actor.actor, same, align_dtw(user.series, actor.series, unchecked()).evidence});
    }
  }
  ASSERT_EQ(pairs.size(), 216u + 54u + 2 * 162u);
  const auto range = [&](bool same, auto value) {
    double lo = 1e9, hi = -1e9;
    for (const CheckedPair& p : pairs) {
      if (p.same_motion != same) continue;
      lo = std::min(lo, value(p.evidence));
      hi = std::max(hi, value(p.evidence));
    }
    return std::make_pair(lo, hi);
  };
  const auto agreement = [](const MotionEvidence& e) { return e.energy_agreement; };
  const auto path = [](const MotionEvidence& e) { return e.path_disagreement; };
  const auto [same_lo, same_hi] = range(true, agreement);
  const auto [other_lo, other_hi] = range(false, agreement);
  const auto [same_path_lo, same_path_hi] = range(true, path);
  const auto [other_path_lo, other_path_hi] = range(false, path);
  std::printf("energy agreement: same motion %.3f-%.3f, other motion %.3f-%.3f\n", same_lo, same_hi, other_lo,
              other_hi);
  std::printf("path disagreement: same motion %.3f-%.3f, other motion %.3f-%.3f\n", same_path_lo, same_path_hi,
              other_path_lo, other_path_hi);
  // The figures written in alignment.hpp.
  EXPECT_NEAR(same_lo, 0.80, 0.01);
  EXPECT_NEAR(other_hi, 0.58, 0.01);
  EXPECT_NEAR(same_path_hi, 0.72, 0.01);
  EXPECT_GT(same_lo, kMinEnergyAgreement);
  EXPECT_LT(other_hi, kMinEnergyAgreement);
  EXPECT_LT(same_path_hi, kMaxPathDisagreement);
  // Leave one person out: the midpoint between the other two people's lowest
  // same-motion and highest other-motion agreement classifies every pair in which the
  // person left out is the user.
  for (const char* left_out : {"bd", "bk", "dg"}) {
    double lowest_same = 1, highest_other = 0;
    for (const CheckedPair& p : pairs) {
      if (p.user_person == left_out || p.actor_person == left_out) continue;
      if (p.same_motion)
        lowest_same = std::min(lowest_same, p.evidence.energy_agreement);
      else
        highest_other = std::max(highest_other, p.evidence.energy_agreement);
    }
    const double limit = (lowest_same + highest_other) / 2;
    std::size_t right = 0, tried = 0;
    for (const CheckedPair& p : pairs) {
      if (p.user_person != left_out) continue;
      ++tried;
      right += (p.evidence.energy_agreement >= limit) == p.same_motion;
    }
    std::printf("left out %s: limit %.3f from the others, %zu of %zu of its pairs right\n", left_out, limit, right,
                tried);
    EXPECT_EQ(right, tried) << left_out;
    EXPECT_GT(limit, 0.60);
    EXPECT_LT(limit, 0.72);
  }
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
    std::printf(
        "seed %u: dtw error median %.2f p90 %.2f max %.2f frames (cost %.3f); amplitude matched: median %.2f "
        "p90 %.2f max %.2f (cost %.3f)\n",
        seed, quantile(err, 0.5), quantile(err, 0.9), quantile(err, 1.0), dtw.mean_cost, quantile(matched_err, 0.5),
        quantile(matched_err, 0.9), quantile(matched_err, 1.0), matched.mean_cost);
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

namespace kata {
namespace {

// The actor frame of each user frame in a truth file ("frame,actor_frame" rows).
std::vector<int> truth_of(const std::string& file) {
  std::vector<int> out;
  FILE* f = std::fopen(file.c_str(), "r");
  if (f == nullptr) return out;
  char header[64];
  if (std::fgets(header, sizeof header, f) != nullptr) {
    int user = 0, actor = 0;
    while (std::fscanf(f, "%d,%d", &user, &actor) == 2) out.push_back(actor);
  }
  std::fclose(f);
  return out;
}

// Training's pairs (align_dtw with training_dtw_defaults: the pose path) of every bk and
// dg take with bd 001, against the independent per-frame truth of ../shared/data/truth,
// beside the phase path that training used before (docs/method.md section 6, "Pairing
// by pose"). Frame error |kata's actor frame - the truth's|, pose error the mean
// distance over the actor's joints between the two actor frames, each pose centred.
TEST_F(AlignRealData, TrainingPairsByPoseAsTheIndependentTruthDoes) {
  for (const char* motion : {"kick", "throw"}) {
    const Clip actor = load(motion, "bd", 1);
    const std::string dir =
        std::string("asfamc/") + (motion == std::string("kick") ? "hdm05_kickLFront/" : "hdm05_throwBasketball/");
    const std::string clip = motion == std::string("kick") ? "kickLFront1Reps" : "throwBasketball";
    const Recording poses = resample(
        read_amc(path(dir + "HDM_bd_" + clip + "_001_120.amc"), read_asf(path(dir + "HDM_bd.asf")), 120.0), 30.0);
    const auto pose_error = [&](std::size_t a, std::size_t b) {
      const Frame fa = poses.frame(a), fb = poses.frame(b);
      const std::size_t markers = poses.layout().count();
      Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
      for (std::size_t m = 0; m < markers; ++m) {
        ca += fa.position_mm[m].cast<double>() / static_cast<double>(markers);
        cb += fb.position_mm[m].cast<double>() / static_cast<double>(markers);
      }
      double sum = 0;
      for (std::size_t m = 0; m < markers; ++m) {
        sum += ((fa.position_mm[m].cast<double>() - ca) - (fb.position_mm[m].cast<double>() - cb)).norm();
      }
      return sum / static_cast<double>(markers);
    };
    double pose_p90[2] = {0, 0};
    for (const DtwPath path_kind : {DtwPath::kPose, DtwPath::kPhase}) {
      DtwParams params = training_dtw_defaults();
      params.path = path_kind;
      std::vector<double> frames, pose;
      for (const char* person : {"bk", "dg"}) {
        for (const Clip& user : clips(motion, person)) {
          const FramePairs pairs = align_dtw(user.series, actor.series, params);
          const std::string take = user.name.substr(user.name.size() - 3);
          const std::vector<int> truth =
              truth_of(test::truth_file(std::string(motion) + "_" + person + take + "_vs_bd001.csv"));
          ASSERT_EQ(truth.size(), pairs.size()) << user.name;
          for (std::size_t u = 0; u < truth.size(); ++u) {
            const auto shown = pairs.actor_frame[u], right = static_cast<std::size_t>(truth[u]);
            frames.push_back(std::abs(static_cast<double>(shown) - static_cast<double>(right)));
            pose.push_back(pose_error(shown, right));
          }
        }
      }
      const bool by_pose = path_kind == DtwPath::kPose;
      pose_p90[by_pose ? 0 : 1] = quantile(pose, 0.9);
      std::printf("%s, %s path: frame error median %.0f p90 %.0f; pose error median %.0f mm p90 %.0f mm (%zu frames)\n",
                  motion, by_pose ? "pose" : "phase", quantile(frames, 0.5), quantile(frames, 0.9), quantile(pose, 0.5),
                  quantile(pose, 0.9), frames.size());
      if (by_pose) {
        EXPECT_LE(quantile(frames, 0.5), 1.0) << motion;
      }
    }
    EXPECT_LT(pose_p90[0], pose_p90[1]) << motion << ": the pose path should agree with the truth better";
  }
}

}  // namespace
}  // namespace kata
