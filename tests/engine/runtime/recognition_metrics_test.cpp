#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <vector>

#include "engine/runtime/recognition_metrics.hpp"

namespace kata {
namespace {

// One marker: at rest (x = 0) for the first and last 3 frames of each 10-frame
// recording, moving (x = 500) in between.
std::vector<std::vector<double>> rest_move_rest(std::size_t recordings) {
  std::vector<std::vector<double>> c;
  for (std::size_t r = 0; r < recordings; ++r) {
    for (std::size_t f = 0; f < 10; ++f) c.push_back({f >= 3 && f < 7 ? 500.0 : 0.0, 0.0, 0.0});
  }
  return c;
}

TEST(RecognitionTruth, WindowsSpanTheRestAroundEachSwitch) {
  const std::vector<int> motion = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  const RecognitionTruth t = recognition_truth(motion, rest_move_rest(2));
  ASSERT_EQ(t.switches.size(), 1u);
  EXPECT_EQ(t.switches[0].ambiguous_from, 7u);  // the old recording's final rest
  EXPECT_EQ(t.switches[0].frame, 10u);
  EXPECT_EQ(t.switches[0].onset, 13u);  // the new one starts to move
}

TEST(RecognitionScore, DelayAccuracyAndSpuriousSwitches) {
  const std::vector<int> motion = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1,
                                   1, 1, 1, 1, 1, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2};
  const RecognitionTruth t = recognition_truth(motion, rest_move_rest(3));
  ASSERT_EQ(t.switches.size(), 2u);
  // Switch 1 (onset 13): shown at 15, delay 2. Switch 2 (onset 23): shown during the
  // ambiguous rest already, delay 0. One flicker to motion 2 at frame 4 (two spurious
  // changes: there and back); the change 0 -> 1 at 15 and 1 -> 2 at 19 are expected.
  const std::vector<int> recognised = {-1, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                                       1,  1, 1, 1, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2};
  const RecognitionScore s = score_recognition(t, recognised);
  EXPECT_EQ(s.switches, 2u);
  EXPECT_EQ(s.delays, (std::vector<std::size_t>{2, 0}));
  EXPECT_EQ(s.median_delay_frames, 1.0);
  EXPECT_EQ(s.max_delay_frames, 2.0);
  EXPECT_EQ(s.spurious_switches, 2u);
  EXPECT_EQ(s.missed_switches, 0u);
  // Scored: 30 frames minus the windows [7, 13) and [17, 23) = 18; wrong: 0 (no
  // decision), 4, 13, 14.
  EXPECT_EQ(s.scored_frames, 18u);
  EXPECT_NEAR(s.accuracy, 14.0 / 18.0, 1e-12);
}

TEST(RecognitionScore, AMissedSwitchCountsToTheNextOne) {
  const std::vector<int> motion = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  const RecognitionTruth t = recognition_truth(motion, rest_move_rest(2));
  const RecognitionScore s = score_recognition(t, std::vector<int>(20, 0));
  EXPECT_EQ(s.missed_switches, 1u);
  EXPECT_EQ(s.delays, (std::vector<std::size_t>{7}));  // onset 13 to the end, 20
  EXPECT_EQ(s.spurious_switches, 0u);
}

TEST(RecognitionScore, MismatchedLengthsAreRefused) {
  EXPECT_THROW(recognition_truth(std::vector<int>{0, 1}, rest_move_rest(1)), std::invalid_argument);
  EXPECT_THROW(recognition_truth(std::vector<int>(10, -2), rest_move_rest(1)), std::invalid_argument);
  const RecognitionTruth t = recognition_truth(std::vector<int>(10, 0), rest_move_rest(1));
  EXPECT_THROW(score_recognition(t, std::vector<int>(9, 0)), std::invalid_argument);
}

}  // namespace
}  // namespace kata
