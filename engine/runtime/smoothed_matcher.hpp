#pragma once
// kata's recogniser (kSmoothed): the instant matcher's speed without its noise-driven
// flicker. It keeps what makes One Pass DP robust and drops what makes it slow:
//  - Kept: the path grammar. A path runs monotonically through one reference pattern
//    (j' in [j-2, j], local time warping) and enters a pattern only at its start, from
//    the end of a pattern. A noisy frame that happens to lie near the middle of another
//    motion's pattern cannot pull the decision there: that pattern's paths carry the
//    history of frames that did not match it.
//  - Dropped: the trace-back lag. The decision is the primitive of the best path
//    ending at the current frame, so a switch that the distances show is recognised at
//    once. And the cost of a path is not the sum of its distances since the start but
//    an exponentially forgotten mean,
//      E(i, j, n) = (1 - a) d(i, j, n) + a min over the predecessors of E(i-1, ., .),
//    so that a long history does not have to be outweighed before a switch shows
//    (memory about 1 / (1 - a) frames; a = 0.95: about 20 frames, 0.67 s at 30 Hz).
//    Noise independent from frame to frame averages out over that memory; a real switch
//    moves the distances by hundreds of millimetres and wins within a frame.
//  - Optional hysteresis: the recognised motion changes only when another motion's
//    best cost undercuts the current one's by switch_margin_mm (default 0).
//  - The primitive within the recognised motion: by pose *and velocity*. The primitives
//    of one motion can pass through the same poses in opposite order (a front kick's
//    leg out and leg back), and a user's poses differ from take to take by more than
//    the two directions do (HDM05 bk: 250-600 mm RMS from every reference frame during
//    the kick), so by pose alone the leg coming back is shown as the leg going out. A
//    second set of paths (the same grammar and memory) runs on
//      d_pv(i, j) = sqrt(d(i, j)^2 + d_v(i, j)^2),
//    d_v the RMS distance between the live velocity and the reference pattern's, each
//    a backward difference over kVelocityBaselineS and multiplied by the horizon h (the
//    pose difference the velocity difference would make in h seconds). The motion stays
//    decided on pose alone: velocity differences between motions are large and noisy
//    (with it in the motion decision the CMU 135 sequence with its cut-off last
//    repetitions went from 1 to 18 spurious switches without noise), whereas between
//    the primitives of one motion they are what tells the primitives apart. Horizon 0:
//    the primitive of the best pose path.
#include <cstdint>
#include <vector>

#include "engine/runtime/recogniser.hpp"
#include "engine/runtime/reference_distances.hpp"

namespace kata {

class SmoothedMatcher final : public Recogniser {
 public:
  // The live velocity is the change over this many seconds (at least one frame), per
  // second of baseline, in the pattern as live: over 0.1 s a velocity's sensor noise
  // is a third of a one-frame difference's, and it lags by 1.5 frames at 30 Hz.
  static constexpr double kVelocityBaselineS = 0.1;

  // memory: a in [0, 1); switch_margin_mm finite, >= 0; velocity_horizon_s finite, >= 0
  // (0: no velocity). Throws std::invalid_argument otherwise.
  SmoothedMatcher(const Tables& tables, float memory, float switch_margin_mm, float velocity_horizon_s = 0.0f);
  std::string_view name() const override { return "smoothed"; }
  void reset() noexcept override;
  Recognition step(std::span<const double> coordinates) noexcept override;

 private:
  // One recurrence step of the path costs of candidates [c_begin, c_end), whose
  // reference frames start at flat frame `offset`: d, previous (E(i-1)) and current
  // (E(i)) are indexed by flat frame minus offset. Keeps per candidate c the best cost
  // in cost[c - c_begin] and, if best_frame is given, its reference frame there.
  void update_paths(const float* d, float worst, const float* previous, float* current, std::size_t c_begin,
                    std::size_t c_end, bool started, float* cost, std::uint32_t* best_frame) const noexcept;
  // The live velocity into velocity_ (NaN where unknown); false until baseline_frames_
  // + 1 frames with input have been seen since the reset.
  bool live_velocity(std::span<const double> coordinates) noexcept;
  // The primitive of `motion` whose pose + velocity path is best (velocity on).
  std::size_t primitive_by_velocity(std::uint16_t motion, std::span<const double> coordinates,
                                    std::span<const float> d_raw, bool was_started) noexcept;

  ReferenceDistances distances_;
  float memory_;
  float switch_margin_mm_;
  std::vector<float> previous_, current_;  // E(i-1, ., .) and E(i, ., .), flat reference frames
  std::vector<float> candidate_cost_;      // min over j of E(i, j, n), per candidate
  std::vector<std::uint32_t> candidate_best_frame_;
  // The pose + velocity paths run over the recognised motion only (the choice they make
  // is among its primitives), so they cost one motion's share of a distance pass. When
  // the recognised motion changes, its paths start from its pose paths' costs.
  std::vector<ReferenceDistances> velocity_distances_;  // per motion (empty: no velocity)
  std::vector<std::size_t> motion_first_candidate_;     // per motion, and one past the last
  std::size_t baseline_frames_ = 1;
  double velocity_scale_ = 0.0;                  // horizon / baseline duration
  std::vector<double> history_;                  // the last baseline_frames_ + 1 live frames, a ring
  std::size_t history_frames_ = 0;               // frames with input seen since the reset
  std::vector<double> velocity_;                 // live velocity x horizon, mm
  std::vector<float> combined_;                  // d_pv per reference frame of the motion
  std::vector<float> pv_previous_, pv_current_;  // its pose + velocity path costs
  std::vector<float> pv_cost_;                   // per primitive of the motion
  int pv_motion_ = -1;                           // whose paths those are; -1: none yet
  bool started_ = false;
  Recognition last_;
};

}  // namespace kata
