#pragma once
// The course of a motion (docs/method.md, "Rests and the course of a motion"): where
// the user is in the recognised motion, so that the actor is shown on the right side
// of a move. The actor's recording is its rests and its moving primitives in order
// (before, between and after them), and a user imitating it goes through them in that
// order; rests before and after a move look alike, so only the order can say which
// side the user is on.
//
// Stages of a motion of n primitives: 2i is the rest before primitive i (2n: the rest
// after the last), 2i + 1 primitive i itself. Per frame the course is given the
// recognised motion and primitive, every primitive's progress at this frame
// (progress_of: 0 at the primitive's first actor frame's objective, 1 at its last) and
// the place of the actor frame paired with the recognised primitive's matched reference
// frame (PrimitiveTable::reference_actor_frames), as a progress, and decides:
//  - a new recognised motion: the user stands before its first primitive (the
//    recogniser's primitive alone is no evidence of a place further on: at rest a
//    primitive's start or end looks like the user); the rules below move them on;
//  - inside primitive i: done once its smoothed progress reached kDoneProgress (judged
//    on the frames before: the frame that completes it still shows it), or once, having
//    passed the middle, it fell by kBeginRise below its peak (the user passed its end or
//    gave it up; the estimate of a primitive only grows through it); then the rest
//    after it. Left early for the next primitive (not for a repetition) when the
//    recogniser names that one. When the one it leaves went past its middle
//    (kTurnBackPeak), the user is at the next one's start then, so that one's progress
//    counts from where its estimate stood when that was above its start
//    (CoursePlace::start_progress: progress q is shown as (q - start) / (1 - start), its
//    end where the regression puts it; an estimate at or below the start is used as it
//    is, and the pattern floor lifts one that lags). When the next one's estimate is
//    already past its done mark there, its regression does not carry to this user (at
//    a primitive's start its estimate belongs near the start), and with the pattern
//    floor on the recogniser's pattern leads it instead (CoursePlace::pattern_led): the
//    actor is shown from its start, the floor moves it on, and its progress is the
//    matched pattern frame's while the recogniser names it. "Past its middle" counts
//    the frame shown too, which the floor may have lifted beyond the estimate;
//  - in the rest before primitive j (after the last: the first again): j begins when
//    its smoothed progress has risen by kBeginRise above its lowest since the rest
//    began (forgetting over half j's duration) and the recogniser names j or the
//    progress lies inside j's range (an estimate far outside its primitive is
//    extrapolation, not evidence; between primitives, only while the recogniser names
//    one of the two around the rest: below); or when the recogniser names j and the
//    reference frame it matches moved on by kBeginRise of the pattern. The primitive
//    before the rest begins again (a repetition) on the same rise with the recogniser's
//    word, and from the rest before the motion the second primitive may begin so too (a
//    user whose first primitive's estimate does not rise, or whom the recogniser sees
//    late). A rise that puts j past its middle (kTurnBackPeak) while the recogniser
//    names j with its match still at j's first reference frame counts from where j's
//    estimate stands (CoursePlace::start_progress): the user's pose is that of j's
//    start, wherever a regression that does not carry to them puts it.
//    An empty rest (the primitive before ends where j begins) is left straight on, as
//    from inside the primitive before: on the recogniser naming j with its matched
//    frame past j's first, counted from where j's estimate stands, or led by the
//    pattern when that is past its done mark;
//  - placed, inside a primitive, when the recogniser has named it, unexpected, for
//    kResyncSeconds and its estimate rose by kBeginRise meanwhile into its range (a user
//    who arrived in the middle of the motion, or skipped part of it);
//  - in a rest the actor plays on at its own tempo, one actor frame per step, from the
//    frame shown last, and holds where the rest says: the rest before the first
//    primitive plays through to its last frame (the actor stands waiting as the user
//    does); a rest after a primitive holds its first frame (an empty rest: the
//    primitive's last frame; after a turn back: the frame where the user turned).
//    Between primitives, what is left of the primitive before is played no faster than
//    the user goes: while the recogniser names that primitive, the actor goes no
//    further than its matched pattern frame (a primitive done by an estimate that ran
//    ahead of the user), and while it names any primitive but that one or the next the
//    actor waits (a name that says nothing of where the user is), nor does a rise of
//    the next one's estimate begin it without its name. Not after the last primitive:
//    a user standing there looks like its end for as long as they stand, and the actor
//    would never reach its rest.
// The thresholds are fractions of each primitive's own objective range or duration, so
// they hold for any body size, range of motion or tempo; only kResyncSeconds is a time
// (how long a name must persist before it counts).
//
// Fixed size; step and reset never allocate, throw, lock or make a system call.
#include <cstdint>
#include <span>

#include "engine/runtime/pose_output.hpp"
#include "engine/tables/tables.hpp"

namespace kata {

inline constexpr double kBeginRise = 0.15;
inline constexpr double kDoneProgress = 0.9;
inline constexpr double kResyncSeconds = 0.5;

// Progress through primitive p at estimate y (mm): 0 at its first actor frame's
// objective, 1 at its last one's (the move detector's measure). NaN for a NaN y.
double progress_of(const PrimitiveTable& p, double y) noexcept;

struct CoursePlace {
  bool in_primitive = false;
  // In a primitive: that primitive. In a rest: the primitive that comes next (after
  // the last: the first), whose start the user waits at; the output reports it, and
  // the move detector follows its estimate there.
  std::uint16_t primitive = 0;
  std::uint32_t rest_frame = 0;  // in a rest: the actor frame to show
  // In a primitive: the progress its estimate had when the user began it, from which
  // its progress counts (relative_progress), in (0, kDoneProgress); 0 unless it was
  // entered straight from the primitive before, past that one's middle, with its
  // estimate above its start, or from a rest on an estimate past its middle while the
  // recogniser matched its first reference frame.
  double start_progress = 0.0;
  // In a primitive: its estimate is not believed (entered with it past the done mark):
  // the frame is retrieved at its start, and the pattern floor moves it on.
  bool pattern_led = false;
};

// Progress q counted from `start` (CoursePlace::start_progress): 0 there, 1 at the
// primitive's end as before. start < 1.
inline double relative_progress(double q, double start) noexcept { return (q - start) / (1.0 - start); }

class MotionCourse {
 public:
  // tables must have passed validate_tables and outlive the course. pattern_floor: the
  // frame step lifts the frame shown to the recogniser's matched pattern
  // (FrameStepParams::pattern_floor), without which a primitive cannot be pattern led.
  MotionCourse(const Tables& tables, bool pattern_floor) noexcept;

  void reset() noexcept;

  // One frame: the recognised motion and primitive, progress[p] of every primitive p of
  // that motion (NaN where it has no estimate), and the actor frame shown at the
  // previous frame when it was of this motion (else kNoFrame).
  static constexpr std::uint32_t kNoFrame = 0xFFFFFFFFu;
  CoursePlace step(std::uint16_t motion, std::uint16_t recognised, std::span<const double> progress,
                   double matched_progress, std::uint32_t last_shown) noexcept;

  int stage() const noexcept { return stage_; }

 private:
  // A primitive's progress in a rest, smoothed, and its lowest since the rest began
  // (forgetting over memory_frames): update() says whether it rose by kBeginRise.
  struct Rise {
    double smoothed = 0.0;
    double lowest = 0.0;
    bool seen = false;
    bool update(double progress, double memory_frames) noexcept;
  };

  // This frame's place; in a rest, the actor frame moves on for the next unless told
  // to wait.
  CoursePlace advance(bool play_on = true) noexcept;
  // In a rest between primitives, while the recogniser names the primitive before it:
  // the actor frame shown is no later than that primitive's matched pattern frame.
  void pace_by_pattern(double matched_progress, std::uint32_t last_shown) noexcept;
  // start: the progress at which the user is at the primitive's start (0: the table's).
  void enter_primitive(int primitive, double progress, double start) noexcept;
  // Its estimate is not believed: shown from its start, the matched pattern its progress.
  void enter_pattern_led(int primitive) noexcept;
  double relative(double progress) const noexcept { return relative_progress(progress, start_); }
  void enter_rest(int rest, std::uint32_t frame) noexcept;
  const PrimitiveTable& primitive(int p) const noexcept;
  std::uint32_t rest_first(int rest) const noexcept;
  std::uint32_t rest_hold(int rest) const noexcept;
  // How long a rise may take: half the primitive's own duration, frames.
  double memory_of(int p) const noexcept;

  const Tables& tables_;
  bool pattern_floor_ = true;
  std::uint32_t resync_frames_ = 1;
  std::uint16_t motion_ = kNoMotion;
  int count_ = 0;  // primitives of motion_
  int stage_ = 0;
  std::uint32_t rest_frame_ = 0;  // in a rest: the actor frame shown
  std::uint32_t rest_last_ = 0;   // ... and the one it plays on to and holds
  // In a primitive: its progress, smoothed, and the highest that reached.
  double smoothed_ = 0.0;
  double peak_ = 0.0;
  double start_ = 0.0;        // CoursePlace::start_progress
  bool pattern_led_ = false;  // CoursePlace::pattern_led
  // In a rest: the next primitive rising, and the one before the rest rising again.
  Rise next_rise_;
  Rise again_rise_;
  Rise skip_rise_;     // the one after the next
  Rise matched_rise_;  // the actor frame paired with the matched reference frame, as a progress
  // The recogniser naming a primitive that the course does not expect.
  std::uint16_t other_ = kNoMotion;
  std::uint32_t other_frames_ = 0;
  double other_lowest_ = 0.0;  // its lowest progress while named
};

}  // namespace kata
