#pragma once
// The real-data switching sequence that the recognition and move-event tests share: CMU
// subject 135's front kick (135_04), oi-zuki (135_09) and yoko-geri (135_11), one
// person. Tables are trained on the first part of each clip (that part is both the
// "actor" and the user take: the reference patterns are the user's own, method 8); the
// rest of the clips is played in 8 pieces, alternating between the motions (7
// switches). One definition, so that both tests play the same frames.
#include <cstddef>
#include <string>
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/method/training.hpp"
#include "engine/tables/tables.hpp"
#include "tests/support/mocap_data.hpp"

namespace kata::test {

inline constexpr int kKarateMotions = 3;
inline constexpr const char* kKarateTrials[kKarateMotions] = {"04", "09", "11"};
inline constexpr const char* kKarateNames[kKarateMotions] = {"front_kick", "oi_zuki", "yoko_geri"};
// The plan the tables are trained from (frames [0, 120), [0, 150), [0, 190) of each
// clip at 30 Hz), through kata train's own code.
std::string karate_plan_path();

// Rest: the fastest marker moves at most this fast (one-frame difference at 30 Hz).
// Within a kick or a punch it passes 1000 mm/s (up to 10 m/s at the kicking foot);
// 135_04 stands at 30-150 mm/s for the 1.5 s before its cut-off repetition, 135_11 at
// 60-140 mm/s for 0.4 s.
inline constexpr double kRestSpeedMmPerS = 200.0;

struct KaratePiece {
  int motion;               // index into the tables and the clips
  std::size_t first, last;  // frames [first, last) of the motion's clip at 30 Hz
};

// How a piece that runs to its clip's end ends.
enum class ClipEnd {
  // At the clip's last rest: 135_04 and 135_11 end 0.7 s and 0.9 s into one more
  // repetition that the recording cuts off (a step-in that could begin a stepping
  // front kick or a side kick, and a side kick's first half). Played, such a fragment
  // is a movement of neither the tables nor, yet, the clip's motion.
  kLastRest,
  // At the clip's last frame, the cut-off repetition included.
  kLastFrame,
};

// The first frame of the clip's trailing run of frames in motion (fastest marker
// faster than kRestSpeedMmPerS since the frame before), i.e. one past its last frame
// at rest; frame_count() when the clip ends at rest.
std::size_t end_of_last_rest(const Recording& clip);

class KarateSequence {
 public:
  // Loads the clips (at 30 Hz, from mocap_dir()) and trains the tables. Fails the
  // calling test when a file is missing; throws when one cannot be read.
  KarateSequence();

  const std::vector<Recording>& clips() const { return clips_; }
  const Tables& tables() const { return tables_; }
  // The plan's training settings (its segmentation, for one).
  const TrainingParams& training_params() const { return params_; }
  // The 8 pieces, those that run to their clip's end ending as `end` says.
  std::vector<KaratePiece> pieces(ClipEnd end) const;

 private:
  std::vector<Recording> clips_;
  Tables tables_;
  TrainingParams params_;
};

}  // namespace kata::test
