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
          if (!std::isfinite(a) || !std::isfinite(b)) primitive.reference[j * values + k] = std::numeric_limits<float>::quiet_NaN();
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
    velocity_distances_.emplace(velocity_patterns(tables, baseline_frames_, velocity_scale_));
    history_.assign((baseline_frames_ + 1) * 3 * distances_.markers(), kNaN);
    velocity_.assign(3 * distances_.markers(), kNaN);
    combined_.assign(distances_.total_frames(), 0.0f);
    pv_previous_.assign(distances_.total_frames(), 0.0f);
    pv_current_.assign(distances_.total_frames(), 0.0f);
    pv_cost_.assign(distances_.candidates(), 0.0f);
  }
}

void SmoothedMatcher::reset() noexcept {
  started_ = false;
  history_frames_ = 0;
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

void SmoothedMatcher::update_paths(std::span<const float> d_raw, const std::vector<float>& previous,
                                   std::vector<float>& current, std::vector<float>& cost,
                                   std::vector<std::uint32_t>* best_frame) const noexcept {
  float worst = -1.0f;
  for (float v : d_raw) {
    if (v < kInf) worst = std::max(worst, v);
  }
  const float fresh = 1.0f - memory_;
  // The best pattern end of the previous frame: as in One Pass DP, a pattern may be
  // entered at its start from the end of any pattern, and only there.
  std::size_t best_end = distances_.first_frame(0) + distances_.frames(0) - 1;
  for (std::size_t c = 1; c < distances_.candidates(); ++c) {
    const std::size_t end = distances_.first_frame(c) + distances_.frames(c) - 1;
    if (previous[end] < previous[best_end]) best_end = end;
  }
  for (std::size_t c = 0; c < distances_.candidates(); ++c) {
    const std::size_t first = distances_.first_frame(c);
    const std::size_t frames = distances_.frames(c);
    float best = kInf;
    std::uint32_t best_j = 0;
    for (std::size_t j = 0; j < frames; ++j) {
      const std::size_t f = first + j;
      // No shared marker: the worst distance of the frame, as in One Pass DP.
      const float d = d_raw[f] < kInf ? d_raw[f] : worst;
      float e = d;
      if (started_) {
        float before = previous[f];
        if (j == 0) before = std::min(before, previous[best_end]);
        if (j >= 1) before = std::min(before, previous[f - 1]);
        if (j >= 2) before = std::min(before, previous[f - 2]);
        e = fresh * d + memory_ * before;
      }
      current[f] = e;
      if (e < best) {
        best = e;
        best_j = static_cast<std::uint32_t>(j);
      }
    }
    cost[c] = best;
    if (best_frame != nullptr) (*best_frame)[c] = best_j;
  }
}

Recognition SmoothedMatcher::step(std::span<const double> coordinates) noexcept {
  // A frame without input changes nothing (the contract), the velocity history
  // included: the next velocity then spans one frame more.
  if (!distances_.compute(coordinates)) return last_;
  const std::span<const float> d_raw = distances_.distances();
  float worst = -1.0f;
  for (float v : d_raw) {
    if (v < kInf) worst = std::max(worst, v);
  }
  if (worst < 0.0f) return last_;  // nothing comparable in this frame

  // The pose + velocity distances: where the velocity is unknown (the first frames, a
  // marker seen in only one of the two frames of every reference frame) the pose alone.
  const bool with_velocity = velocity_distances_.has_value();
  if (with_velocity) {
    const bool moving = live_velocity(coordinates) && velocity_distances_->compute(velocity_);
    const std::span<const float> d_v = velocity_distances_->distances();
    for (std::size_t f = 0; f < combined_.size(); ++f) {
      combined_[f] = moving && d_v[f] < kInf && d_raw[f] < kInf ? std::sqrt(d_raw[f] * d_raw[f] + d_v[f] * d_v[f]) : d_raw[f];
    }
    update_paths(combined_, pv_previous_, pv_current_, pv_cost_, nullptr);
    pv_previous_.swap(pv_current_);
  }
  update_paths(d_raw, previous_, current_, candidate_cost_, &candidate_best_frame_);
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
  if (with_velocity) {
    // The motion stands; its primitive is the one of the best pose + velocity path.
    const std::uint16_t motion = distances_.candidate(chosen).motion;
    for (std::size_t c = 0; c < pv_cost_.size(); ++c) {
      if (distances_.candidate(c).motion == motion && pv_cost_[c] < pv_cost_[chosen]) chosen = c;
    }
  }
  const std::size_t frame = distances_.first_frame(chosen) + candidate_best_frame_[chosen];
  last_.valid = true;
  last_.primitive = distances_.candidate(chosen);
  last_.reference_frame = candidate_best_frame_[chosen];
  last_.distance = d_raw[frame] < kInf ? d_raw[frame] : worst;
  return last_;
}

}  // namespace kata
