// Segmentation on real recordings: the baseball pitch the paper split into three simple
// motions, and the defaults' behaviour on karate kicks.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "engine/core/resample.hpp"
#include "engine/io/asf_amc.hpp"
#include "engine/method/segmentation.hpp"
#include "tests/support/mocap_data.hpp"

namespace kata {
namespace {

class SegmentationRealData : public test::RealData {
 protected:
  Recording at_30hz(const char* asf, const char* amc) {
    return resample(read_amc(path(amc), read_asf(path(asf)), kDefaultAmcRateHz), 30.0);
  }
};

// Frames at which a group's speed first drops under `fraction` of its peak in [from, to)
// after that peak: an event defined from the data, independently of the segmentation.
std::size_t settles_after_peak(const std::vector<double>& speed, std::size_t from, std::size_t to, double fraction) {
  std::size_t peak = from;
  for (std::size_t f = from; f < to; ++f) peak = speed[f] > speed[peak] ? f : peak;
  for (std::size_t f = peak; f < speed.size(); ++f) {
    if (speed[f] < fraction * speed[peak]) return f;
  }
  return speed.size();
}

std::size_t nearest_split(const Segmentation& seg, std::size_t frame) {
  std::size_t best = seg.split_points.front();
  for (std::size_t s : seg.split_points) {
    if (std::llabs(static_cast<long long>(s) - static_cast<long long>(frame)) <
        std::llabs(static_cast<long long>(best) - static_cast<long long>(frame))) {
      best = s;
    }
  }
  return best;
}

TEST_F(SegmentationRealData, BaseballPitchGivesThreePlusOrMinusOnePrimitivesAtThePhases) {
  const Recording pitch = at_30hz("asfamc/cmu124/124.asf", "asfamc/cmu124/124_01.amc");
  const ResolvedGroups groups = resolve_groups(*builtin_group_set("asf"), pitch.layout());
  const Segmentation seg = segment(pitch, groups, SegmentationParams{});
  std::printf("  %zu moving primitives, split points:", seg.moving_count());
  for (std::size_t s : seg.split_points) std::printf(" %zu", s);
  std::printf("\n");
  EXPECT_GE(seg.moving_count(), 2u);
  EXPECT_LE(seg.moving_count(), 4u);

  // The phases, from the data: the leg lift ends when the left foot's first bell
  // (0.8-2.2 s) settles under 10 % of its peak; the foot is planted when its stride bell
  // (2.2-3.2 s) has settled (its speed stays under 10 % of the stride peak); the arm
  // accelerates until the right hand's speed peaks (the release).
  const auto& foot = seg.series.speed[static_cast<std::size_t>(groups.index_of("left_foot"))];
  const auto& hand = seg.series.speed[static_cast<std::size_t>(groups.index_of("right_hand"))];
  const std::size_t leg_lift_end = settles_after_peak(foot, 24, 66, 0.1);
  std::size_t stride_peak = 66;
  for (std::size_t f = 66; f < 96; ++f) stride_peak = foot[f] > foot[stride_peak] ? f : stride_peak;
  std::size_t foot_plant = stride_peak;
  for (std::size_t f = stride_peak; f < foot.size(); ++f) {
    if (foot[f] < 0.1 * foot[stride_peak]) {
      foot_plant = f;
      break;
    }
  }
  std::size_t release = 0;
  for (std::size_t f = 0; f < hand.size(); ++f) release = hand[f] > hand[release] ? f : release;
  std::printf("  events: leg lift ends %zu, foot plant %zu, release %zu; nearest splits %zu, %zu, %zu\n", leg_lift_end,
              foot_plant, release, nearest_split(seg, leg_lift_end), nearest_split(seg, foot_plant),
              nearest_split(seg, release));
  // Pinned as measured (docs/method.md): the leg-lift cut is on the event; the foot
  // plant is cut where the arm's bell starts, a few frames before the foot is still;
  // the arm's primitive ends when its bell ends, after the release.
  EXPECT_LE(std::llabs(static_cast<long long>(nearest_split(seg, leg_lift_end)) - static_cast<long long>(leg_lift_end)),
            3);
  EXPECT_LE(std::llabs(static_cast<long long>(nearest_split(seg, foot_plant)) - static_cast<long long>(foot_plant)), 6);
  EXPECT_LE(std::llabs(static_cast<long long>(nearest_split(seg, release)) - static_cast<long long>(release)), 8);
  EXPECT_EQ(seg.split_points, (std::vector<std::size_t>{38, 53, 71, 92, 104, 118}));
}

// The rule as printed ("and") keeps long slow waveforms, which cut rests into pieces.
// Measured with the paper's splitting alone (relative-peak rule off) and with kata's
// defaults, on the three front kicks of 135_04 and on the pitch.
TEST_F(SegmentationRealData, OrRuleSegmentsFarLessThanTheAndRuleAsPrinted) {
  const Recording kicks = at_30hz("asfamc/cmu135/135.asf", "asfamc/cmu135/135_04.amc");
  const Recording pitch = at_30hz("asfamc/cmu124/124.asf", "asfamc/cmu124/124_01.amc");
  const ResolvedGroups groups = resolve_groups(*builtin_group_set("asf"), kicks.layout());
  const auto count = [&](const Recording& r, MdppRule rule, double relative) {
    SegmentationParams p;
    p.rule = rule;
    p.min_relative_peak = relative;
    return segment(r, groups, p).moving_count();
  };
  const std::size_t kicks_and = count(kicks, MdppRule::kAnd, 0), kicks_or = count(kicks, MdppRule::kOr, 0);
  const std::size_t pitch_and = count(pitch, MdppRule::kAnd, 0), pitch_or = count(pitch, MdppRule::kOr, 0);
  std::printf("  moving primitives   135_04 (3 kicks)   124_01 (pitch)\n");
  std::printf("  and, paper only     %8zu           %8zu\n", kicks_and, pitch_and);
  std::printf("  or,  paper only     %8zu           %8zu\n", kicks_or, pitch_or);
  std::printf("  and, + relative     %8zu           %8zu\n", count(kicks, MdppRule::kAnd, 0.35),
              count(pitch, MdppRule::kAnd, 0.35));
  std::printf("  or,  + relative     %8zu           %8zu   (defaults)\n", count(kicks, MdppRule::kOr, 0.35),
              count(pitch, MdppRule::kOr, 0.35));
  EXPECT_GT(kicks_and, 2 * kicks_or);
  EXPECT_GT(pitch_and, pitch_or);
  // Three kicks, each out and back, plus at most one small extra.
  EXPECT_GE(count(kicks, MdppRule::kOr, 0.35), 6u);
  EXPECT_LE(count(kicks, MdppRule::kOr, 0.35), 7u);
}

// A moving primitive shorter than min_primitive_s grows into the rest beside it: the
// 6- and 7-frame returns of two of 135_04's kicks (frames 97-103 and 207-214 with the
// rule off) take frames from the rest after them and stay primitives of their own, so
// each kick keeps its way out and its way back.
TEST_F(SegmentationRealData, AShortReturnGrowsIntoTheRestAfterIt) {
  const Recording kicks = at_30hz("asfamc/cmu135/135.asf", "asfamc/cmu135/135_04.amc");
  const ResolvedGroups groups = resolve_groups(*builtin_group_set("asf"), kicks.layout());
  SegmentationParams off;
  off.min_primitive_s = 0;
  const Segmentation before = segment(kicks, groups, off), after = segment(kicks, groups, SegmentationParams{});
  const auto minimum = static_cast<std::size_t>(std::ceil(SegmentationParams{}.min_primitive_s * 30.0 - 1e-9));
  std::size_t short_before = 0;
  for (const Primitive& p : before.primitives) short_before += p.moving && p.end - p.start < minimum;
  EXPECT_EQ(short_before, 2u);
  EXPECT_EQ(after.moving_count(), before.moving_count());
  for (const Primitive& p : after.primitives) {
    if (p.moving) {
      EXPECT_GE(p.end - p.start, minimum) << p.start << "-" << p.end;
    }
  }
  ASSERT_EQ(after.split_points.size() + 1, after.primitives.size());
  for (std::size_t k = 0; k + 1 < after.primitives.size(); ++k) {
    EXPECT_EQ(after.primitives[k].end, after.primitives[k + 1].start);
    EXPECT_EQ(after.split_points[k], after.primitives[k + 1].start);
  }
  EXPECT_EQ(after.primitives.back().end, kicks.frame_count());
}

}  // namespace
}  // namespace kata
