#include "engine/runtime/smoothed_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace kata {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The tables with every reference pattern replaced by its velocity times `scale`: the
// backward difference over `baseline` frames (over the frames there are at a pattern's
// start), NaN where either frame's coordinate is. Load time (allocates).
Tables velocity_patterns(const Tables& tables, std::size_t baseline, double scale) {
  Tables v = tables;
  const std::size_t values = 3 * tables.user_markers.size();
  for (std::size_t m = 0; m < v.motions.size(); ++m) {
    for (std::size_t p = 0; p < v.motions[m].primitives.size(); ++p) {
      PrimitiveTable& primitive = v.motions[m].primitives[p];
      const std::vector<float>& pose = tables.motions[m].primitives[p].reference;
      const std::size_t frames = primitive.reference_frames;
      for (std::size_t j = 0; j < frames; ++j) {
        // At the start the difference runs forward over what the pattern has.
        std::size_t from = j >= baseline ? j - baseline : 0;
        std::size_t to = j;
        if (from == to) to = std::min(baseline, frames - 1);
        const double span = static_cast<double>(to - from);
        for (std::size_t k = 0; k < values; ++k) {
          const double a = pose[from * values + k], b = pose[to * values + k];
          primitive.reference[j * values + k] =
              span > 0 ? static_cast<float>(scale * (b - a) / span * static_cast<double>(baseline)) : 0.0f;
          if (!std::isfinite(a) || !std::isfinite(b))
            primitive.reference[j * values + k] = std::numeric_limits<float>::quiet_NaN();
        }
      }
    }
  }
  return v;
}

}  // namespace

SmoothedMatcher::SmoothedMatcher(const Tables& tables, float memory, float switch_margin_mm, float velocity_horizon_s)
    : distances_(tables), memory_(memory), switch_margin_mm_(switch_margin_mm) {
  if (!(memory >= 0.0f && memory < 1.0f)) {
    throw std::invalid_argument("smoothed recogniser: memory " + std::to_string(memory) + " is outside [0, 1)");
  }
  if (!(switch_margin_mm >= 0.0f && std::isfinite(switch_margin_mm))) {
    throw std::invalid_argument("smoothed recogniser: switch margin " + std::to_string(switch_margin_mm) +
                                " mm is not a finite value >= 0");
  }
  if (!(velocity_horizon_s >= 0.0f && std::isfinite(velocity_horizon_s))) {
    throw std::invalid_argument("smoothed recogniser: velocity horizon " + std::to_string(velocity_horizon_s) +
                                " s is not a finite value >= 0");
  }
  previous_.assign(distances_.total_frames(), 0.0f);
  current_.assign(distances_.total_frames(), 0.0f);
  candidate_cost_.assign(distances_.candidates(), 0.0f);
  candidate_best_frame_.assign(distances_.candidates(), 0);
  if (velocity_horizon_s > 0.0f) {
    baseline_frames_ = static_cast<std::size_t>(std::max(1.0, std::round(kVelocityBaselineS * tables.rate_hz)));
    // Both velocities are changes over the baseline; times horizon / baseline duration
    // they are the change over the horizon, mm.
    velocity_scale_ = static_cast<double>(velocity_horizon_s) * tables.rate_hz / static_cast<double>(baseline_frames_);
    const Tables velocities = velocity_patterns(tables, baseline_frames_, velocity_scale_);
    std::size_t largest_motion_frames = 0, largest_motion_primitives = 0;
    // One motion's tables each: everything but the motions copied once, not per motion.
    Tables shell = velocities;
    shell.motions.clear();
    for (std::size_t m = 0; m < velocities.motions.size(); ++m) {
      Tables one = shell;
      one.motions = {velocities.motions[m]};
      velocity_distances_.emplace_back(one);
      largest_motion_frames = std::max(largest_motion_frames, velocity_distances_.back().total_frames());
      largest_motion_primitives = std::max(largest_motion_primitives, velocity_distances_.back().candidates());
    }
    // Candidates are motion-major: motion m's are [first[m], first[m + 1]).
    motion_first_candidate_.assign(velocities.motions.size() + 1, distances_.candidates());
    for (std::size_t c = distances_.candidates(); c-- > 0;) motion_first_candidate_[distances_.candidate(c).motion] = c;
    history_.assign((baseline_frames_ + 1) * 3 * distances_.markers(), kNaN);
    velocity_.assign(3 * distances_.markers(), kNaN);
    combined_.assign(largest_motion_frames, 0.0f);
    pv_previous_.assign(largest_motion_frames, 0.0f);
    pv_current_.assign(largest_motion_frames, 0.0f);
    pv_cost_.assign(largest_motion_primitives, 0.0f);
  }
}

void SmoothedMatcher::reset() noexcept {
  started_ = false;
  history_frames_ = 0;
  pv_motion_ = -1;
  last_ = Recognition{};
}

bool SmoothedMatcher::live_velocity(std::span<const double> coordinates) noexcept {
  const std::size_t values = velocity_.size();
  const std::size_t slots = baseline_frames_ + 1;
  double* now = &history_[(history_frames_ % slots) * values];
  for (std::size_t k = 0; k < values; ++k) now[k] = k < coordinates.size() ? coordinates[k] : kNaN;
  ++history_frames_;
  if (history_frames_ <= baseline_frames_) return false;
  const double* before = &history_[(history_frames_ % slots) * values];  // baseline_frames_ frames ago
  for (std::size_t k = 0; k < values; ++k) velocity_[k] = velocity_scale_ * (now[k] - before[k]);
  return true;
}

void SmoothedMatcher::update_paths(const float* d_raw, float worst, const float* previous, float* current,
                                   std::size_t c_begin, std::size_t c_end, bool started, float* cost,
                                   std::uint32_t* best_frame) const noexcept {
  const std::size_t offset = distances_.first_frame(c_begin);
  const float fresh = 1.0f - memory_;
  // The best pattern end of the previous frame: as in One Pass DP, a pattern may be
  // entered at its start from the end of any pattern, and only there.
  std::size_t best_end = distances_.first_frame(c_begin) + distances_.frames(c_begin) - 1 - offset;
  for (std::size_t c = c_begin + 1; c < c_end; ++c) {
    const std::size_t end = distances_.first_frame(c) + distances_.frames(c) - 1 - offset;
    if (previous[end] < previous[best_end]) best_end = end;
  }
  const float entry = previous[best_end];
  const float memory = memory_;  // a local: the stores below cannot alias it
  for (std::size_t c = c_begin; c < c_end; ++c) {
    const std::size_t frames = distances_.frames(c);
    const float* d = d_raw + (distances_.first_frame(c) - offset);
    const float* before = previous + (distances_.first_frame(c) - offset);
    float* e = current + (distances_.first_frame(c) - offset);
    // No shared marker: the worst distance of the frame, as in One Pass DP.
    const auto distance = [&](std::size_t j) { return d[j] < kInf ? d[j] : worst; };
    if (!started) {
      for (std::size_t j = 0; j < frames; ++j) e[j] = distance(j);
    } else {
      // Frames 0 and 1 have fewer predecessors; the loop from 2 on has no branch and
      // reads only the previous frame's costs, so the compiler vectorises it.
      e[0] = fresh * distance(0) + memory * std::min(before[0], entry);
      if (frames > 1) e[1] = fresh * distance(1) + memory * std::min(before[1], before[0]);
      for (std::size_t j = 2; j < frames; ++j) {
        e[j] = fresh * distance(j) + memory * std::min(std::min(before[j], before[j - 1]), before[j - 2]);
      }
    }
    // The candidate's best frame: the first of its smallest cost. The minimum as a
    // vectorised reduction, then its first position (no chain of compare-and-select).
    float best = kInf;
#pragma omp simd reduction(min : best)
    for (std::size_t j = 0; j < frames; ++j) best = std::min(best, e[j]);
    cost[c - c_begin] = best;
    if (best_frame != nullptr) {
      std::uint32_t first_best = 0;
      while (first_best + 1 < frames && !(e[first_best] == best)) ++first_best;
      best_frame[c - c_begin] = first_best;
    }
  }
}

std::size_t SmoothedMatcher::primitive_by_velocity(std::uint16_t motion, std::span<const double> coordinates,
                                                   std::span<const float> d_raw, bool was_started) noexcept {
  const std::size_t c_begin = motion_first_candidate_[motion], c_end = motion_first_candidate_[motion + 1];
  const std::size_t offset = distances_.first_frame(c_begin);
  const std::size_t frames = distances_.first_frame(c_end - 1) + distances_.frames(c_end - 1) - offset;
  if (pv_motion_ != motion) {
    // Newly recognised: its pose + velocity paths start where its pose paths stood at
    // the previous frame (current_ holds E(i-1) after the swap in step()).
    std::copy_n(current_.begin() + static_cast<std::ptrdiff_t>(offset), frames, pv_previous_.begin());
    pv_motion_ = motion;
  }
  ReferenceDistances& velocity = velocity_distances_[motion];
  const bool moving = live_velocity(coordinates) && velocity.compute(velocity_);
  const std::span<const float> d_v = velocity.distances();
  // Where the velocity is unknown (the first frames, a marker seen in only one of the
  // two frames of every reference frame) the pose alone.
  float worst = -1.0f;
  for (std::size_t k = 0; k < frames; ++k) {
    const float d = d_raw[offset + k];
    combined_[k] = moving && d_v[k] < kInf && d < kInf ? std::sqrt(d * d + d_v[k] * d_v[k]) : d;
    if (combined_[k] < kInf) worst = std::max(worst, combined_[k]);
  }
  update_paths(combined_.data(), worst, pv_previous_.data(), pv_current_.data(), c_begin, c_end, was_started,
               pv_cost_.data(), nullptr);
  pv_previous_.swap(pv_current_);
  std::size_t chosen = c_begin;
  for (std::size_t c = c_begin + 1; c < c_end; ++c) {
    if (pv_cost_[c - c_begin] < pv_cost_[chosen - c_begin]) chosen = c;
  }
  return chosen;
}

Recognition SmoothedMatcher::step(std::span<const double> coordinates) noexcept {
  // A frame without input changes nothing (the contract), the velocity history
  // included: the next velocity then spans one frame more.
  if (!distances_.compute(coordinates)) return last_;
  const std::span<const float> d_raw = distances_.distances();
  const float worst = distances_.largest_finite_distance();
  if (worst < 0.0f) return last_;  // nothing comparable in this frame

  const bool was_started = started_;
  update_paths(d_raw.data(), worst, previous_.data(), current_.data(), 0, distances_.candidates(), started_,
               candidate_cost_.data(), candidate_best_frame_.data());
  previous_.swap(current_);
  started_ = true;

  // The best candidate overall, and the best one of the motion recognised so far.
  std::size_t best = 0;
  for (std::size_t c = 1; c < candidate_cost_.size(); ++c) {
    if (candidate_cost_[c] < candidate_cost_[best]) best = c;
  }
  std::size_t chosen = best;
  if (last_.valid && distances_.candidate(best).motion != last_.primitive.motion) {
    std::size_t best_of_current = candidate_cost_.size();
    for (std::size_t c = 0; c < candidate_cost_.size(); ++c) {
      if (distances_.candidate(c).motion != last_.primitive.motion) continue;
      if (best_of_current == candidate_cost_.size() || candidate_cost_[c] < candidate_cost_[best_of_current]) {
        best_of_current = c;
      }
    }
    if (candidate_cost_[best] + switch_margin_mm_ >= candidate_cost_[best_of_current]) chosen = best_of_current;
  }
  // The motion stands; its primitive is the one of the best pose + velocity path.
  if (!velocity_distances_.empty())
    chosen = primitive_by_velocity(distances_.candidate(chosen).motion, coordinates, d_raw, was_started);
  const std::size_t frame = distances_.first_frame(chosen) + candidate_best_frame_[chosen];
  last_.valid = true;
  last_.primitive = distances_.candidate(chosen);
  last_.reference_frame = candidate_best_frame_[chosen];
  last_.distance = d_raw[frame] < kInf ? d_raw[frame] : worst;
  return last_;
}

}  // namespace kata
