// The CalibrationTrainer's hand-over: recordings published and withdrawn, two slots
// alternating, results matched to their session generation, failures reported.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

#include "engine/kiosk/calibration_trainer.hpp"
#include "platform/linux/monotonic_clock.hpp"
#include "tests/engine/kiosk/kiosk_installation.hpp"

namespace kata {
namespace {

// Records the visitor imitating every session motion, as the kiosk's control side does.
void record_visitor(CalibrationTrainer& trainer, std::uint32_t seed) {
  for (std::size_t i = 0; i < trainer.session_motions(); ++i) {
    const SyntheticUser v = test::kiosk_visitor(trainer.session_motion(i), seed + static_cast<std::uint32_t>(i));
    trainer.begin_recording(i);
    for (std::size_t f = 0; f < trainer.recording_capacity(i); ++f) {
      trainer.record(i, f, v.user.frame(std::min(f, v.user.frame_count() - 1)));
    }
  }
}

CalibrationResult wait_for(const CalibrationTrainer& trainer, std::uint32_t generation) {
  for (int i = 0; i < 60000; ++i) {
    const CalibrationResult r = trainer.poll(generation);
    if (r.ready) return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return {};
}

TEST(CalibrationTrainer, BuffersAreSizedFromTheTablesAndCountValidFrames) {
  const Tables& tables = test::kiosk_installation().tables;
  CalibrationTrainer trainer(tables, KioskOptions{}, FrameStepParams{});
  ASSERT_EQ(trainer.session_motions(), 2u);
  EXPECT_EQ(trainer.lag_frames(), 18);  // 0.6 s at 30 Hz
  EXPECT_EQ(trainer.recording_capacity(1), tables.motions[1].actor_frames + 18u);
  record_visitor(trainer, 7);
  EXPECT_EQ(trainer.valid_frames(0), trainer.recording_capacity(0));
  // A frame of another marker count, or beyond the capacity, is not recorded.
  Frame odd;
  odd.marker_count = 3;
  trainer.begin_recording(0);
  trainer.record(0, 0, odd);
  trainer.record(0, trainer.recording_capacity(0), test::kiosk_visitor(0, 7).user.frame(0));
  EXPECT_EQ(trainer.valid_frames(0), 0u);
}

TEST(CalibrationTrainer, RequestsCanBeWithdrawnUntilTheTrainerPicksThemUp) {
  CalibrationTrainer trainer(test::kiosk_installation().tables, KioskOptions{}, FrameStepParams{});
  EXPECT_TRUE(trainer.recordings_free());
  EXPECT_FALSE(trainer.train_pending()) << "nothing asked";
  ASSERT_TRUE(trainer.request_training(1));
  EXPECT_FALSE(trainer.recordings_free()) << "published: the control side must not write";
  EXPECT_FALSE(trainer.request_training(2)) << "one request at a time";
  trainer.cancel_pending();
  EXPECT_TRUE(trainer.recordings_free());
  EXPECT_FALSE(trainer.train_pending()) << "withdrawn";
  EXPECT_FALSE(trainer.poll(1).ready);
  EXPECT_FALSE(trainer.poll(0).ready) << "generation 0 is never a session";
}

TEST(CalibrationTrainer, SlotsAlternateAndAResultIsTakenOnlyByItsGeneration) {
  CalibrationTrainer trainer(test::kiosk_installation().tables, KioskOptions{}, FrameStepParams{});
  MonotonicClock clock;
  std::thread worker([&trainer, &clock] { trainer.run(clock, 200); });
  record_visitor(trainer, 11);

  ASSERT_TRUE(trainer.request_training(1));
  const CalibrationResult first = wait_for(trainer, 1);
  ASSERT_TRUE(first.ready);
  ASSERT_EQ(first.outcome, CalibrationOutcome::kVisitorTables) << trainer.last_min_r2();
  FrameStep* step1 = trainer.take(first.slot, 1);
  ASSERT_NE(step1, nullptr);
  EXPECT_EQ(trainer.take(first.slot, 1), nullptr) << "taken once";
  EXPECT_EQ(trainer.slot_tables(first.slot).motions.size(), 2u);
  EXPECT_EQ(trainer.slot_tables(first.slot).motions[1].name, "left-punch");

  // A second session while the first's tables are in use: the other slot.
  ASSERT_TRUE(trainer.request_training(2));
  const CalibrationResult second = wait_for(trainer, 2);
  ASSERT_EQ(second.outcome, CalibrationOutcome::kVisitorTables);
  EXPECT_NE(second.slot, first.slot);
  EXPECT_EQ(trainer.take(second.slot, 1), nullptr) << "generation 1 cannot take generation 2's tables";
  FrameStep* step2 = trainer.take(second.slot, 2);
  ASSERT_NE(step2, nullptr);
  EXPECT_NE(step2, step1);
  trainer.release(first.slot);

  // Third: the slot given back is refilled; a stale result (generation 3, never taken)
  // is reclaimed by the fourth training even though the control side holds the other.
  ASSERT_TRUE(trainer.request_training(3));
  const CalibrationResult third = wait_for(trainer, 3);
  ASSERT_EQ(third.outcome, CalibrationOutcome::kVisitorTables);
  EXPECT_EQ(third.slot, first.slot);
  ASSERT_TRUE(trainer.request_training(4));
  const CalibrationResult fourth = wait_for(trainer, 4);
  ASSERT_EQ(fourth.outcome, CalibrationOutcome::kVisitorTables);
  EXPECT_EQ(fourth.slot, third.slot);
  EXPECT_EQ(trainer.take(third.slot, 3), nullptr) << "overwritten by generation 4";
  EXPECT_NE(trainer.take(fourth.slot, 4), nullptr);
  EXPECT_EQ(trainer.trainings(), 4u);

  trainer.request_stop();
  worker.join();
}

TEST(CalibrationTrainer, AVisitorWhoStandsStillFailsTrainingWithTheReason) {
  CalibrationTrainer trainer(test::kiosk_installation().tables, KioskOptions{}, FrameStepParams{});
  const Frame still = test::kiosk_visitor(0, 3).user.frame(0);
  for (std::size_t i = 0; i < trainer.session_motions(); ++i) {
    trainer.begin_recording(i);
    for (std::size_t f = 0; f < trainer.recording_capacity(i); ++f) trainer.record(i, f, still);
  }
  ASSERT_TRUE(trainer.request_training(1));
  ASSERT_TRUE(trainer.train_pending());
  const CalibrationResult r = trainer.poll(1);
  ASSERT_TRUE(r.ready);
  EXPECT_TRUE(is_fallback(r.outcome)) << describe(r.outcome);
  EXPECT_EQ(r.slot, -1);
  EXPECT_FALSE(trainer.last_problem().empty());
  std::printf("standing still: %s: %s\n", describe(r.outcome), trainer.last_problem().c_str());
  EXPECT_TRUE(trainer.recordings_free());
}

}  // namespace
}  // namespace kata
