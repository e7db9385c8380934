// Whole kiosk sessions on the simulated HAL and the simulated clock (docs/kiosk.md): a real ControlLoop whose processor is the KioskProcessor, a synthetic
// visitor (engine/synth, body 0.8 of the actor's) who follows what the kiosk shows, and
// the CalibrationTrainer on a real thread of its own. One test thread drives every loop
// activity period by period; while the trainer works, the test spaces the simulated
// periods 2 ms apart in real time (the control thread never waits for the trainer: it
// polls the hand-over each period and keeps serving).
//
// The control thread allocates nothing: the process's allocation counter
// (tools/instrument/allocation_counter: operator new and the malloc family) counts for
// the test thread alone (the trainer allocates, by design).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <utility>
#include <vector>

#include "engine/kiosk/calibration_trainer.hpp"
#include "engine/kiosk/kiosk_processor.hpp"
#include "engine/loop/control_loop.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "engine/protocol/pose_stream.hpp"
#include "hal/sim/recording_sink.hpp"
#include "hal/sim/simulated_clock.hpp"
#include "hal/sim/simulated_gpio.hpp"
#include "hal/sim/simulated_source.hpp"
#include "platform/linux/monotonic_clock.hpp"
#include "tests/engine/kiosk/kiosk_installation.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata {
namespace {

constexpr double kRateHz = 30.0;

std::vector<Frame> frames_of(const Recording& r) {
  std::vector<Frame> out;
  for (std::size_t f = 0; f < r.frame_count(); ++f) out.push_back(r.frame(f));
  return out;
}

std::size_t frame_index(std::int64_t since_ns, std::int64_t now_ns) {
  if (now_ns <= since_ns) return 0;
  return static_cast<std::size_t>(std::llround(static_cast<double>(now_ns - since_ns) * 1e-9 * kRateHz));
}

// What the visitor does; the source's generator asks every frame.
enum class Act { kAway, kStand, kFollowKiosk, kPerform, kHideRoot };

// The synthetic visitor: one take per session motion for the calibration, and a play
// script (right punch, left punch, twice) with the truth of every frame.
struct Visitor {
  std::vector<std::vector<Frame>> calibration;  // per session motion
  std::vector<Frame> performance;
  std::vector<int> truth_motion;   // per performance frame: the installation motion
  std::vector<int> truth_take;     // per performance frame: which of the four takes
  std::vector<bool> truth_moving;  // the true actor frame lies inside one of its primitives
  std::size_t markers = 0;
  std::vector<std::uint16_t> root;

  std::atomic<Act> act{Act::kAway};
  std::int64_t perform_start_ns = 0;
  const KioskProcessor* kiosk = nullptr;
  Clock* clock = nullptr;

  Visitor() {
    const test::KioskInstallation& k = test::kiosk_installation();
    markers = k.tables.user_markers.size();
    root = k.tables.user_root_markers;
    for (std::size_t m = 0; m < 2; ++m) calibration.push_back(frames_of(test::kiosk_visitor(m, 101 + m).user));
    for (std::size_t i = 0; i < 4; ++i) {  // right, left, right, left
      const std::size_t m = i % 2;
      const SyntheticUser take = test::kiosk_visitor(m, static_cast<std::uint32_t>(201 + i));
      for (std::size_t f = 0; f < take.user.frame_count(); ++f) {
        performance.push_back(take.user.frame(f));
        truth_motion.push_back(static_cast<int>(m));
        truth_take.push_back(static_cast<int>(i));
        bool inside = false;
        const double a = take.actor_frame[f];
        for (const PrimitiveTable& p : k.tables.motions[m].primitives) {
          inside = inside || (a >= p.actor_start && a < p.actor_end);
        }
        truth_moving.push_back(inside);
      }
    }
  }

  // SimulatedSource::Generator: never allocates.
  bool fill(Frame& out) const {
    const std::int64_t now = clock->now_ns();
    const Frame* f = nullptr;
    switch (act.load(std::memory_order_relaxed)) {
      case Act::kAway: break;
      case Act::kStand: f = &calibration[0][0]; break;
      case Act::kHideRoot:  // imitates, but the pelvis markers are hidden (too few valid frames)
      case Act::kFollowKiosk: {
        const KioskStatus s = kiosk->status();
        const std::vector<Frame>& take = calibration[std::min<std::size_t>(s.calibration_index, 1)];
        if (s.phase == CalibrationPhase::kRecording) {
          f = &take[std::min(frame_index(s.phase_start_ns, now), take.size() - 1)];
        } else if (s.phase == CalibrationPhase::kTraining) {
          f = &calibration.back().back();
        } else {
          f = &take.front();
        }
        break;
      }
      case Act::kPerform: f = &performance[std::min(frame_index(perform_start_ns, now), performance.size() - 1)]; break;
    }
    out.marker_count = static_cast<std::uint16_t>(markers);
    if (f == nullptr) {
      out.valid.reset();
      return true;
    }
    out.position_mm = f->position_mm;
    out.valid = f->valid;
    if (act.load(std::memory_order_relaxed) == Act::kHideRoot) {
      for (std::uint16_t r : root) out.valid[r] = false;
    }
    return true;
  }
};

// One kiosk on the simulated HAL; the trainer thread runs while the rig lives.
struct KioskRig {
  explicit KioskRig(KioskOptions kiosk_options, bool start_trainer = true)
      : options(std::move(kiosk_options)),
        trainer(installation.tables, options, FrameStepParams{}),
        kiosk(installation.tables, options, FrameStepParams{}, trainer, clock.now_ns()),
        source(
            layout(), kRateHz, [this](std::uint64_t, Frame& out) { return visitor.fill(out); }, clock),
        loop(source, kiosk, sink, clock, &gpio, ControlLoopOptions{}) {
    visitor.kiosk = &kiosk;
    visitor.clock = &clock;
    modes.reserve(kMaxPeriods);
    // The trainer polls in real time: the simulated clock is the loop's alone.
    if (start_trainer) trainer_thread = std::thread([this] { trainer.run(trainer_clock, 200); });
  }
  ~KioskRig() {
    trainer.request_stop();
    if (trainer_thread.joinable()) trainer_thread.join();
  }
  static MarkerLayout layout() {
    MarkerLayout l;
    l.labels = test::kiosk_installation().tables.user_markers;
    return l;
  }

  // One period of every activity; the mode after it is kept per period (per pose
  // packet: a period sends one, and a move event after it sometimes). No allocation.
  bool period() {
    loop.wait_period();
    while (loop.acquire_once(0) == SourceStatus::kFrame) {
    }
    if (!loop.serve_period()) return false;
    loop.drain_output();
    const KioskStatus s = kiosk.status();
    if (modes.size() < modes.capacity()) modes.push_back(s.mode);
    training_periods += s.phase == CalibrationPhase::kTraining;
    return true;
  }
  // Periods until pred() holds (true) or max_periods pass (false). While the trainer
  // works, periods are 2 ms apart in real time.
  template <typename Pred>
  bool until(Pred pred, std::size_t max_periods) {
    for (std::size_t i = 0; i < max_periods; ++i) {
      if (pred()) return true;
      if (kiosk.status().phase == CalibrationPhase::kTraining)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      if (!period()) return false;
    }
    return pred();
  }
  void periods(std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) period();
  }
  void press_button() {
    gpio.set_button(true);
    period();
    gpio.set_button(false);
    period();
  }
  KioskStatus status() const { return kiosk.status(); }
  double seconds() { return static_cast<double>(clock.now_ns()) * 1e-9; }

  static constexpr std::size_t kMaxPeriods = 1u << 15;
  const test::KioskInstallation& installation = test::kiosk_installation();
  KioskOptions options;
  SimulatedClock clock{1'000'000'000};
  MonotonicClock trainer_clock;
  SimulatedGpio gpio;
  RecordingSink sink{kMaxPeriods, 64, &clock};
  Visitor visitor;
  CalibrationTrainer trainer;
  KioskProcessor kiosk;
  SimulatedSource source;
  ControlLoop loop;
  std::thread trainer_thread;
  std::vector<KioskMode> modes;      // per period (per pose packet sent)
  std::size_t training_periods = 0;  // periods served while the trainer worked
};

// The sessions that calibrate first (KioskOptions::play_first false): the test of the
// play-first flow says so where it sets it.
KioskOptions session_options() {
  KioskOptions o;
  o.play_first = false;
  o.training_timeout_s = 3600.0;  // simulated time runs fast while the trainer works in real time
  return o;
}

class KioskSession : public ::testing::Test {
 protected:
  // A sanitizer build cannot interpose malloc: the sessions still run (ThreadSanitizer
  // checks the hand-over), and the allocation check alone is reported as skipped.
  void SetUp() override {
    // The per-thread switch sees this thread's allocations, and not another thread's.
    test::expect_deliberate_allocations_counted();
    test::expect_thread_switch_ignores_other_threads();
  }
};

TEST_F(KioskSession, AttractButtonCalibrateTwoMotionsPlayThenAttractWithoutAllocatingOrMissingAPeriod) {
  KioskRig rig(session_options());
  std::uint64_t allocations = 0;
  {
    const AllocationCountScope counting(AllocationCountScope::Threads::kCalling);

    // ATTRACT: the actor's motions in a loop, nobody there.
    rig.periods(150);
    rig.visitor.act = Act::kStand;
    rig.periods(10);
    rig.press_button();
    rig.visitor.act = Act::kFollowKiosk;
    const bool calibrating = rig.status().mode == KioskMode::kCalibrate;
    const bool played = rig.until([&] { return rig.status().mode == KioskMode::kPlay; }, 20000);
    const double play_start_s = rig.seconds();
    rig.visitor.perform_start_ns = rig.clock.now_ns();
    rig.visitor.act = Act::kPerform;
    rig.periods(rig.visitor.performance.size() + 5);
    const KioskStatus playing = rig.status();
    rig.visitor.act = Act::kAway;
    const double away_s = rig.seconds();
    std::int64_t last_moved_ns = 0;
    const bool back = rig.until(
        [&] {
          const KioskStatus s = rig.status();
          if (s.mode != KioskMode::kAttract) last_moved_ns = s.last_presence_ns;
          return s.mode == KioskMode::kAttract;
        },
        1000);
    const double back_s = rig.seconds();
    rig.periods(30);

    allocations = counting.allocations();

    ASSERT_TRUE(calibrating);
    ASSERT_TRUE(played);
    ASSERT_TRUE(back);
    EXPECT_EQ(playing.mode, KioskMode::kPlay);
    EXPECT_TRUE(playing.visitor_tables);
    EXPECT_EQ(playing.outcome, CalibrationOutcome::kVisitorTables) << describe(playing);
    EXPECT_GE(playing.last_min_r2, rig.options.min_r2);
    EXPECT_EQ(playing.counts.swaps, 1u);
    EXPECT_EQ(playing.counts.fallbacks, 0u);
    // ATTRACT play_absence_s after the visitor's last movement, which is at most that
    // long before they left.
    EXPECT_LE(back_s - away_s, rig.options.play_absence_s + 0.05);
    EXPECT_NEAR(back_s - static_cast<double>(last_moved_ns) * 1e-9, rig.options.play_absence_s, 0.05);
    EXPECT_GT(play_start_s, 0.0);
    EXPECT_GE(rig.training_periods, 1u);
    std::printf(
        "kiosk session: min R^2 %.3f, %zu periods served while the trainer worked, PLAY at %.1f s, "
        "ATTRACT again %.1f s after the visitor left\n",
        static_cast<double>(playing.last_min_r2), rig.training_periods, play_start_s - 1.0, back_s - away_s);
  }
  const bool counted = malloc_counted();
  if (counted) {
    EXPECT_EQ(allocations, 0u) << "the control thread allocated";
  }

  const LoopStats stats = rig.loop.stats();
  EXPECT_EQ(stats.missed_periods, 0u);
  EXPECT_EQ(stats.packets_out, stats.periods);
  EXPECT_EQ(rig.sink.size(), rig.modes.size() + stats.events_out);
  const KioskStatus end = rig.status();
  EXPECT_EQ(end.mode, KioskMode::kAttract);
  EXPECT_EQ(end.last_attract_reason, AttractReason::kPlayAbsence);
  EXPECT_EQ(end.counts.absence_timeouts, 1u);
  EXPECT_EQ(end.counts.sessions, 1u);
  EXPECT_FALSE(end.visitor_tables);

  // The link, decoded as a receiver does (both packet kinds): demo poses in ATTRACT and
  // CALIBRATE (every motion shown in ATTRACT), the visitor's in PLAY, whose motion ids
  // match what the visitor did; move events only in PLAY, each right after the pose
  // packet of its period, with the motion the visitor was performing.
  PoseStreamDecoder decoder;
  std::size_t right = 0, right_ok = 0, left = 0, left_ok = 0, demo_outside_play = 0, outside_play = 0;
  bool attract_showed[2] = {false, false};
  std::size_t poses = 0, events = 0, events_outside_play = 0, events_not_after_their_pose = 0;
  std::size_t primitive_events = 0, primitive_events_ok = 0;
  std::vector<MoveEventPacket> whole_motions;
  std::vector<int> whole_motion_takes;
  bool previous_was_pose = false;
  std::uint32_t previous_pose_sequence = 0;
  for (std::size_t i = 0; i < rig.sink.size(); ++i) {
    PosePacket p;
    MoveEventPacket e;
    const StreamPacketKind kind = decoder.decode_datagram(rig.sink.packet(i), p, e);
    ASSERT_NE(kind, StreamPacketKind::kRejected) << i;
    if (kind == StreamPacketKind::kMoveEvent) {
      ++events;
      events_not_after_their_pose += !previous_was_pose || e.pose_sequence != previous_pose_sequence;
      previous_was_pose = false;
      if (poses == 0 || rig.modes[poses - 1] != KioskMode::kPlay) {
        ++events_outside_play;
        continue;
      }
      // The visitor's truth at the move's first and last frame: the same take, its motion.
      const std::size_t first =
          frame_index(rig.visitor.perform_start_ns, static_cast<std::int64_t>(e.start_capture_ns));
      const std::size_t last = frame_index(rig.visitor.perform_start_ns, static_cast<std::int64_t>(e.end_capture_ns));
      EXPECT_LE(e.start_capture_ns, e.end_capture_ns) << i;
      EXPECT_GE(e.quality, 0.0f);
      EXPECT_LE(e.quality, 1.0f);
      EXPECT_GT(e.peak_speed_mm_s, 0.0f) << i;
      ASSERT_LT(last, rig.visitor.performance.size()) << "an event after the performance ended, packet " << i;
      const bool same_take = rig.visitor.truth_take[first] == rig.visitor.truth_take[last];
      const bool motion_ok = same_take && rig.visitor.truth_motion[last] == static_cast<int>(e.motion);
      if (e.primitive == kWholeMotion) {
        EXPECT_TRUE(motion_ok) << "whole motion " << e.motion << " in take " << rig.visitor.truth_take[last];
        whole_motions.push_back(e);
        whole_motion_takes.push_back(rig.visitor.truth_take[last]);
      } else {
        ++primitive_events;
        primitive_events_ok += motion_ok;
      }
      continue;
    }
    ++poses;
    previous_was_pose = true;
    previous_pose_sequence = p.sequence;
    ASSERT_LE(poses, rig.modes.size());
    const KioskMode mode = rig.modes[poses - 1];
    if (mode != KioskMode::kPlay) {
      ++outside_play;
      demo_outside_play += (p.flags & kPoseDemo) != 0 && (p.flags & kPoseValid) != 0;
      if (mode == KioskMode::kAttract && p.motion < 2) attract_showed[p.motion] = true;
      continue;
    }
    EXPECT_EQ(p.flags & kPoseDemo, 0) << i;
    if ((p.flags & kPoseValid) == 0) continue;
    const std::size_t f = frame_index(rig.visitor.perform_start_ns, static_cast<std::int64_t>(p.capture_time_ns));
    if (f >= rig.visitor.performance.size() || !rig.visitor.truth_moving[f]) continue;
    const int truth = rig.visitor.truth_motion[f];
    (truth == 0 ? right : left) += 1;
    (truth == 0 ? right_ok : left_ok) += p.motion == truth;
  }
  EXPECT_EQ(poses, rig.modes.size());
  EXPECT_EQ(decoder.counters().rejected_total(), 0u);
  EXPECT_EQ(decoder.counters().rejected_events_total(), 0u);
  EXPECT_EQ(decoder.counters().missing_events, 0u);
  EXPECT_EQ(events, stats.events);
  EXPECT_EQ(stats.events_out, stats.events);
  EXPECT_EQ(events_outside_play, 0u) << "move events in ATTRACT or CALIBRATE";
  EXPECT_EQ(events_not_after_their_pose, 0u);
  // Every take (right, left, right, left punch) is completed once as a whole motion,
  // with the motion the visitor did, in order.
  ASSERT_EQ(whole_motions.size(), 4u);
  for (std::size_t t = 0; t < whole_motions.size(); ++t) {
    EXPECT_EQ(whole_motions[t].motion, t % 2) << t;
    EXPECT_EQ(whole_motion_takes[t], static_cast<int>(t)) << t;
  }
  // ... and each take's primitives (two per punch, in the visitor's tables) once each.
  EXPECT_EQ(primitive_events_ok, primitive_events);
  EXPECT_EQ(primitive_events, 8u);
  double quality_sum = 0.0;
  for (const MoveEventPacket& w : whole_motions) quality_sum += w.quality;
  std::printf("move events in PLAY: %zu (%zu primitives, %zu whole motions, mean whole-motion quality %.2f)\n", events,
              primitive_events, whole_motions.size(), quality_sum / static_cast<double>(whole_motions.size()));
  EXPECT_EQ(demo_outside_play, outside_play);
  EXPECT_TRUE(attract_showed[0] && attract_showed[1]);
  ASSERT_GT(right, 20u);
  ASSERT_GT(left, 20u);
  std::printf("recognised in PLAY: right punch %zu/%zu, left punch %zu/%zu frames\n", right_ok, right, left_ok, left);
  EXPECT_GE(static_cast<double>(right_ok) / static_cast<double>(right), 0.9);
  EXPECT_GE(static_cast<double>(left_ok) / static_cast<double>(left), 0.9);
  if (!counted) GTEST_SKIP() << "allocations not counted: malloc cannot be interposed in this build (sanitizer)";
}

// The default (play_first): the button in ATTRACT plays at once on the installation's
// tables; the button in PLAY calibrates, and PLAY goes on on the visitor's tables; the
// status says which tables play.
TEST_F(KioskSession, TheButtonPlaysAtOnceOnTheInstallationsTablesAndAgainCalibratesTheVisitors) {
  KioskOptions o = session_options();
  o.play_first = true;
  KioskRig rig(o);
  rig.periods(30);
  rig.visitor.act = Act::kStand;
  rig.press_button();
  KioskStatus s = rig.status();
  ASSERT_EQ(s.mode, KioskMode::kPlay);
  EXPECT_FALSE(s.visitor_tables);
  EXPECT_EQ(s.outcome, CalibrationOutcome::kNone);
  EXPECT_EQ(s.counts.sessions, 0u);  // no calibration session: nothing recorded or trained
  // The visitor's poses are stepped on the installation's tables: no demo flag.
  const std::size_t before = rig.sink.size();
  rig.visitor.perform_start_ns = rig.clock.now_ns();
  rig.visitor.act = Act::kPerform;
  rig.periods(rig.visitor.performance.size());
  std::size_t stepped = 0, demo = 0;
  for (std::size_t i = before; i < rig.sink.size(); ++i) {
    PosePacket p;
    if (decode_pose_packet(rig.sink.packet(i), p) != PoseDecodeError::kNone) continue;
    demo += (p.flags & kPoseDemo) != 0;
    stepped += (p.flags & (kPoseValid | kPoseDegraded)) != 0;
  }
  EXPECT_EQ(demo, 0u);
  EXPECT_GT(stepped, rig.visitor.performance.size() / 2);
  EXPECT_EQ(rig.status().mode, KioskMode::kPlay);
  // The button again: a calibration refines the tables for this visitor.
  rig.visitor.act = Act::kStand;
  rig.press_button();
  EXPECT_EQ(rig.status().mode, KioskMode::kCalibrate);
  EXPECT_EQ(rig.status().counts.sessions, 1u);
  rig.visitor.act = Act::kFollowKiosk;
  ASSERT_TRUE(rig.until([&] { return rig.status().mode == KioskMode::kPlay; }, 20000));
  s = rig.status();
  EXPECT_TRUE(s.visitor_tables) << describe(s);
  EXPECT_EQ(s.outcome, CalibrationOutcome::kVisitorTables);
  EXPECT_EQ(s.counts.ignored_starts, 0u);
  EXPECT_EQ(rig.loop.stats().missed_periods, 0u);
}

TEST_F(KioskSession, AVisitorWhoLeavesDuringCalibrationTimesOutToAttract) {
  KioskRig rig(session_options());
  rig.periods(30);
  ASSERT_TRUE(rig.kiosk.commands().try_push(KioskCommand::kStartSession));  // the control datagram's way in
  rig.visitor.act = Act::kFollowKiosk;
  ASSERT_TRUE(rig.until([&] { return rig.status().phase == CalibrationPhase::kRecording; }, 100));
  rig.periods(20);
  rig.visitor.act = Act::kAway;
  const double left_s = rig.seconds();
  std::int64_t last_moved_ns = 0;
  ASSERT_TRUE(rig.until(
      [&] {
        const KioskStatus s = rig.status();
        if (s.mode != KioskMode::kAttract) last_moved_ns = s.last_presence_ns;
        return s.mode == KioskMode::kAttract;
      },
      1000));
  EXPECT_LE(rig.seconds() - left_s, rig.options.calibration_absence_s + 0.05);
  EXPECT_NEAR(rig.seconds() - static_cast<double>(last_moved_ns) * 1e-9, rig.options.calibration_absence_s, 0.05);
  const KioskStatus s = rig.status();
  EXPECT_EQ(s.last_attract_reason, AttractReason::kCalibrationAbsence);
  EXPECT_EQ(s.outcome, CalibrationOutcome::kAbandoned);
  EXPECT_EQ(s.counts.absence_timeouts, 1u);
  EXPECT_EQ(rig.trainer.trainings(), 0u) << "nothing was handed to training";
  EXPECT_EQ(rig.loop.stats().missed_periods, 0u);
}

TEST_F(KioskSession, PoorCalibrationFallsBackToTheDefaultTablesAndSaysWhy) {
  KioskOptions o = session_options();
  o.min_r2 = 1.0;  // no real fit reaches it
  KioskRig rig(o);
  rig.visitor.act = Act::kStand;
  rig.press_button();
  rig.visitor.act = Act::kFollowKiosk;
  ASSERT_TRUE(rig.until([&] { return rig.status().mode == KioskMode::kPlay; }, 20000));
  const KioskStatus s = rig.status();
  EXPECT_EQ(s.outcome, CalibrationOutcome::kFallbackPoorFit) << describe(s);
  EXPECT_TRUE(is_fallback(s.outcome));
  EXPECT_FALSE(s.visitor_tables);
  EXPECT_EQ(s.counts.fallbacks, 1u);
  EXPECT_EQ(s.counts.swaps, 0u);
  EXPECT_LT(s.last_min_r2, 1.0f);
  // PLAY runs on the installation's tables: the visitor's frames are recognised still.
  rig.visitor.perform_start_ns = rig.clock.now_ns();
  rig.visitor.act = Act::kPerform;
  const std::size_t before = rig.sink.size();
  rig.periods(60);
  std::size_t valid = 0;
  PoseStreamDecoder decoder;  // PLAY may send move events between the poses
  for (std::size_t i = before; i < rig.sink.size(); ++i) {
    PosePacket p;
    MoveEventPacket e;
    const StreamPacketKind kind = decoder.decode_datagram(rig.sink.packet(i), p, e);
    ASSERT_NE(kind, StreamPacketKind::kRejected) << i;
    if (kind == StreamPacketKind::kMoveEvent) {
      EXPECT_LT(e.motion, 2u) << "the installation's motion ids";
      continue;
    }
    valid += (p.flags & kPoseValid) != 0 && (p.flags & kPoseDemo) == 0;
  }
  EXPECT_GT(valid, 30u);
}

TEST_F(KioskSession, HiddenPelvisMeansTooFewValidFramesAndTheDefaultTables) {
  KioskRig rig(session_options());
  rig.visitor.act = Act::kStand;
  rig.press_button();
  rig.visitor.act = Act::kHideRoot;
  ASSERT_TRUE(rig.until([&] { return rig.status().mode == KioskMode::kPlay; }, 2000));
  const KioskStatus s = rig.status();
  EXPECT_EQ(s.outcome, CalibrationOutcome::kFallbackTooFewFrames) << describe(s);
  EXPECT_FALSE(s.visitor_tables);
  EXPECT_EQ(rig.trainer.trainings(), 0u);
}

TEST_F(KioskSession, WithoutATrainerTheCalibrationTimesOutToTheDefaultTables_StartIgnoredInPlay_AttractEndsIt) {
  KioskOptions o;
  o.play_first = false;
  o.training_timeout_s = 2.0;
  KioskRig rig(o, /*start_trainer=*/false);  // nobody runs the trainer: it never answers
  rig.visitor.act = Act::kStand;
  rig.press_button();
  rig.visitor.act = Act::kFollowKiosk;
  ASSERT_TRUE(rig.until([&] { return rig.status().phase == CalibrationPhase::kTraining; }, 2000));
  const double training_s = rig.seconds();
  ASSERT_TRUE(rig.until([&] { return rig.status().mode == KioskMode::kPlay; }, 200));
  EXPECT_NEAR(rig.seconds() - training_s, 2.0, 0.1);
  EXPECT_EQ(rig.status().outcome, CalibrationOutcome::kFallbackTimedOut);

  rig.visitor.perform_start_ns = rig.clock.now_ns();
  rig.visitor.act = Act::kPerform;
  rig.periods(10);
  // kStartSession and the button while playing: ignored, counted.
  ASSERT_TRUE(rig.kiosk.commands().try_push(KioskCommand::kStartSession));
  rig.periods(2);
  rig.press_button();
  KioskStatus s = rig.status();
  EXPECT_EQ(s.mode, KioskMode::kPlay);
  EXPECT_EQ(s.counts.ignored_starts, 2u);
  EXPECT_EQ(s.counts.sessions, 1u);
  // A queue entry that is no command is counted and ignored.
  ASSERT_TRUE(rig.kiosk.commands().try_push(static_cast<KioskCommand>(0x7F)));
  rig.periods(2);
  EXPECT_EQ(rig.status().counts.bad_commands, 1u);
  EXPECT_EQ(rig.status().mode, KioskMode::kPlay);
  // kAttract: back to ATTRACT now, with the visitor still there.
  ASSERT_TRUE(rig.kiosk.commands().try_push(KioskCommand::kAttract));
  rig.periods(1);
  s = rig.status();
  EXPECT_EQ(s.mode, KioskMode::kAttract);
  EXPECT_EQ(s.last_attract_reason, AttractReason::kCommand);
  EXPECT_EQ(s.counts.commands, 3u);
  // kAttract during CALIBRATE too; then a new session starts cleanly.
  rig.press_button();
  EXPECT_EQ(rig.status().mode, KioskMode::kCalibrate);
  EXPECT_EQ(rig.status().session, 2u);
  ASSERT_TRUE(rig.kiosk.commands().try_push(KioskCommand::kAttract));
  rig.periods(1);
  EXPECT_EQ(rig.status().mode, KioskMode::kAttract);
  EXPECT_EQ(rig.status().outcome, CalibrationOutcome::kAbandoned);
  EXPECT_EQ(rig.loop.stats().missed_periods, 0u);
}

}  // namespace
}  // namespace kata
