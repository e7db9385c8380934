#include "engine/runtime/motion_course.hpp"

#include <algorithm>
#include <cmath>

namespace kata {

namespace {

// Weight of the newest frame in a smoothed progress: one frame's estimate carries the
// noise of every selected coordinate, and the lowest value of a noisy series sinks with
// every frame (the minimum of noise), so that noise alone would look like a rise.
constexpr double kProgressSmoothing = 0.5;

// A primitive whose smoothed progress passed this and then fell by kBeginRise below
// its peak is done: the estimate of a primitive only grows through it.
constexpr double kTurnBackPeak = 0.5;

}  // namespace

double progress_of(const PrimitiveTable& p, double y) noexcept {
  const double first = p.objective.front(), last = p.objective.back();
  return last > first ? (y - first) / (last - first) : 0.0 * y;
}

bool MotionCourse::Rise::update(double at, double memory_frames) noexcept {
  if (!std::isfinite(at)) return false;
  smoothed = seen ? kProgressSmoothing * at + (1.0 - kProgressSmoothing) * smoothed : at;
  if (!seen) lowest = smoothed;
  seen = true;
  const bool rose = smoothed - lowest >= kBeginRise;
  // The lowest forgets over the memory: a start rises through the primitive at about
  // its tempo, a drift of the estimate over a long rest slowly.
  lowest = std::min(smoothed, lowest + (smoothed - lowest) / memory_frames);
  return rose;
}

MotionCourse::MotionCourse(const Tables& tables, bool pattern_floor) noexcept
    : tables_(tables),
      pattern_floor_(pattern_floor),
      resync_frames_(static_cast<std::uint32_t>(std::max(1.0, std::round(kResyncSeconds * tables.rate_hz)))) {}

void MotionCourse::reset() noexcept {
  motion_ = kNoMotion;
  other_ = kNoMotion;
  other_frames_ = 0;
}

const PrimitiveTable& MotionCourse::primitive(int p) const noexcept {
  return tables_.motions[motion_].primitives[static_cast<std::size_t>(p)];
}

std::uint32_t MotionCourse::rest_first(int rest) const noexcept {
  return rest == 0 ? 0u : primitive(rest - 1).actor_end;
}

std::uint32_t MotionCourse::rest_hold(int rest) const noexcept {
  const std::uint32_t first = rest_first(rest);
  const std::uint32_t end = rest == count_ ? tables_.motions[motion_].actor_frames : primitive(rest).actor_start;
  if (end == first) return first > 0 ? first - 1 : 0u;  // empty: the frame before it
  return rest == 0 ? end - 1 : first;                   // before the first: its last; after a primitive: its first
}

double MotionCourse::memory_of(int p) const noexcept {
  return std::max(2.0, 0.5 * static_cast<double>(primitive(p).actor_end - primitive(p).actor_start));
}

void MotionCourse::enter_primitive(int p, double progress, double start) noexcept {
  stage_ = 2 * p + 1;
  // Counted from a start inside the primitive only: above its first frame's objective
  // (an estimate that lags is the pattern floor's to lift) and below the done mark (the
  // course never enters a primitive whose estimate is past it); anything else counts
  // from the table's start.
  start_ = std::isfinite(start) && start > 0.0 && start < kDoneProgress ? start : 0.0;
  smoothed_ = peak_ = std::isfinite(progress) ? relative(progress) : 0.0;
  pattern_led_ = false;
  other_frames_ = 0;
}

void MotionCourse::enter_pattern_led(int p) noexcept {
  enter_primitive(p, 0.0, 0.0);
  pattern_led_ = true;
}

void MotionCourse::enter_rest(int rest, std::uint32_t frame) noexcept {
  stage_ = 2 * rest;
  rest_last_ = rest_hold(rest);
  rest_frame_ = std::min(frame, rest_last_);
  next_rise_ = Rise{};
  again_rise_ = Rise{};
  skip_rise_ = Rise{};
  matched_rise_ = Rise{};
  other_frames_ = 0;
}

CoursePlace MotionCourse::step(std::uint16_t motion, std::uint16_t recognised, std::span<const double> progress,
                               double matched_progress, std::uint32_t last_shown) noexcept {
  if (motion != motion_) {
    motion_ = motion;
    count_ = static_cast<int>(tables_.motions[motion].primitives.size());
    // A new motion: the user is taken to stand before it. The recogniser's primitive
    // alone is no evidence of a place further on (at rest a primitive's start or end
    // looks like the user); the rules below move them on the evidence of a rise.
    enter_rest(0, 0);
  }
  const bool in_primitive = (stage_ % 2) == 1;
  const int current = stage_ / 2;  // the primitive, or the rest before it
  const auto at = [&](int p) { return progress[static_cast<std::size_t>(p)]; };

  // Placed again: the recogniser has named one other primitive for kResyncSeconds and
  // its estimate advanced through it meanwhile (by kBeginRise, and is inside its range):
  // the user is moving through it (a user who skipped part of the motion, or a course that lost them). A
  // name alone is not enough: at rest every primitive's start or end looks like the
  // user, and the recogniser may name any of them. Agreeing with the course: inside
  // primitive i, i or the one after it; in the rest before primitive i, i or the one
  // before the rest (a user standing after a primitive looks like its end).
  const int before_rest = (current + count_ - 1) % count_;
  const bool agrees = in_primitive ? recognised == current || (current + 1 < count_ && recognised == current + 1)
                                   : recognised == current % count_ || recognised == before_rest;
  const double named_at = progress[recognised];
  if (agrees || !std::isfinite(named_at)) {
    other_frames_ = 0;
  } else if (recognised == other_ && other_frames_ > 0) {
    ++other_frames_;
    other_lowest_ = std::min(other_lowest_, named_at);
  } else {
    other_ = recognised;
    other_frames_ = 1;
    other_lowest_ = named_at;
  }
  if (other_frames_ >= resync_frames_ && named_at - other_lowest_ >= kBeginRise && named_at > kBeginRise &&
      named_at < kDoneProgress) {
    // Only into the primitive: a placement into a rest would move the actor's rest
    // frame without evidence of where the user stands.
    enter_primitive(recognised, named_at, 0.0);
    return advance();
  }

  if (in_primitive) {
    // Done by the frames before this one: the frame that completes a primitive still
    // shows it (the move detector counts the frames at its end, move_detector.hpp).
    // Turned back: past the middle, the progress fell well below its peak; the user is
    // past the primitive's end, or gave it up, and goes on.
    const bool turned_back = peak_ >= kTurnBackPeak && smoothed_ <= peak_ - kBeginRise;
    const int after = current + 1;
    const PrimitiveTable& p = primitive(current);
    const std::uint32_t shown =
        last_shown != kNoFrame ? std::clamp(last_shown, p.actor_start, p.actor_end - 1) : p.actor_end - 1;
    // How far the actor shown is through the primitive: the pattern floor may have
    // lifted it beyond what the estimate says.
    const std::uint32_t span = p.actor_end - 1 - p.actor_start;
    const double shown_place =
        last_shown != kNoFrame && span > 0 ? static_cast<double>(shown - p.actor_start) / span : 0.0;
    if (after < count_ && recognised == after && at(after) >= kDoneProgress && pattern_floor_ &&
        std::max(smoothed_, shown_place) >= kTurnBackPeak) {
      // Straight on, but the next one's regression says the user is already past its
      // end where they are at its start: it does not carry to this user (bk's throws on
      // tables of bd and dg). The recogniser, which named it, leads it instead.
      enter_pattern_led(after);
    } else if (after < count_ && recognised == after && !(at(after) >= kDoneProgress)) {
      // Straight on from the primitive before, which went past its middle: the user is
      // at this one's start now, wherever its regression puts them (a kick lower than
      // training's has its way back's estimate part way down at the top), and its
      // progress counts from here. A name that comes earlier is no such evidence.
      enter_primitive(after, at(after), smoothed_ >= kTurnBackPeak ? at(after) : 0.0);
    } else if (smoothed_ >= kDoneProgress) {
      // Done: the actor plays on from the frame shown last into the rest after it.
      enter_rest(current + 1, shown + 1);
    } else if (turned_back) {
      // Turned back: the actor stops where the user turned, until the next begins.
      enter_rest(current + 1, shown);
      rest_last_ = shown;
    } else if (pattern_led_) {
      // The matched pattern frame's place is the progress, while the recogniser names
      // this primitive (its match in another primitive says nothing of this one).
      if (recognised == current && std::isfinite(matched_progress)) {
        smoothed_ = kProgressSmoothing * matched_progress + (1.0 - kProgressSmoothing) * smoothed_;
        peak_ = std::max(peak_, smoothed_);
      }
    } else if (std::isfinite(at(current))) {
      smoothed_ = kProgressSmoothing * relative(at(current)) + (1.0 - kProgressSmoothing) * smoothed_;
      peak_ = std::max(peak_, smoothed_);
    }
    return advance();
  }

  // A rest: the next primitive begins, or the one before the rest again (a repetition
  // of it without the rest of the motion), when its estimate rises out of its start.
  // The repetition needs the recogniser's word; the next one takes it, or an estimate
  // inside its range (a recogniser naming the wrong primitive at rest must not hold
  // the user there), between primitives only while it names one of the two around the
  // rest (below).
  const int next = current % count_;
  const bool next_rose = next_rise_.update(at(next), memory_of(next));
  const bool again_rose = current > 0 && again_rise_.update(at(current - 1), memory_of(current - 1));
  // The recogniser's own evidence, independent of the regression: the frame of the
  // named primitive's reference pattern that the user's pose matches moves on.
  const bool matched_rose = recognised == next && matched_rise_.update(matched_progress, memory_of(next));
  if (recognised != next) matched_rise_ = Rise{};
  // The one after the next, skipped to on the same rise with the recogniser's word (a
  // user whose estimate of the next one does not rise, or who leaves it out).
  const int skip = (next + 1) % count_;
  const bool skip_rose = current == 0 && count_ > 2 && skip_rise_.update(at(skip), memory_of(skip));
  // Between primitives, what is left of the one before moves on only on the
  // recogniser's evidence: at its matched pattern's pace while it names that one, at
  // the actor's own tempo while it names the next (the user is where the two meet).
  // A name of any other primitive says nothing of where the user is (a user standing
  // still resembles the start or end of more than one): the actor waits, and a rise of
  // the next one's estimate does not take the user in without its name then.
  const bool between = current > 0 && current < count_;
  if (between && recognised == current - 1) pace_by_pattern(matched_progress, last_shown);
  const bool wait = between && recognised != next && recognised != current - 1;
  // Straight on through an empty rest: the primitive before ends where this one begins,
  // so a user who finished it is at this one's start, and the recogniser's word is the
  // evidence "straight on" takes inside a primitive (the order in which the name and the
  // done judgement come is the frames' accident). Entered the same way: counted from
  // where its estimate stands, or led by the pattern when that is past its done mark.
  // The match must have left the primitive's first reference frame: a user still at the
  // end of the one before looks like that frame (the two primitives meet there).
  const bool empty_rest = between && primitive(current - 1).actor_end == primitive(current).actor_start;
  if (empty_rest && recognised == next && matched_progress > 0.0 && std::isfinite(at(next))) {
    if (!(at(next) >= kDoneProgress)) {
      enter_primitive(next, at(next), at(next));
      return advance();
    }
    if (pattern_floor_) {
      enter_pattern_led(next);
      return advance();
    }
  }
  if (again_rose && recognised == current - 1 && recognised != next) {
    enter_primitive(current - 1, at(current - 1), 0.0);
  } else if ((next_rose && (recognised == next || (!wait && at(next) >= 0.0 && at(next) < kDoneProgress))) ||
             matched_rose) {
    // A rise past the middle while the recogniser's match is still at the primitive's
    // first reference frame: regression and recogniser disagree by more than half the
    // primitive, and the user's pose is that of its start (a stance the regression was
    // not trained on: bk's kick in take 012, its estimate 0.86 of the way at the take's
    // fourth frame). As straight on from the primitive before, its progress counts from
    // where its estimate stands. A smaller lead is believed: a recogniser that lags a
    // fast start matches the start for a while too.
    const bool looks_like_start = recognised == next && !(matched_progress > 0.0) && at(next) >= kTurnBackPeak;
    enter_primitive(next, at(next), looks_like_start ? at(next) : 0.0);
  } else if (skip_rose && recognised == skip && at(skip) >= 0.0 && at(skip) < kDoneProgress) {
    enter_primitive(skip, at(skip), 0.0);
  }
  return advance(!wait);
}

void MotionCourse::pace_by_pattern(double matched_progress, std::uint32_t last_shown) noexcept {
  if (!std::isfinite(matched_progress)) return;
  const PrimitiveTable& before = primitive(stage_ / 2 - 1);
  if (rest_frame_ >= before.actor_end) return;  // past it: the rest's own frames
  // The matched progress is the pattern's actor frame over the primitive's span (the
  // frame step's `matched`): rounding gives that frame back, where a ceiling could add
  // one for the last bit of a division.
  const auto ceiling = static_cast<std::uint32_t>(std::lround(
      before.actor_start + std::clamp(matched_progress, 0.0, 1.0) * (before.actor_end - 1 - before.actor_start)));
  if (rest_frame_ <= ceiling) return;
  // Never back below the frame shown: the actor waits for the user, it does not rewind.
  rest_frame_ = std::max(ceiling, last_shown != kNoFrame ? std::min(last_shown, rest_frame_) : 0u);
}

CoursePlace MotionCourse::advance(bool play_on) noexcept {
  CoursePlace out;
  out.in_primitive = (stage_ % 2) == 1;
  if (out.in_primitive) {
    out.primitive = static_cast<std::uint16_t>(stage_ / 2);
    out.start_progress = start_;
    out.pattern_led = pattern_led_;
    return out;
  }
  out.primitive = static_cast<std::uint16_t>((stage_ / 2) % count_);
  out.rest_frame = rest_frame_;
  if (play_on) rest_frame_ = std::min(rest_frame_ + 1, std::max(rest_frame_, rest_last_));
  return out;
}

}  // namespace kata
