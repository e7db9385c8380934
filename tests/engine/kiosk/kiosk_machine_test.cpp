// The kiosk's state machine on its own (pure: signals in, events out), its presence
// rule and the validation of its options.
#include <gtest/gtest.h>

#include <string>

#include "engine/kiosk/kiosk_machine.hpp"
#include "engine/kiosk/kiosk_options.hpp"
#include "tests/engine/kiosk/kiosk_installation.hpp"

namespace kata {
namespace {

constexpr std::int64_t kMs = 1'000'000;

KioskTimings two_motions() {
  KioskTimings t;
  t.motions = 2;
  t.recording_ns[0] = 3000 * kMs;
  t.recording_ns[1] = 2000 * kMs;
  t.get_ready_ns = 1000 * kMs;
  t.calibration_absence_ns = 5000 * kMs;
  t.play_absence_ns = 10000 * kMs;
  t.training_timeout_ns = 8000 * kMs;
  return t;
}

// Signals of a visitor who keeps moving, with the recording buffers free.
KioskSignals moving(std::int64_t now) {
  KioskSignals s;
  s.now_ns = now;
  s.person_moving = true;
  s.person_in_view = true;
  s.recording_ready = true;
  return s;
}

// Drives the machine period by period (30 Hz) from `from` to `to` with `base` signals,
// returning every event seen.
std::uint16_t run(KioskMachine& m, std::int64_t from, std::int64_t to, KioskSignals base) {
  std::uint16_t events = 0;
  for (std::int64_t t = from; t < to; t += 33 * kMs) {
    base.now_ns = t;
    events |= m.update(base).events;
  }
  return events;
}

// play_first (KioskOptions' default): the start plays at once; a start while playing
// calibrates; a start while calibrating is ignored.
TEST(KioskMachine, PlayFirstPlaysAtOnceAndAStartWhilePlayingCalibrates) {
  KioskTimings t = two_motions();
  t.play_first = true;
  KioskMachine m(t, 0);
  KioskSignals start = moving(1000 * kMs);
  start.start_requested = true;
  EXPECT_EQ(m.update(start).events, kEventEnteredPlay | kEventPlayAtOnce);
  EXPECT_EQ(m.mode(), KioskMode::kPlay);
  EXPECT_EQ(m.phase(), CalibrationPhase::kNone);
  EXPECT_EQ(run(m, 1033 * kMs, 4000 * kMs, moving(0)), 0) << "PLAY until asked";
  start.now_ns = 4000 * kMs;
  EXPECT_EQ(m.update(start).events, kEventSessionStarted);
  EXPECT_EQ(m.mode(), KioskMode::kCalibrate);
  EXPECT_EQ(m.phase(), CalibrationPhase::kGetReady);
  start.now_ns = 4033 * kMs;
  EXPECT_EQ(m.update(start).events & kEventStartIgnored, kEventStartIgnored);
  EXPECT_EQ(m.mode(), KioskMode::kCalibrate);
  // A start together with kAttract: ATTRACT wins.
  KioskMachine again(t, 0);
  again.update(start);
  ASSERT_EQ(again.mode(), KioskMode::kPlay);
  KioskSignals both = moving(5000 * kMs);
  both.start_requested = true;
  both.attract_requested = true;
  EXPECT_NE(again.update(both).events & kEventEnteredAttract, 0);
  EXPECT_EQ(again.mode(), KioskMode::kAttract);
}

TEST(KioskMachine, WalksAttractCalibratePlayOnTimersAndTheTrainersAnswer) {
  KioskMachine m(two_motions(), 0);
  EXPECT_EQ(m.mode(), KioskMode::kAttract);
  EXPECT_EQ(run(m, 0, 5000 * kMs, moving(0)), 0) << "ATTRACT waits for a start";
  KioskSignals start = moving(5000 * kMs);
  start.start_requested = true;
  EXPECT_EQ(m.update(start).events, kEventSessionStarted);
  EXPECT_EQ(m.mode(), KioskMode::kCalibrate);
  EXPECT_EQ(m.phase(), CalibrationPhase::kGetReady);

  // Get ready lasts 1 s; then motion 0 records for 3 s.
  KioskUpdate u = m.update(moving(5990 * kMs));
  EXPECT_EQ(u.events, 0);
  u = m.update(moving(6000 * kMs));
  EXPECT_EQ(u.events, kEventRecordingStarted);
  EXPECT_EQ(m.phase(), CalibrationPhase::kRecording);
  EXPECT_EQ(m.calibration_index(), 0u);
  EXPECT_EQ(m.update(moving(8999 * kMs)).events, 0);
  u = m.update(moving(9000 * kMs));
  EXPECT_EQ(u.events, kEventRecordingEnded);
  EXPECT_EQ(u.ended_index, 0u);
  EXPECT_EQ(m.phase(), CalibrationPhase::kGetReady);
  EXPECT_EQ(m.calibration_index(), 1u);
  EXPECT_EQ(m.update(moving(10000 * kMs)).events, kEventRecordingStarted);
  u = m.update(moving(12000 * kMs));
  EXPECT_EQ(u.events, kEventRecordingEnded | kEventAllRecorded);
  EXPECT_EQ(u.ended_index, 1u);
  EXPECT_EQ(m.phase(), CalibrationPhase::kTraining);

  // The trainer answers: PLAY.
  KioskSignals done = moving(12100 * kMs);
  done.training_finished = true;
  EXPECT_EQ(m.update(done).events, kEventEnteredPlay);
  EXPECT_EQ(m.mode(), KioskMode::kPlay);

  // Moving keeps PLAY; 10 s with no one moving returns to ATTRACT.
  EXPECT_EQ(run(m, 12200 * kMs, 30000 * kMs, moving(0)), 0);
  KioskSignals away;
  away.recording_ready = true;
  std::uint16_t events = 0;
  std::int64_t t = 30000 * kMs;
  for (; m.mode() == KioskMode::kPlay && t < 60000 * kMs; t += 33 * kMs) {
    away.now_ns = t;
    const KioskUpdate a = m.update(away);
    events |= a.events;
    if (a.events & kEventEnteredAttract) {
      EXPECT_EQ(a.attract_reason, AttractReason::kPlayAbsence);
    }
  }
  EXPECT_EQ(events, kEventEnteredAttract);
  EXPECT_NEAR(static_cast<double>(t - 30000 * kMs), 10000.0 * kMs, 40.0 * kMs);
}

TEST(KioskMachine, GetReadyWaitsForTheRecordingBuffers) {
  KioskMachine m(two_motions(), 0);
  KioskSignals s = moving(0);
  s.start_requested = true;
  m.update(s);
  KioskSignals busy = moving(0);
  busy.recording_ready = false;  // the trainer still copies an older session's frames
  EXPECT_EQ(run(m, 33 * kMs, 3000 * kMs, busy), 0);
  EXPECT_EQ(m.phase(), CalibrationPhase::kGetReady);
  EXPECT_EQ(m.update(moving(3000 * kMs)).events, kEventRecordingStarted);
  EXPECT_EQ(m.phase_start_ns(), 3000 * kMs);
}

TEST(KioskMachine, AVisitorOutOfViewDuringCalibrationTimesOutToAttract) {
  for (const CalibrationPhase where : {CalibrationPhase::kGetReady, CalibrationPhase::kRecording}) {
    KioskMachine m(two_motions(), 0);
    KioskSignals s = moving(0);
    s.start_requested = true;
    m.update(s);
    std::int64_t t = 33 * kMs;
    while (m.phase() != where) {
      m.update(moving(t));
      t += 33 * kMs;
    }
    const std::int64_t left = t;
    KioskSignals away;
    away.recording_ready = true;
    KioskUpdate u;
    for (; m.mode() == KioskMode::kCalibrate; t += 33 * kMs) {
      away.now_ns = t;
      u = m.update(away);
    }
    EXPECT_EQ(u.events & kEventEnteredAttract, kEventEnteredAttract) << describe(where);
    EXPECT_EQ(u.attract_reason, AttractReason::kCalibrationAbsence);
    EXPECT_NEAR(static_cast<double>(t - left), 5000.0 * kMs, 70.0 * kMs) << describe(where);
  }
}

TEST(KioskMachine, StandingStillInViewIsPresenceOnlyWhileTraining) {
  KioskMachine m(two_motions(), 0);
  KioskSignals s = moving(0);
  s.start_requested = true;
  m.update(s);
  std::int64_t t = 33 * kMs;
  while (m.phase() != CalibrationPhase::kTraining) {
    m.update(moving(t));
    t += 33 * kMs;
  }
  KioskSignals still;
  still.person_in_view = true;
  still.recording_ready = true;
  // 7 s standing still while training: no absence (the timeout is 8 s).
  EXPECT_EQ(run(m, t, t + 7000 * kMs, still) & kEventEnteredAttract, 0);
  // The training timeout: PLAY (with the default tables).
  const std::uint16_t events = run(m, t + 7000 * kMs, t + 8100 * kMs, still);
  EXPECT_EQ(events, kEventTrainingTimedOut | kEventEnteredPlay);
  // In PLAY, standing still is no presence: ATTRACT 10 s later.
  EXPECT_EQ(run(m, t + 8100 * kMs, t + 19000 * kMs, still) & kEventEnteredAttract, kEventEnteredAttract);
}

TEST(KioskMachine, AttractCommandEndsEveryModeAndStartIsIgnoredOutsideAttract) {
  for (int stop_at = 0; stop_at < 5; ++stop_at) {  // get ready, recording, training, play, attract
    KioskMachine m(two_motions(), 0);
    KioskSignals s = moving(0);
    s.start_requested = true;
    m.update(s);
    std::int64_t t = 33 * kMs;
    auto reached = [&] {
      switch (stop_at) {
        case 0: return m.phase() == CalibrationPhase::kGetReady;
        case 1: return m.phase() == CalibrationPhase::kRecording;
        case 2: return m.phase() == CalibrationPhase::kTraining;
        case 3: return m.mode() == KioskMode::kPlay;
        default: return true;
      }
    };
    KioskSignals step = moving(0);
    step.training_finished = stop_at == 3;
    while (!reached()) {
      step.now_ns = t;
      m.update(step);
      t += 33 * kMs;
    }
    if (stop_at == 4) {  // ATTRACT already: kAttract changes nothing
      KioskMachine a(two_motions(), 0);
      KioskSignals c = moving(t);
      c.attract_requested = true;
      EXPECT_EQ(a.update(c).events, 0);
      EXPECT_EQ(a.mode(), KioskMode::kAttract);
      continue;
    }
    const KioskMode mode_before = m.mode();
    const CalibrationPhase phase_before = m.phase();
    KioskSignals again = moving(t);
    again.start_requested = true;
    EXPECT_EQ(m.update(again).events & (kEventStartIgnored | kEventSessionStarted), kEventStartIgnored) << stop_at;
    EXPECT_EQ(m.mode(), mode_before);
    EXPECT_EQ(m.phase(), phase_before);
    KioskSignals attract = moving(t + 33 * kMs);
    attract.attract_requested = true;
    const KioskUpdate u = m.update(attract);
    EXPECT_EQ(u.events, kEventEnteredAttract) << stop_at;
    EXPECT_EQ(u.attract_reason, AttractReason::kCommand);
    EXPECT_EQ(m.mode(), KioskMode::kAttract);
    EXPECT_EQ(m.phase(), CalibrationPhase::kNone);
  }
}

TEST(PresenceDetector, MovementIsADisplacementBeyondTheThresholdOrSomeoneSteppingIn) {
  PresenceDetector p(20.0);
  Frame f;
  f.marker_count = 3;
  for (int i = 0; i < 3; ++i) f.set_marker(static_cast<std::size_t>(i), Vec3f(100.0f * i, 0, 1000));
  EXPECT_FALSE(p.update(nullptr).in_view);
  auto v = p.update(&f);
  EXPECT_TRUE(v.in_view);
  EXPECT_TRUE(v.moving) << "someone stepped in";
  f.position_mm[1].x() += 15.0f;  // noise-sized, twice: 15 mm then 19 mm from the anchor
  EXPECT_FALSE(p.update(&f).moving);
  f.position_mm[1].x() += 4.0f;
  EXPECT_FALSE(p.update(&f).moving);
  f.position_mm[1].x() += 2.0f;  // 21 mm from the anchor
  EXPECT_TRUE(p.update(&f).moving);
  EXPECT_FALSE(p.update(&f).moving) << "the anchor moved with the movement";
  Frame empty;
  empty.marker_count = 3;
  v = p.update(&empty);
  EXPECT_FALSE(v.in_view);
  EXPECT_FALSE(v.moving);
  f.valid[2] = false;  // back in view without marker 2: the new anchor lacks it
  EXPECT_TRUE(p.update(&f).moving) << "back in view";
  // A marker the anchor lacks gives no movement, however far it is.
  f.valid[2] = true;
  f.position_mm[2].z() += 500.0f;
  EXPECT_FALSE(p.update(&f).moving);
}

TEST(KioskOptions, DefaultsAreValidAndEveryBadFieldIsNamed) {
  const Tables& tables = test::kiosk_installation().tables;
  EXPECT_EQ(kiosk_options_problem(KioskOptions{}, tables), "");
  EXPECT_EQ(session_motion_list(KioskOptions{}, tables), (std::vector<std::uint16_t>{0, 1}));
  struct Case {
    void (*spoil)(KioskOptions&);
    const char* field;
  };
  const Case cases[] = {
      {[](KioskOptions& o) { o.session_motions = {2}; }, "session_motions[0]"},
      {[](KioskOptions& o) {
         o.session_motions = {1, 1};
       },
       "session_motions[1]"},
      {[](KioskOptions& o) { o.get_ready_s = -1; }, "get_ready_s"},
      {[](KioskOptions& o) { o.max_lag_s = std::nan(""); }, "max_lag_s"},
      {[](KioskOptions& o) { o.calibration_absence_s = 0; }, "calibration_absence_s"},
      {[](KioskOptions& o) { o.play_absence_s = 1e9; }, "play_absence_s"},
      {[](KioskOptions& o) { o.training_timeout_s = 0; }, "training_timeout_s"},
      {[](KioskOptions& o) { o.presence_motion_mm = 0; }, "presence_motion_mm"},
      {[](KioskOptions& o) { o.min_r2 = 1.5; }, "min_r2"},
      {[](KioskOptions& o) { o.min_valid_fraction = -0.1; }, "min_valid_fraction"},
  };
  for (const Case& c : cases) {
    KioskOptions o;
    c.spoil(o);
    const std::string problem = kiosk_options_problem(o, tables);
    EXPECT_EQ(problem.rfind(c.field, 0), 0u) << problem;
    try {
      validate_kiosk_options(o, tables);
      ADD_FAILURE() << c.field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(c.field), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace kata
