#include "engine/runtime/move_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace kata {
namespace {

// A primitive whose objective moves less than this from its first to its last actor
// frame has no usable progress (a fallback objective of a nearly still primitive):
// it never completes.
constexpr double kMinObjectiveTravelMm = 1.0;

// The speed span's tolerance: frames whose capture times were rounded to whole
// nanoseconds (3 frames at 30 Hz are 99,999,999 ns) still span 0.1 s.
constexpr std::int64_t kSpeedSpanToleranceNs = 1'000'000;

const MoveDetectorParams& checked(const MoveDetectorParams& p) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("move detector: " + what); };
  if (!(p.start_fraction >= 0.0f && p.start_fraction < p.end_fraction)) {
    fail("start_fraction must be in [0, end_fraction), got " + std::to_string(p.start_fraction));
  }
  if (p.end_frames < 1 || p.end_frames > 30) fail("end_frames must be in 1..30, got " + std::to_string(p.end_frames));
  if (!(p.end_fraction <= 1.0f))
    fail("end_fraction must be in (start_fraction, 1], got " + std::to_string(p.end_fraction));
  if (!(p.quality_half_distance_mm > 0.0f && std::isfinite(p.quality_half_distance_mm))) {
    fail("quality_half_distance_mm must be positive, got " + std::to_string(p.quality_half_distance_mm));
  }
  if (!(p.speed_span_s > 0.0 && p.speed_span_s <= 1.0)) {
    fail("speed_span_s must be in (0, 1], got " + std::to_string(p.speed_span_s));
  }
  if (!(p.max_motion_gap_s >= 0.0 && p.max_motion_gap_s <= 3600.0)) {
    fail("max_motion_gap_s must be in [0, 3600], got " + std::to_string(p.max_motion_gap_s));
  }
  return p;
}

std::int64_t to_ns(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e9)); }

}  // namespace

void MoveDetector::Sums::add(const Sums& other) noexcept {
  distance_sum += other.distance_sum;
  distance_frames += other.distance_frames;
  fit_sum += other.fit_sum;
  fit_frames += other.fit_frames;
  peak_speed_mm_s = std::max(peak_speed_mm_s, other.peak_speed_mm_s);
}

float MoveDetector::Sums::quality(float half_distance_mm) const noexcept {
  if (distance_frames == 0 || fit_frames == 0) return 0.0f;
  const double fit = fit_sum / fit_frames;
  const double distance = distance_sum / distance_frames;
  const double match = half_distance_mm / (half_distance_mm + distance);
  return static_cast<float>(std::clamp(fit * match, 0.0, 1.0));
}

MoveDetector::MoveDetector(const Tables& tables, const MoveDetectorParams& params)
    : tables_(&tables),
      params_(checked(params)),
      speed_span_ns_(to_ns(params.speed_span_s)),
      max_gap_ns_(to_ns(params.max_motion_gap_s)),
      history_(std::make_unique<History>()) {}

MoveDetector::~MoveDetector() = default;

void MoveDetector::reset() noexcept {
  history_->count = 0;
  history_->newest = 0;
  motion_ = primitive_ = kNoMotion;
  armed_ = false;
  resting_ = false;
  move_ = Sums{};
  chain_motion_ = kNoMotion;
  chain_next_ = 0;
  chain_ = Sums{};
  queue_head_ = queue_size_ = 0;
}

void MoveDetector::rebind(const Tables& tables) noexcept {
  tables_ = &tables;
  reset();
}

bool MoveDetector::next_event(MoveEvent& out) noexcept {
  if (queue_size_ == 0) return false;
  out = queue_[queue_head_];
  queue_head_ = (queue_head_ + 1) % kQueueCapacity;
  --queue_size_;
  return true;
}

void MoveDetector::push(const MoveEvent& event) noexcept {
  ++detected_;
  if (queue_size_ == kQueueCapacity) {
    // Nobody takes the events (a processor that never calls next_event): the newest
    // is dropped, so what is queued stays in order.
    ++dropped_;
    return;
  }
  queue_[(queue_head_ + queue_size_) % kQueueCapacity] = event;
  ++queue_size_;
}

void MoveDetector::remember(const Frame& frame) noexcept {
  History& h = *history_;
  h.newest = h.count == 0 ? 0 : (h.newest + 1) % kSpeedHistory;
  if (h.count < kSpeedHistory) ++h.count;
  Sample& s = h.samples[h.newest];
  s.capture_time_ns = frame.capture_time_ns;
  s.valid = frame.valid;
  const std::size_t markers = std::min<std::size_t>(frame.marker_count, kMaxMarkers);
  for (std::size_t m = 0; m < markers; ++m) s.position_mm[m] = frame.position_mm[m];
  for (std::size_t m = markers; m < kMaxMarkers; ++m) s.valid[m] = false;
}

float MoveDetector::speed_of_variables(const PrimitiveTable& primitive, const Frame& frame) const noexcept {
  // The reference: the newest earlier sample at least the span old, else the oldest one.
  const History& h = *history_;
  const Sample* reference = nullptr;
  for (std::size_t back = 0; back < h.count; ++back) {
    const Sample& s = h.samples[(h.newest + kSpeedHistory - back) % kSpeedHistory];
    if (s.capture_time_ns >= frame.capture_time_ns) continue;  // this frame itself, or a clock step back
    reference = &s;
    if (frame.capture_time_ns - s.capture_time_ns >= speed_span_ns_ - kSpeedSpanToleranceNs) break;
  }
  if (reference == nullptr) return 0.0f;
  const double dt_s = static_cast<double>(frame.capture_time_ns - reference->capture_time_ns) * 1e-9;
  float fastest = 0.0f;
  for (const VariableRef v : primitive.variables) {
    if (v.marker >= frame.marker_count || !frame.valid[v.marker] || !reference->valid[v.marker]) continue;
    const double moved = (frame.position_mm[v.marker] - reference->position_mm[v.marker]).norm();
    fastest = std::max(fastest, static_cast<float>(moved / dt_s));
  }
  return fastest;
}

void MoveDetector::observe(const PoseOutput& pose, const Frame& frame) noexcept {
  if ((pose.flags & kPoseNoInput) != 0) return;  // nothing measured: nothing changes
  const bool recognised = (pose.flags & (kPoseValid | kPoseDegraded)) != 0;
  const Tables& tables = *tables_;
  if (!recognised || pose.motion >= tables.motions.size() ||
      pose.primitive >= tables.motions[pose.motion].primitives.size()) {
    // The recogniser has not decided yet: keep the speed history going, nothing else.
    remember(frame);
    return;
  }
  const PrimitiveTable& primitive = tables.motions[pose.motion].primitives[pose.primitive];
  if (pose.motion != motion_ || pose.primitive != primitive_) {
    motion_ = pose.motion;
    primitive_ = pose.primitive;
    armed_ = false;
  }
  // The frame step's course says the user left the rest before this primitive here:
  // its estimate rose out of the primitive's start (motion_course.hpp), which may be
  // past the start region when the estimate rose fast.
  const bool begun_from_rest = resting_ && (pose.flags & kPoseRest) == 0;
  resting_ = (pose.flags & kPoseRest) != 0;

  // This frame's contribution to the move.
  Sums frame_sums;
  frame_sums.peak_speed_mm_s = speed_of_variables(primitive, frame);
  remember(frame);
  if (std::isfinite(pose.recognition_distance_mm) && pose.recognition_distance_mm >= 0.0f) {
    frame_sums.distance_sum = pose.recognition_distance_mm;
    frame_sums.distance_frames = 1;
  }
  const bool has_estimate = (pose.flags & kPoseValid) != 0 && pose.regression_subset != 0 &&
                            pose.regression_subset <= primitive.subsets.size() && std::isfinite(pose.estimate);
  if (has_estimate) {
    frame_sums.fit_sum = std::clamp(static_cast<double>(primitive.subsets[pose.regression_subset - 1u].r2), 0.0, 1.0);
    frame_sums.fit_frames = 1;
  }

  if (!has_estimate) {
    if (armed_) move_.add(frame_sums);
    return;
  }
  const double y_start = primitive.objective.front();
  const double travel = static_cast<double>(primitive.objective.back()) - y_start;
  if (std::fabs(travel) < kMinObjectiveTravelMm) return;
  const double progress = (pose.estimate - y_start) / travel;
  if (progress <= params_.start_fraction || (begun_from_rest && !armed_)) {
    // In the start region, or begun from the rest before it: the move starts (again) here.
    armed_ = true;
    frames_at_end_ = 0;
    start_ns_ = pose.capture_time_ns;
    move_ = frame_sums;
    return;
  }
  if (!armed_) return;
  move_.add(frame_sums);
  frames_at_end_ = progress >= params_.end_fraction ? frames_at_end_ + 1 : 0;
  if (frames_at_end_ >= params_.end_frames) {
    armed_ = false;
    complete(pose.capture_time_ns);
  }
}

MoveEvent MoveDetector::event_of(std::uint16_t primitive, std::int64_t start_ns, std::int64_t end_ns,
                                 const Sums& sums) const noexcept {
  MoveEvent event;
  event.motion = motion_;
  event.primitive = primitive;
  event.start_capture_ns = start_ns;
  event.end_capture_ns = end_ns;
  event.peak_speed_mm_s = sums.peak_speed_mm_s;
  event.quality = sums.quality(params_.quality_half_distance_mm);
  return event;
}

void MoveDetector::complete(std::int64_t end_ns) noexcept {
  push(event_of(primitive_, start_ns_, end_ns, move_));

  // The motion under way: extended by its next primitive in time, restarted by a first
  // primitive, broken by anything else.
  const bool extends =
      chain_motion_ == motion_ && primitive_ == chain_next_ && start_ns_ - chain_last_end_ns_ <= max_gap_ns_;
  if (extends) {
    chain_.add(move_);
  } else if (primitive_ == 0) {
    chain_motion_ = motion_;
    chain_start_ns_ = start_ns_;
    chain_ = move_;
  } else {
    chain_motion_ = kNoMotion;
    return;
  }
  chain_next_ = static_cast<std::uint16_t>(primitive_ + 1);
  chain_last_end_ns_ = end_ns;
  if (chain_next_ < tables_->motions[motion_].primitives.size()) return;
  push(event_of(kWholeMotion, chain_start_ns_, end_ns, chain_));
  chain_motion_ = kNoMotion;
}

}  // namespace kata
