// The move detector (engine/runtime/move_detector.hpp) on synthetic sequences with a
// known answer: the step tables' users sweeping primitives (phase 0 -> 1), and synthetic
// users of the embedded punch through tables kata::train made. One event per completed
// primitive, one per whole motion, the motion ids those the user performed, none when
// idle, without input or when nothing is recognised; quality higher for a closer
// imitation; the peak speed the markers' own.
#include "engine/runtime/move_detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

#include "engine/runtime/frame_step.hpp"
#include "engine/synth/ordered_draws.hpp"
#include "tests/engine/runtime/punch_tables.hpp"
#include "tests/engine/runtime/step_tables.hpp"

namespace kata {
namespace {

using test::StepTablesShape;

constexpr std::int64_t kFrameNs = 33'333'333;  // 30 Hz

struct Seen {
  MoveEvent event;
  std::size_t frame;  // index of the frame after which it was taken
};

// A frame step and a detector stepped together, the events taken after every frame
// (every queued one: the detector's own order).
class Player {
 public:
  explicit Player(const Tables& tables, const MoveDetectorParams& params = {})
      : step_(tables, FrameStepParams{}), detector_(tables, params) {
    step_.set_coordinate_scale(1.0);
  }
  void play(Frame frame) {
    frame.capture_time_ns = static_cast<std::int64_t>(index_) * kFrameNs + 1'000'000'000;
    frame.sequence = index_;
    const PoseOutput pose = step_.step(frame);
    detector_.observe(pose, frame);
    MoveEvent e;
    while (detector_.next_event(e)) seen_.push_back({e, index_});
    ++index_;
  }
  std::int64_t time_of(std::size_t frame) const { return static_cast<std::int64_t>(frame) * kFrameNs + 1'000'000'000; }
  const std::vector<Seen>& seen() const { return seen_; }
  std::size_t frames() const { return index_; }
  MoveDetector& detector() { return detector_; }
  FrameStep& step() { return step_; }

 private:
  FrameStep step_;
  MoveDetector detector_;
  std::vector<Seen> seen_;
  std::size_t index_ = 0;
};

// Gaussian noise of sd noise_mm on every coordinate of every marker.
Frame noisy(Frame f, double noise_mm, std::mt19937& rng) {
  if (noise_mm <= 0) return f;
  std::normal_distribution<float> n(0.0f, static_cast<float>(noise_mm));
  for (std::size_t u = 0; u < f.marker_count; ++u) f.set_marker(u, f.position_mm[u] + draw_vector3<Vec3f>(n, rng));
  return f;
}

// Primitive (m, p) from phase `from` to `to` over `frames` frames.
void sweep(Player& player, const StepTablesShape& shape, std::size_t m, std::size_t p, double from, double to,
           std::size_t frames, double noise_mm = 0.0, std::mt19937* rng = nullptr) {
  for (std::size_t k = 0; k < frames; ++k) {
    const double s = from + (to - from) * static_cast<double>(k) / static_cast<double>(frames - 1);
    Frame f = test::step_user_frame(shape, m, p, s);
    if (rng != nullptr) f = noisy(f, noise_mm, *rng);
    player.play(f);
  }
}

void hold(Player& player, const StepTablesShape& shape, std::size_t m, std::size_t p, double s, std::size_t frames) {
  for (std::size_t k = 0; k < frames; ++k) player.play(test::step_user_frame(shape, m, p, s));
}

// The whole motion m: each primitive swept in turn, then a rest at the last one's end.
void perform(Player& player, const StepTablesShape& shape, std::size_t m, std::size_t frames_per_primitive = 30,
             double noise_mm = 0.0, std::mt19937* rng = nullptr) {
  for (std::size_t p = 0; p < shape.primitives; ++p)
    sweep(player, shape, m, p, 0.0, 1.0, frames_per_primitive, noise_mm, rng);
  hold(player, shape, m, shape.primitives - 1, 1.0, 10);
}

TEST(MoveDetector, OneEventPerCompletedPrimitiveThenOneForTheWholeMotionWithTheMotionPerformed) {
  StepTablesShape shape;
  shape.motions = 3;
  shape.primitives = 3;
  const Tables tables = test::step_tables(shape);
  Player player(tables);
  hold(player, shape, 2, 0, 0.0, 20);  // standing at the start: nothing
  EXPECT_TRUE(player.seen().empty());
  const std::size_t begin = player.frames();
  perform(player, shape, 2);
  perform(player, shape, 0);
  perform(player, shape, 1);
  const std::vector<Seen>& seen = player.seen();
  ASSERT_EQ(seen.size(), 12u);  // 3 motions x (3 primitives + the whole motion)
  const std::uint16_t motions[3] = {2, 0, 1};
  const std::size_t per_motion = 3 * 30 + 10;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t first_frame = begin + i * per_motion;
    for (std::size_t p = 0; p < 3; ++p) {
      const MoveEvent& e = seen[4 * i + p].event;
      EXPECT_EQ(e.motion, motions[i]) << "event " << 4 * i + p;
      EXPECT_EQ(e.primitive, p);
      // The sweep's phase is k / 29: the start is the last frame at or below 0.3 (k = 8),
      // the end the second of the frames at or above 0.75 (k = 22, 23); the event
      // comes with that frame.
      const std::size_t sweep_start = first_frame + 30 * p;
      EXPECT_EQ(e.start_capture_ns, player.time_of(sweep_start + 8)) << "event " << 4 * i + p;
      EXPECT_EQ(e.end_capture_ns, player.time_of(sweep_start + 23));
      EXPECT_EQ(seen[4 * i + p].frame, sweep_start + 23);
      EXPECT_GT(e.quality, 0.9f);  // the exact imitation: R^2 1, distances near 0
      EXPECT_LE(e.quality, 1.0f);
      EXPECT_GT(e.peak_speed_mm_s, 0.0f);
    }
    const MoveEvent& whole = seen[4 * i + 3].event;
    EXPECT_EQ(whole.motion, motions[i]);
    EXPECT_EQ(whole.primitive, kWholeMotion);
    EXPECT_EQ(whole.start_capture_ns, seen[4 * i].event.start_capture_ns);
    EXPECT_EQ(whole.end_capture_ns, seen[4 * i + 2].event.end_capture_ns);
    EXPECT_EQ(whole.peak_speed_mm_s, std::max({seen[4 * i].event.peak_speed_mm_s, seen[4 * i + 1].event.peak_speed_mm_s,
                                               seen[4 * i + 2].event.peak_speed_mm_s}));
    EXPECT_GT(whole.quality, 0.9f);
  }
  EXPECT_EQ(player.detector().events_detected(), 12u);
  EXPECT_EQ(player.detector().events_dropped(), 0u);
}

TEST(MoveDetector, NothingWhenIdleWithoutInputOrWhenNothingIsRecognised) {
  StepTablesShape shape;
  const Tables tables = test::step_tables(shape);
  Player player(tables);
  // (No jump from half way through one primitive to the end of another: in the step
  // tables every primitive's estimate reads the same x coordinates, so the recogniser's
  // one frame of memory at such a jump would complete the first one.)
  hold(player, shape, 1, 1, 1.0, 60);  // at an end, never having started
  std::mt19937 rng(5);
  for (int k = 0; k < 60; ++k)
    player.play(noisy(test::step_user_frame(shape, 1, 0, 0.9), 20.0, rng));  // jitter near an end
  hold(player, shape, 0, 0, 0.0, 60);                                        // at the start
  hold(player, shape, 0, 0, 0.5, 60);                                        // half way
  for (int k = 0; k < 60; ++k) player.play(noisy(test::step_user_frame(shape, 0, 0, 0.5), 20.0, rng));
  hold(player, shape, 0, 0, 0.0, 60);
  Frame none = test::step_user_frame(shape, 0, 0, 0.0);
  none.valid.reset();  // every marker invalid
  for (int k = 0; k < 30; ++k) player.play(none);
  Frame wrong = test::step_user_frame(shape, 0, 0, 0.0);
  wrong.marker_count = static_cast<std::uint16_t>(shape.markers - 1);
  for (int k = 0; k < 30; ++k) player.play(wrong);
  EXPECT_TRUE(player.seen().empty());
  for (const Seen& s : player.seen()) {
    std::printf("  unexpected event %d/%d at frame %zu, start %lld end %lld\n", s.event.motion, s.event.primitive,
                s.frame, static_cast<long long>(s.event.start_capture_ns),
                static_cast<long long>(s.event.end_capture_ns));
  }

  // A detector fed frames the recogniser has not decided (flags 0), and frames without
  // input that carry a held pose from the end of a primitive: nothing.
  MoveDetector detector(tables);
  PoseOutput undecided;
  undecided.flags = 0;
  undecided.motion = 0;
  undecided.primitive = 0;
  undecided.estimate = 1000.0f;
  PoseOutput held = undecided;
  held.flags = kPoseNoInput | kPoseValid;
  MoveEvent e;
  for (int k = 0; k < 50; ++k) {
    Frame f = test::step_user_frame(shape, 0, 0, k % 2 == 0 ? 0.0 : 1.0);
    f.capture_time_ns = k * kFrameNs;
    undecided.estimate = held.estimate = k % 2 == 0 ? 0.0f : 390.0f;
    undecided.capture_time_ns = held.capture_time_ns = f.capture_time_ns;
    detector.observe(undecided, f);
    detector.observe(held, f);
    EXPECT_FALSE(detector.next_event(e)) << k;
  }
  EXPECT_EQ(detector.events_detected(), 0u);
}

TEST(MoveDetector, AHalfDoneOrAbandonedMoveGivesNothingAndARepetitionGivesOneEventEach) {
  StepTablesShape shape;
  const Tables tables = test::step_tables(shape);
  Player player(tables);
  sweep(player, shape, 0, 0, 0.0, 0.7, 20);  // not far enough
  hold(player, shape, 0, 0, 0.7, 10);
  EXPECT_TRUE(player.seen().empty());
  // Started as primitive (0, 0), then the user changes to (1, 1) half way and ends there:
  // its move never started in its own start region.
  sweep(player, shape, 0, 0, 0.0, 0.5, 10);
  sweep(player, shape, 1, 1, 0.5, 1.0, 10);
  hold(player, shape, 1, 1, 1.0, 10);
  EXPECT_TRUE(player.seen().empty());
  // Three repetitions of (1, 0), each back to the start: three events, no whole motion
  // (its primitive 1 never came).
  for (int r = 0; r < 3; ++r) {
    sweep(player, shape, 1, 0, 0.0, 1.0, 25);
    hold(player, shape, 1, 0, 1.0, 5);
  }
  ASSERT_EQ(player.seen().size(), 3u);
  for (const Seen& s : player.seen()) {
    EXPECT_EQ(s.event.motion, 1);
    EXPECT_EQ(s.event.primitive, 0);
  }
}

TEST(MoveDetector, AWholeMotionNeedsItsPrimitivesInOrderAndWithoutALongPause) {
  StepTablesShape shape;  // 2 motions x 2 primitives
  const Tables tables = test::step_tables(shape);
  Player player(tables);
  sweep(player, shape, 0, 1, 0.0, 1.0, 30);  // the second primitive first: no motion
  sweep(player, shape, 0, 0, 0.0, 1.0, 30);
  sweep(player, shape, 1, 0, 0.0, 1.0, 30);  // another motion between: breaks it
  sweep(player, shape, 0, 1, 0.0, 1.0, 30);
  ASSERT_EQ(player.seen().size(), 4u);
  for (const Seen& s : player.seen()) EXPECT_NE(s.event.primitive, kWholeMotion);
  sweep(player, shape, 0, 0, 0.0, 1.0, 30);
  hold(player, shape, 0, 0, 1.0, 60);  // a 2 s pause (max_motion_gap_s 1.5 s)
  sweep(player, shape, 0, 1, 0.0, 1.0, 30);
  ASSERT_EQ(player.seen().size(), 6u);
  for (const Seen& s : player.seen()) EXPECT_NE(s.event.primitive, kWholeMotion);
  sweep(player, shape, 0, 0, 0.0, 1.0, 30);
  hold(player, shape, 0, 0, 1.0, 30);  // a 1 s pause: still the motion
  sweep(player, shape, 0, 1, 0.0, 1.0, 30);
  ASSERT_EQ(player.seen().size(), 9u);
  EXPECT_EQ(player.seen()[8].event.primitive, kWholeMotion);
  EXPECT_EQ(player.seen()[8].event.motion, 0);

  // A new user (reset) forgets the motion under way.
  sweep(player, shape, 1, 0, 0.0, 1.0, 30);
  player.detector().reset();
  player.step().reset();
  player.step().set_coordinate_scale(1.0);
  sweep(player, shape, 1, 1, 0.0, 1.0, 30);
  ASSERT_EQ(player.seen().size(), 11u);
  EXPECT_EQ(player.seen()[10].event.primitive, 1);
}

// The peak speed: the fastest selected-variable marker's 0.1 s backward difference,
// computed here from the user poses themselves.
TEST(MoveDetector, ThePeakSpeedIsTheFastestSelectedMarkersOverTheMove) {
  StepTablesShape shape;
  const Tables tables = test::step_tables(shape);
  Player player(tables);
  hold(player, shape, 1, 0, 0.0, 5);
  const std::size_t frames = 31;  // a sweep of 1 s
  sweep(player, shape, 1, 0, 0.0, 1.0, frames);
  ASSERT_EQ(player.seen().size(), 1u);
  const MoveEvent& e = player.seen()[0].event;
  const auto phase = [&](std::size_t frame) {
    return frame < 5 ? 0.0 : static_cast<double>(frame - 5) / static_cast<double>(frames - 1);
  };
  double expected = 0;
  for (std::size_t f = 0; f < player.frames(); ++f) {
    if (player.time_of(f) < e.start_capture_ns || player.time_of(f) > e.end_capture_ns) continue;
    const std::vector<double> now = test::step_user_pose(shape, 1, 0, phase(f));
    const std::vector<double> before = test::step_user_pose(shape, 1, 0, phase(f - 3));  // 0.1 s earlier
    for (std::size_t u = 1; u <= shape.variables; ++u) {
      double d2 = 0;
      for (std::size_t k = 0; k < 3; ++k) d2 += std::pow(now[3 * u + k] - before[3 * u + k], 2);
      expected = std::max(expected, std::sqrt(d2) / (3.0 * kFrameNs * 1e-9));
    }
  }
  EXPECT_GT(expected, 200.0);
  EXPECT_NEAR(e.peak_speed_mm_s, expected, expected * 1e-3);

  // Twice as fast, twice the speed.
  Player fast(tables);
  hold(fast, shape, 1, 0, 0.0, 5);
  sweep(fast, shape, 1, 0, 0.0, 1.0, 16);
  ASSERT_EQ(fast.seen().size(), 1u);
  EXPECT_NEAR(fast.seen()[0].event.peak_speed_mm_s / e.peak_speed_mm_s, 2.0, 0.1);
}

TEST(MoveDetector, ACloserImitationScoresHigherThanASloppierOne) {
  StepTablesShape shape;
  const Tables tables = test::step_tables(shape);
  double quality[3] = {};
  const double noise[3] = {2.0, 15.0, 40.0};
  for (int i = 0; i < 3; ++i) {
    Player player(tables);
    std::mt19937 rng(100 + i);
    for (int r = 0; r < 3; ++r) perform(player, shape, static_cast<std::size_t>(r % 2), 30, noise[i], &rng);
    ASSERT_EQ(player.seen().size(), 9u) << "noise " << noise[i];
    double sum = 0;
    for (std::size_t j = 0; j < player.seen().size(); ++j) {
      EXPECT_EQ(player.seen()[j].event.motion, (j / 3) % 2) << "noise " << noise[i] << " event " << j;
      sum += player.seen()[j].event.quality;
    }
    quality[i] = sum / 9.0;
    std::printf("  noise %4.1f mm: mean quality %.3f\n", noise[i], quality[i]);
  }
  EXPECT_GT(quality[0], quality[1]);
  EXPECT_GT(quality[1], quality[2]);
  EXPECT_GT(quality[0], 0.9);
  EXPECT_LT(quality[2], 0.7);
}

// Hidden selected markers: the subset regressions of lower R^2 lower the fit, and with
// every selected marker hidden for a few frames the move still completes.
TEST(MoveDetector, OcclusionLowersTheFitWithoutLosingTheMove) {
  StepTablesShape shape;
  Tables tables = test::step_tables(shape);
  // Give the subsets R^2 by how many variables they use (full 1.0, two 0.8, one 0.6).
  for (MotionTable& m : tables.motions) {
    for (PrimitiveTable& p : m.primitives) {
      for (std::size_t mask = 1; mask <= p.subsets.size(); ++mask) {
        const int bits = __builtin_popcount(static_cast<unsigned>(mask));
        p.subsets[mask - 1].r2 = bits == 3 ? 1.0f : bits == 2 ? 0.8f : 0.6f;
      }
    }
  }
  Player clear(tables), hidden(tables);
  sweep(clear, shape, 0, 1, 0.0, 1.0, 30);
  for (std::size_t k = 0; k < 30; ++k) {
    Frame f = test::step_user_frame(shape, 0, 1, static_cast<double>(k) / 29.0);
    if (k >= 10 && k < 14) {
      f.valid[1] = f.valid[2] = f.valid[3] = false;  // no estimate
    } else if (k % 2 == 0) {
      f.valid[2] = false;  // two of three variables
    }
    hidden.play(f);
  }
  ASSERT_EQ(clear.seen().size(), 1u);
  ASSERT_EQ(hidden.seen().size(), 1u);
  EXPECT_EQ(hidden.seen()[0].event.primitive, 1);
  EXPECT_LT(hidden.seen()[0].event.quality, clear.seen()[0].event.quality - 0.05f);
}

TEST(MoveDetector, RefusesParametersOutOfRange) {
  const Tables tables = test::step_tables(StepTablesShape{});
  const auto with = [&](auto change) {
    MoveDetectorParams p;
    change(p);
    return p;
  };
  EXPECT_THROW(MoveDetector(tables, with([](MoveDetectorParams& p) { p.start_fraction = 0.9f; })),
               std::invalid_argument);
  EXPECT_THROW(MoveDetector(tables, with([](MoveDetectorParams& p) { p.start_fraction = -0.1f; })),
               std::invalid_argument);
  EXPECT_THROW(MoveDetector(tables, with([](MoveDetectorParams& p) { p.end_fraction = 1.5f; })), std::invalid_argument);
  EXPECT_THROW(MoveDetector(tables, with([](MoveDetectorParams& p) { p.quality_half_distance_mm = 0.0f; })),
               std::invalid_argument);
  EXPECT_THROW(MoveDetector(tables, with([](MoveDetectorParams& p) { p.speed_span_s = 0.0; })), std::invalid_argument);
  EXPECT_THROW(MoveDetector(tables, with([](MoveDetectorParams& p) { p.max_motion_gap_s = std::nan(""); })),
               std::invalid_argument);
  try {
    MoveDetector(tables, with([](MoveDetectorParams& p) { p.end_fraction = 2.0f; }));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("end_fraction"), std::string::npos) << e.what();
  }
}

// Synthetic users of the embedded punch (other body sizes than the training users',
// time warp, lag, noise) through tables kata::train made: each user's punch gives the
// punch's primitives in order and the whole motion; the noisier user scores lower.
TEST(MoveDetector, SyntheticUsersOfThePunchGiveItsPrimitivesAndTheWholeMotion) {
  const test::PunchTables& trained = test::punch_tables();
  const Tables& tables = trained.tables;
  ASSERT_EQ(tables.motions.size(), 1u);
  const std::size_t primitives = tables.motions[0].primitives.size();
  const ResolvedGroups groups = resolve_groups(*builtin_group_set("cmu41"), trained.actor.layout());
  double quality_by_noise[2] = {};
  std::size_t complete_users[2] = {};
  const double noise[2] = {3.0, 30.0};
  for (int n = 0; n < 2; ++n) {
    double sum = 0;
    std::size_t count = 0;
    for (std::uint32_t seed = 3; seed <= 8; ++seed) {
      SyntheticUserParams params;
      params.seed = seed;
      params.body_scale = seed % 2 == 0 ? 1.15 : 0.8;
      params.noise_mm = noise[n];
      const SyntheticUser user = synthesize_user(trained.actor, groups, params);
      FrameStep step(tables, FrameStepParams{});  // calibrates the body size on the first second
      MoveDetector detector(tables);
      std::vector<MoveEvent> events;
      // The visitor stands still for 1.5 s before punching (the frame step measures the
      // body size over the first second of frames: the punch must not fall into it).
      constexpr std::size_t kStand = 45;
      for (std::size_t f = 0; f < kStand + user.user.frame_count(); ++f) {
        Frame frame = user.user.frame(f < kStand ? 0 : f - kStand);
        frame.capture_time_ns = static_cast<std::int64_t>(f) * kFrameNs;
        detector.observe(step.step(frame), frame);
        MoveEvent e;
        while (detector.next_event(e)) events.push_back(e);
      }
      std::printf("  noise %4.1f mm, seed %u: %zu events:", noise[n], seed, events.size());
      for (const MoveEvent& e : events) {
        std::printf(" %d/%d q%.2f v%.0f", e.motion, e.primitive == kWholeMotion ? -1 : e.primitive,
                    static_cast<double>(e.quality), static_cast<double>(e.peak_speed_mm_s));
      }
      std::printf("\n");
      std::vector<int> times_seen(primitives + 1, 0);  // [primitives]: the whole motion
      for (const MoveEvent& e : events) {
        EXPECT_EQ(e.motion, 0);  // the punch, the only motion there is
        EXPECT_GE(e.end_capture_ns, e.start_capture_ns);
        ASSERT_TRUE(e.primitive == kWholeMotion || e.primitive < primitives);
        ++times_seen[e.primitive == kWholeMotion ? primitives : e.primitive];
        sum += e.quality;
        ++count;
      }
      // One punch: no event twice (no spurious event), with either noise.
      for (std::size_t k = 0; k <= primitives; ++k) EXPECT_LE(times_seen[k], 1) << "seed " << seed << " kind " << k;
      bool every = true;
      for (int t : times_seen) every = every && t == 1;
      // In order: the events of a complete punch are 0, 1, ..., then the whole motion.
      if (every) {
        for (std::size_t k = 0; k < primitives; ++k) EXPECT_EQ(events[k].primitive, k) << "seed " << seed;
        ++complete_users[n];
      }
    }
    quality_by_noise[n] = count > 0 ? sum / static_cast<double>(count) : 0.0;
  }
  std::printf(
      "  users with every primitive and the whole motion: %zu of 6 (3 mm), %zu of 6 (30 mm); mean quality "
      "%.3f (3 mm), %.3f (30 mm)\n",
      complete_users[0], complete_users[1], quality_by_noise[0], quality_by_noise[1]);
  EXPECT_EQ(complete_users[0], 6u);
  // SHORTFALL, pinned as measured: with 30 mm of noise on every coordinate (the
  // recognition tests' stress level) 2 of the 6 users lose one primitive's event (and so
  // the motion's): a single frame's estimate then swings by half the primitive's range,
  // and a short primitive (the punch's first: 7 frames) seldom shows two frames beyond
  // end_fraction after one in its start region. None gives a spurious event.
  EXPECT_GE(complete_users[1], 4u);
  EXPECT_GT(quality_by_noise[0], quality_by_noise[1]);
}

}  // namespace
}  // namespace kata
