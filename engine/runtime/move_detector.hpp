#pragma once
// Move events for games (docs/protocol.md, "Move events"): from the frame step's output
// frame by frame, when the user completed a primitive of the recognised motion, and
// when they completed a whole motion (all its primitives in order).
//
// A primitive's progress is its objective estimate y^ on the actor's scale of that
// primitive: progress = (y^ - y_start) / (y_end - y_start), y_start and y_end the
// objective at the primitive's first and last actor frame (0 at its start, 1 at its
// end). A move of primitive (m, p):
//  - starts (is armed) at the last frame, while (m, p) is the recognised primitive, whose
//    progress is at most start_fraction: the user left the primitive's start region
//    there; every further frame in the start region starts it again. The frame at which
//    the frame step leaves the rest before (m, p) for (m, p) itself (kPoseRest on the
//    frame before, not on this one: the course saw its estimate rise out of its start,
//    engine/runtime/motion_course.hpp) starts it too when it is not under way,
//    wherever its progress is;
//  - completes at the end_frames-th consecutive later frame with an estimate, with
//    (m, p) still recognised throughout, whose progress is at least end_fraction (one
//    frame's estimate carries the noise of every selected coordinate: a single
//    outlier must not complete a move): one event (m, p), and the move is spent until
//    the progress comes back into the start region (a repetition) or another
//    primitive is recognised (then that primitive's move must start in its own start
//    region).
// A change of the recognised primitive abandons the move under way. Frames without
// input (kPoseNoInput) change nothing; frames where the recogniser has not decided
// (flags 0) only feed the speed history; frames where the primitive is recognised but no estimate exists
// (kPoseDegraded alone) neither start nor complete a move but count for its quality.
// A whole motion completes with the event of its last primitive when the events of
// its primitives 0, 1, ..., P-1 came in this order, none of another motion or out of
// order between them, each starting at most max_motion_gap_s after the previous one
// ended: one more event (m, kWholeMotion), queued after that primitive's event.
//
// Event fields: start/end capture time = the capture times of the start and end frames
// above (a whole motion: its first primitive's start, its last one's end).
// peak_speed_mm_s = the largest speed, over the move's frames, of a marker that the
// primitive's regression reads (the user markers of its selected variables), in the
// user's own scale and the source's axes (world, not root-relative): the distance the
// marker moved over the last speed_span_s (backward difference to the newest earlier
// frame at least that old, by capture time, within 1 ms), over that time. A whole motion: the
// largest of its primitives'. quality = fit x match, in [0, 1]:
//   fit   = mean over the move's frames with an estimate of clamp(R^2, 0, 1), R^2 of
//           the subset regression used (SubsetRegression::r2: 1 - (residual sd / sd of
//           y)^2 on the training pairs: how well the visible variables explain y);
//   match = h / (h + d), d = the mean over the move's frames of the recognition
//           distance (PoseOutput::recognition_distance_mm), h = quality_half_distance_mm
//           (match 0.5 when the user's poses are h from the reference pattern on average);
// a whole motion: the same over all the frames of its primitives' moves.
//
// Fixed capacity: everything is sized by the tables' compile-time capacities
// (kMaxMarkers, ...) at construction; observe, next_event, reset and rebind never
// allocate, throw, lock or make a system call. One thread (the control thread).
#include <array>
#include <bitset>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "engine/core/frame.hpp"
#include "engine/runtime/move_event.hpp"
#include "engine/runtime/pose_output.hpp"
#include "engine/tables/tables.hpp"

namespace kata {

struct MoveDetectorParams {
  float start_fraction = 0.3f;              // progress at or below which a move starts, in [0, end_fraction)
  float end_fraction = 0.75f;               // progress at or above which it completes, (start_fraction, 1]
  int end_frames = 2;                       // ... on this many consecutive frames with an estimate, 1..30
  float quality_half_distance_mm = 100.0f;  // h above, mm, > 0
  double speed_span_s = 0.1;                // speed difference span, s, in (0, 1]
  double max_motion_gap_s = 1.5;            // whole motion: longest pause between primitives, s, >= 0
};

class MoveDetector {
 public:
  // Events queued and not yet taken beyond this many are dropped (counted): at most two
  // are queued per frame (a primitive, then its motion), one is taken per period.
  static constexpr std::size_t kQueueCapacity = 8;
  // Frames of marker positions kept for the speed difference.
  static constexpr std::size_t kSpeedHistory = 32;

  // tables must have passed validate_tables and outlive the detector (or the next
  // rebind). Throws std::invalid_argument, naming the parameter, for parameters out of
  // range. Allocates (load time only).
  explicit MoveDetector(const Tables& tables, const MoveDetectorParams& params = {});
  ~MoveDetector();
  MoveDetector(const MoveDetector&) = delete;
  MoveDetector& operator=(const MoveDetector&) = delete;

  // One frame step's output and the frame it was computed from (frame.marker_count the
  // tables' user markers, as the frame step requires).
  void observe(const PoseOutput& pose, const Frame& frame) noexcept;
  // The oldest queued event, if any (then true and `out` set).
  bool next_event(MoveEvent& out) noexcept;
  // A new user: forgets the move and motion under way, the speed history and queued events.
  void reset() noexcept;
  // Other tables (a visitor's, swapped in at a frame boundary), then reset(). Same
  // requirements as the constructor's; nothing is allocated (capacities are fixed).
  void rebind(const Tables& tables) noexcept;

  std::uint64_t events_detected() const noexcept { return detected_; }
  std::uint64_t events_dropped() const noexcept { return dropped_; }
  const MoveDetectorParams& params() const noexcept { return params_; }

 private:
  // What a move (or a motion) gathers over its frames.
  struct Sums {
    double distance_sum = 0.0;
    std::uint32_t distance_frames = 0;
    double fit_sum = 0.0;
    std::uint32_t fit_frames = 0;
    float peak_speed_mm_s = 0.0f;
    void add(const Sums& other) noexcept;
    float quality(float half_distance_mm) const noexcept;
  };
  struct Sample {
    std::int64_t capture_time_ns = 0;
    std::bitset<kMaxMarkers> valid{};
    std::array<Vec3f, kMaxMarkers> position_mm{};
  };
  struct History {
    std::array<Sample, kSpeedHistory> samples{};
    std::size_t count = 0;
    std::size_t newest = 0;  // index of the newest sample when count > 0
  };

  float speed_of_variables(const PrimitiveTable& primitive, const Frame& frame) const noexcept;
  void remember(const Frame& frame) noexcept;
  void complete(std::int64_t end_ns) noexcept;
  // The event of the motion_ under way: one primitive of it, or kWholeMotion.
  MoveEvent event_of(std::uint16_t primitive, std::int64_t start_ns, std::int64_t end_ns,
                     const Sums& sums) const noexcept;
  void push(const MoveEvent& event) noexcept;

  const Tables* tables_;
  MoveDetectorParams params_;
  std::int64_t speed_span_ns_ = 0;
  std::int64_t max_gap_ns_ = 0;
  std::unique_ptr<History> history_;

  // The move under way: the recognised primitive and, once armed, its sums.
  std::uint16_t motion_ = kNoMotion;
  std::uint16_t primitive_ = kNoMotion;
  bool armed_ = false;
  bool resting_ = false;   // the last frame with a primitive showed a rest (kPoseRest)
  int frames_at_end_ = 0;  // consecutive frames with an estimate at or beyond end_fraction
  std::int64_t start_ns_ = 0;
  Sums move_;

  // The motion under way: its primitives completed so far, in order.
  std::uint16_t chain_motion_ = kNoMotion;
  std::uint16_t chain_next_ = 0;  // the primitive whose event extends the chain
  std::int64_t chain_start_ns_ = 0;
  std::int64_t chain_last_end_ns_ = 0;
  Sums chain_;

  std::array<MoveEvent, kQueueCapacity> queue_{};
  std::size_t queue_head_ = 0;
  std::size_t queue_size_ = 0;
  std::uint64_t detected_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace kata
