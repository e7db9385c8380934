#pragma once
// Offline scores of a recogniser on a sequence whose true motion is known per frame
// (recordings of different motions played one after another). Allocates; not for the
// frame path.
//
// The delay at a switch. A switch between two motions that both begin and end at rest
// is ambiguous: the last frames of the old recording and the first ones of the new are
// the same rest pose, which either motion explains. So every switch gets a window:
//   ambiguous_from  the first frame of the old motion's final rest (its pose stays
//                   within the rest threshold of the old recording's last frame)
//   frame           the first frame of the new recording (where the truth changes)
//   onset           the first frame of the new recording at which some marker has
//                   left the new recording's first pose by more than the rest threshold:
//                   the new motion's first primitive has started to move.
// Delay = (first frame >= onset at which the recognised motion is the new one) - onset;
// 0 when the recogniser already shows the new motion at the onset. Frames inside
// [ambiguous_from, onset) are left out of the accuracy, and changes of the recognised
// motion there between the old and the new motion are not spurious.
#include <cstddef>
#include <span>
#include <vector>

namespace kata {

struct SwitchWindow {
  std::size_t ambiguous_from = 0;  // <= frame
  std::size_t frame = 0;           // first frame of the new motion
  std::size_t onset = 0;           // >= frame; the first moving frame of the new motion
};

struct RecognitionTruth {
  std::vector<int> motion;             // per frame, the true motion (>= 0)
  std::vector<SwitchWindow> switches;  // in frame order, one per change of motion
};

// Truth for a sequence: true_motion per frame and the user's root-relative coordinates
// per frame (coordinates[frame][3 m + axis], mm, NaN = invalid; noise-free, as
// recorded). A marker "has left" a pose when its 3-D distance from it exceeds
// rest_threshold_mm. Throws std::invalid_argument when the two lengths differ or a
// motion is negative.
RecognitionTruth recognition_truth(std::span<const int> true_motion,
                                   const std::vector<std::vector<double>>& coordinates,
                                   double rest_threshold_mm = 80.0);

struct RecognitionScore {
  std::size_t frames = 0;
  std::size_t scored_frames = 0;  // frames outside the ambiguous windows
  double accuracy = 0.0;          // fraction of scored frames recognised as the true motion
  std::size_t switches = 0;
  std::vector<std::size_t> delays;  // frames, one per switch (a missed switch: to the next one)
  double median_delay_frames = 0.0;
  double max_delay_frames = 0.0;
  std::size_t missed_switches = 0;  // the new motion never recognised before the next switch
  // Changes of the recognised motion other than the one expected per switch (the first
  // change to the new motion at or after ambiguous_from).
  std::size_t spurious_switches = 0;
};

// recognised[frame]: the recognised motion, or -1 where the recogniser has no decision.
// Throws std::invalid_argument when the length differs from truth.motion.
RecognitionScore score_recognition(const RecognitionTruth& truth, std::span<const int> recognised);

}  // namespace kata
