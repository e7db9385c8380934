// Segmentation on synthetic sequences of minimum-jerk strokes whose boundaries are
// known exactly, with sensor noise; and the pieces it is made of.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "engine/method/segmentation.hpp"
#include "engine/synth/minimum_jerk_actor.hpp"
#include "engine/synth/ordered_draws.hpp"

namespace kata {
namespace {

struct StrokeSequence {
  Recording recording;
  ResolvedGroups groups;
  std::vector<double> boundaries;  // frames (fractional), ascending
};

// Two rigid bodies of three markers each ("arm" moves, "body" stays), sampled at
// `rate`. The arm performs `strokes` minimum-jerk strokes in random directions,
// separated by rests of 0.4-1.0 s or, one time in four, by none (back to back).
StrokeSequence make_strokes(std::uint32_t seed, int strokes, double noise_mm, double rate = 30.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> duration(0.4, 0.9), amplitude(200, 500), rest(0.4, 1.0), unit(-1, 1);
  struct Stroke {
    double start, end;
    Eigen::Vector3d delta;
  };
  std::vector<Stroke> plan;
  double t = 0.8;
  StrokeSequence out;
  for (int i = 0; i < strokes; ++i) {
    Eigen::Vector3d dir = draw_vector3<Eigen::Vector3d>(unit, rng);
    dir.normalize();
    const double d = duration(rng);
    plan.push_back({t, t + d, amplitude(rng) * dir});
    if (out.boundaries.empty() || std::abs(out.boundaries.back() - t * rate) > 1e-9) out.boundaries.push_back(t * rate);
    out.boundaries.push_back((t + d) * rate);
    t += d + (rng() % 4 == 0 ? 0.0 : rest(rng));
  }
  const double total = t + 0.8;
  MarkerLayout layout;
  layout.labels = {"A1", "A2", "A3", "B1", "B2", "B3"};
  out.recording = Recording(layout, rate);
  std::normal_distribution<double> noise(0, noise_mm);
  const auto frames = static_cast<std::size_t>(total * rate);
  const Eigen::Vector3d offsets[3] = {{30, 0, 0}, {0, 30, 0}, {0, 0, 30}};
  for (std::size_t f = 0; f < frames; ++f) {
    const double time = static_cast<double>(f) / rate;
    Eigen::Vector3d arm(500, 0, 1200), body(0, 0, 1000);
    for (const Stroke& s : plan) arm += s.delta * minimum_jerk((time - s.start) / (s.end - s.start));
    std::vector<Vec3f> p;
    for (const Eigen::Vector3d& centre : {arm, body}) {
      for (const Eigen::Vector3d& o : offsets) {
        p.push_back((centre + o + draw_vector3<Eigen::Vector3d>(noise, rng)).cast<float>());
      }
    }
    out.recording.append_frame(p, std::vector<bool>(6, true));
  }
  out.groups.names = {"arm", "body"};
  out.groups.markers = {{0, 1, 2}, {3, 4, 5}};
  return out;
}

struct BoundaryScore {
  int missed = 0, extra = 0;
  double mean_error = 0, max_error = 0;
};

// Pairs each true boundary with the nearest split point within 4 frames.
BoundaryScore score(const std::vector<double>& truth, const std::vector<std::size_t>& found) {
  BoundaryScore s;
  std::vector<char> used(found.size(), 0);
  double sum = 0;
  int matched = 0;
  for (double b : truth) {
    int best = -1;
    for (std::size_t i = 0; i < found.size(); ++i) {
      if (used[i] || std::abs(static_cast<double>(found[i]) - b) > 4.0) continue;
      if (best < 0 || std::abs(static_cast<double>(found[i]) - b) <
                          std::abs(static_cast<double>(found[static_cast<std::size_t>(best)]) - b)) {
        best = static_cast<int>(i);
      }
    }
    if (best < 0) {
      ++s.missed;
      continue;
    }
    used[static_cast<std::size_t>(best)] = 1;
    const double e = std::abs(static_cast<double>(found[static_cast<std::size_t>(best)]) - b);
    sum += e;
    s.max_error = std::max(s.max_error, e);
    ++matched;
  }
  for (char u : used) s.extra += u ? 0 : 1;
  s.mean_error = matched ? sum / matched : 0;
  return s;
}

TEST(ObservedHalfWidth, MatchesTheMinimumJerkShapeWithoutSmoothingAndGrowsWithTheWindow) {
  // Window 1 leaves only the central difference, which widens a long bell very little.
  EXPECT_NEAR(observed_half_width(300, 1) / 300, 0.5412, 1e-3);
  EXPECT_GT(observed_half_width(15, 5), observed_half_width(15, 1));
  EXPECT_GT(observed_half_width(15, 9), observed_half_width(15, 5));
}

struct SyntheticScore {
  int missed = 0, extra = 0;
  double mean_error = 0, worst = 0;
};

SyntheticScore score_many(int seeds, double noise_mm, const SegmentationParams& params) {
  SyntheticScore total;
  for (int seed = 1; seed <= seeds; ++seed) {
    const StrokeSequence seq = make_strokes(static_cast<std::uint32_t>(seed), 5, noise_mm);
    const BoundaryScore s = score(seq.boundaries, segment(seq.recording, seq.groups, params).split_points);
    total.missed += s.missed;
    total.extra += s.extra;
    total.worst = std::max(total.worst, s.max_error);
    total.mean_error += s.mean_error / seeds;
  }
  return total;
}

// The strokes here are slower than a martial-arts move (0.4-0.9 s over 200-500 mm:
// peaks of 0.4-2.3 m/s), so MDPP's speed threshold is lowered to suit them.
// Every stroke here is meant as a primitive although their peaks differ up to six-fold,
// so the relative-peak rule (which keeps a small stroke with a big neighbour) is off.
SegmentationParams slow_strokes() {
  SegmentationParams p;
  p.min_peak_speed = 200;
  p.min_relative_peak = 0;
  return p;
}

TEST(Segmentation, WideningCompensationMatters) {
  // With a 5-frame window the widening is a frame and more on each side.
  SegmentationParams compensated = slow_strokes();
  compensated.smoothing_window = 5;
  SegmentationParams uncompensated = compensated;
  uncompensated.compensate_widening = false;
  const SyntheticScore with = score_many(20, 3.0, compensated);
  const SyntheticScore without = score_many(20, 3.0, uncompensated);
  std::printf("  mean boundary error: compensated %.2f frames, uncompensated %.2f frames\n", with.mean_error,
              without.mean_error);
  EXPECT_LT(with.mean_error, without.mean_error);
}

TEST(Segmentation, FindsEveryStrokeBoundaryOfSyntheticSequences) {
  int missed = 0, extra = 0;
  double worst = 0, sum_mean = 0;
  const int seeds = 40;
  for (int seed = 1; seed <= seeds; ++seed) {
    const StrokeSequence seq = make_strokes(static_cast<std::uint32_t>(seed), 5, 3.0);
    const Segmentation seg = segment(seq.recording, seq.groups, slow_strokes());
    const BoundaryScore s = score(seq.boundaries, seg.split_points);
    missed += s.missed;
    extra += s.extra;
    worst = std::max(worst, s.max_error);
    sum_mean += s.mean_error;
    EXPECT_EQ(s.missed, 0) << "seed " << seed;
    EXPECT_EQ(s.extra, 0) << "seed " << seed;
    EXPECT_LE(s.max_error, 2.0) << "seed " << seed;
  }
  std::printf("  %d seeds x 5 strokes, 3 mm noise: missed %d, extra %d, mean error %.2f frames, worst %.1f\n", seeds,
              missed, extra, sum_mean / seeds, worst);
  EXPECT_LE(sum_mean / seeds, 1.0);
}

TEST(Segmentation, RelativePeakRuleKeepsASmallFollowUpWithItsBigStroke) {
  // One fast stroke (500 mm in 0.4 s: 2.3 m/s) followed at once by a slow small one
  // (60 mm in 0.4 s: 0.3 m/s), then rest.
  MarkerLayout layout;
  layout.labels = {"A"};
  Recording r(layout, 30.0);
  for (int f = 0; f < 90; ++f) {
    const double t = f / 30.0;
    const double x = 500 * minimum_jerk((t - 0.8) / 0.4) + 60 * minimum_jerk((t - 1.2) / 0.4);
    r.append_frame({Vec3f(static_cast<float>(x), 0, 1000)}, {true});
  }
  ResolvedGroups groups;
  groups.names = {"a"};
  groups.markers = {{0}};
  SegmentationParams p;
  p.min_peak_speed = 100;
  p.min_relative_peak = 0;
  EXPECT_EQ(segment(r, groups, p).moving_count(), 2u);
  p.min_relative_peak = 0.35;
  EXPECT_EQ(segment(r, groups, p).moving_count(), 1u);
}

TEST(Segmentation, TooShortARecordingIsRefused) {
  MarkerLayout layout;
  layout.labels = {"A"};
  Recording r(layout, 30.0);
  for (int f = 0; f < 4; ++f) r.append_frame({Vec3f(0, 0, 0)}, {true});
  ResolvedGroups groups;
  groups.names = {"a"};
  groups.markers = {{0}};
  EXPECT_THROW(segment(r, groups, SegmentationParams{}), std::invalid_argument);
}

}  // namespace
}  // namespace kata
