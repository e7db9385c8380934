#include "engine/kiosk/calibration_trainer.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <thread>

#include "engine/method/training.hpp"

namespace kata {

const char* describe(CalibrationOutcome outcome) noexcept {
  switch (outcome) {
    case CalibrationOutcome::kNone: return "none";
    case CalibrationOutcome::kInProgress: return "in progress";
    case CalibrationOutcome::kVisitorTables: return "visitor tables";
    case CalibrationOutcome::kFallbackPoorFit: return "default tables: R^2 below the floor";
    case CalibrationOutcome::kFallbackTooFewFrames: return "default tables: too few valid frames";
    case CalibrationOutcome::kFallbackTrainingFailed: return "default tables: training failed";
    case CalibrationOutcome::kFallbackTimedOut: return "default tables: training timed out";
    case CalibrationOutcome::kAbandoned: return "abandoned";
  }
  return "?";
}

bool is_fallback(CalibrationOutcome outcome) noexcept {
  return outcome == CalibrationOutcome::kFallbackPoorFit || outcome == CalibrationOutcome::kFallbackTooFewFrames ||
         outcome == CalibrationOutcome::kFallbackTrainingFailed || outcome == CalibrationOutcome::kFallbackTimedOut;
}

namespace {

// The actor of one motion as a Recording (the tables store its every marker position).
Recording actor_recording(const Tables& tables, const MotionTable& motion) {
  MarkerLayout layout;
  layout.labels = tables.actor_markers;
  Recording actor(layout, tables.rate_hz);
  actor.source.format = "tables";
  actor.source.path = "actor of motion '" + motion.name + "'";
  const std::size_t markers = tables.actor_markers.size();
  actor.reserve_frames(motion.actor_frames);
  std::vector<Vec3f> p(markers);
  std::vector<bool> valid(markers);
  for (std::size_t f = 0; f < motion.actor_frames; ++f) {
    for (std::size_t m = 0; m < markers; ++m) {
      const float* xyz = &motion.actor_positions[(f * markers + m) * 3];
      p[m] = Vec3f(xyz[0], xyz[1], xyz[2]);
      valid[m] = std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2]);
    }
    actor.append_frame(p, valid);
  }
  return actor;
}

}  // namespace

CalibrationTrainer::CalibrationTrainer(const Tables& installation, const KioskOptions& options,
                                       const FrameStepParams& step_params)
    : installation_(installation),
      options_(options),
      step_params_(step_params),
      last_min_r2_(std::numeric_limits<float>::quiet_NaN()) {
  validate_kiosk_options(options, installation);
  session_ = session_motion_list(options, installation);
  lag_frames_ = static_cast<int>(std::lround(options.max_lag_s * installation.rate_hz));
  markers_ = installation.user_markers.size();
  root_markers_ = installation.user_root_markers;
  std::size_t total = 0;
  for (std::uint16_t m : session_) {
    actors_.push_back(actor_recording(installation, installation.motions[m]));
    offset_.push_back(total);
    capacity_.push_back(installation.motions[m].actor_frames + static_cast<std::size_t>(lag_frames_));
    total += capacity_.back();
  }
  filled_.assign(session_.size(), 0);
  valid_.assign(session_.size(), 0);
  positions_.assign(total * markers_, Vec3f::Zero());
  marker_valid_.assign(total * markers_, 0);
}

CalibrationTrainer::~CalibrationTrainer() = default;

// ---- control thread

bool CalibrationTrainer::recordings_free() const noexcept {
  const std::uint8_t j = job_.load(std::memory_order_acquire);
  return j == kIdle || j == kTraining;
}

void CalibrationTrainer::begin_recording(std::size_t index) noexcept {
  if (index >= session_.size()) return;
  filled_[index] = 0;
  valid_[index] = 0;
}

void CalibrationTrainer::record(std::size_t index, std::size_t at, const Frame& frame) noexcept {
  if (index >= session_.size() || at >= capacity_[index] || frame.marker_count != markers_) return;
  const std::size_t base = offset_[index];
  // Frame slots skipped since the last write (periods without a frame) stay invalid.
  for (std::size_t f = filled_[index]; f < at; ++f) {
    std::fill_n(marker_valid_.begin() + static_cast<std::ptrdiff_t>((base + f) * markers_), markers_, std::uint8_t{0});
  }
  if (at < filled_[index]) return;  // a slot already written: keep the first frame
  const std::size_t row = (base + at) * markers_;
  std::size_t seen = 0;
  for (std::size_t m = 0; m < markers_; ++m) {
    positions_[row + m] = frame.position_mm[m];
    marker_valid_[row + m] = frame.valid[m] ? 1 : 0;
    seen += frame.valid[m] ? 1 : 0;
  }
  bool root_seen = true;
  for (std::uint16_t r : root_markers_) root_seen = root_seen && frame.valid[r];
  if (root_seen && 2 * seen >= markers_) ++valid_[index];
  filled_[index] = at + 1;
}

bool CalibrationTrainer::request_training(std::uint32_t generation) noexcept {
  // Only this thread leaves kIdle/kTraining (the trainer moves between those two), and
  // the trainer reads the generation only after winning kRequested -> kCopying: storing
  // it first is safe.
  std::uint8_t expected = job_.load(std::memory_order_acquire);
  if (expected != kIdle && expected != kTraining) return false;
  job_generation_.store(generation, std::memory_order_relaxed);
  if (job_.compare_exchange_strong(expected, kRequested, std::memory_order_acq_rel)) return true;
  // The trainer finished its older job meanwhile (kTraining -> kIdle).
  expected = kIdle;
  return job_.compare_exchange_strong(expected, kRequested, std::memory_order_acq_rel);
}

void CalibrationTrainer::cancel_pending() noexcept {
  std::uint8_t expected = kRequested;
  job_.compare_exchange_strong(expected, kIdle, std::memory_order_acq_rel);
}

CalibrationResult CalibrationTrainer::poll(std::uint32_t generation) const noexcept {
  const std::uint64_t r = result_.load(std::memory_order_acquire);
  CalibrationResult out;
  if (static_cast<std::uint32_t>(r >> 16) != generation || generation == 0) return out;
  out.ready = true;
  out.outcome = static_cast<CalibrationOutcome>(r & 0xFF);
  out.slot = static_cast<int>((r >> 8) & 0xFF) - 1;
  return out;
}

FrameStep* CalibrationTrainer::take(int slot, std::uint32_t generation) noexcept {
  if (slot < 0 || slot > 1) return nullptr;
  Slot& s = slots_[slot];
  std::uint8_t expected = kReady;
  if (!s.state.compare_exchange_strong(expected, kInUse, std::memory_order_acq_rel)) return nullptr;
  if (s.generation.load(std::memory_order_relaxed) != generation) {
    s.state.store(kReady, std::memory_order_release);  // not ours after all: leave it to the trainer
    return nullptr;
  }
  return s.step.get();
}

void CalibrationTrainer::release(int slot) noexcept {
  if (slot < 0 || slot > 1) return;
  slots_[slot].state.store(kFree, std::memory_order_release);
}

const Tables& CalibrationTrainer::slot_tables(int slot) const noexcept { return slots_[slot == 1 ? 1 : 0].tables; }

// ---- trainer thread

void CalibrationTrainer::run(Clock& clock, unsigned poll_interval_us) {
  const std::int64_t interval_ns = std::int64_t{poll_interval_us} * 1000;
  while (!stop_.load(std::memory_order_relaxed)) {
    if (!train_pending()) clock.sleep_until(clock.now_ns() + interval_ns);
  }
}

int CalibrationTrainer::claim_slot() noexcept {
  // The control thread holds at most one slot, so one of the two is kFree or a stale
  // kReady; a CAS lost to the control thread's take/release is simply tried again.
  for (;;) {
    for (int i = 0; i < 2; ++i) {
      for (std::uint8_t from : {std::uint8_t{kFree}, std::uint8_t{kReady}}) {
        std::uint8_t expected = from;
        if (slots_[i].state.compare_exchange_strong(expected, kFilling, std::memory_order_acq_rel)) return i;
      }
    }
    std::this_thread::yield();
  }
}

void CalibrationTrainer::publish(std::uint32_t generation, int slot, CalibrationOutcome outcome,
                                 float min_r2) noexcept {
  last_min_r2_.store(min_r2, std::memory_order_relaxed);
  trainings_.fetch_add(1, std::memory_order_relaxed);
  result_.store(pack(generation, slot, outcome), std::memory_order_release);
}

bool CalibrationTrainer::train_pending() {
  std::uint8_t expected = kRequested;
  if (!job_.compare_exchange_strong(expected, kCopying, std::memory_order_acq_rel)) return false;
  const std::uint32_t generation = job_generation_.load(std::memory_order_relaxed);

  // Copy the visitor's frames out; then the buffers are the control thread's again.
  std::vector<TrainingMotion> motions;
  MarkerLayout layout;
  layout.labels = installation_.user_markers;
  std::vector<Vec3f> p(markers_);
  std::vector<bool> valid(markers_);
  for (std::size_t i = 0; i < session_.size(); ++i) {
    Recording visitor(layout, installation_.rate_hz);
    visitor.source.format = "kiosk";
    visitor.source.path = "visitor's calibration of '" + installation_.motions[session_[i]].name + "'";
    visitor.reserve_frames(filled_[i]);
    for (std::size_t f = 0; f < filled_[i]; ++f) {
      const std::size_t row = (offset_[i] + f) * markers_;
      for (std::size_t m = 0; m < markers_; ++m) {
        p[m] = positions_[row + m];
        valid[m] = marker_valid_[row + m] != 0;
      }
      visitor.append_frame(p, valid);
    }
    motions.push_back({installation_.motions[session_[i]].name, actors_[i], {std::move(visitor)}});
  }
  job_.store(kTraining, std::memory_order_release);

  CalibrationOutcome outcome = CalibrationOutcome::kVisitorTables;
  float min_r2 = std::numeric_limits<float>::quiet_NaN();
  TrainingResult result;
  try {
    TrainingParams params;
    params.pairing = PairingProtocol::kSync;
    params.max_lag_s = options_.max_lag_s;
    result = train(motions, params);
    double lowest = std::numeric_limits<double>::infinity();
    for (const MotionReport& m : result.motions) {
      for (const PrimitiveReport& pr : m.primitives) lowest = std::min(lowest, pr.r2);
    }
    min_r2 = static_cast<float>(lowest);
    if (!(lowest >= options_.min_r2)) {
      outcome = CalibrationOutcome::kFallbackPoorFit;
      last_problem_ = "the smallest primitive R^2 is " + std::to_string(lowest) + ", below the floor " +
                      std::to_string(options_.min_r2);
    } else {
      last_problem_.clear();
    }
  } catch (const std::exception& e) {
    outcome = CalibrationOutcome::kFallbackTrainingFailed;
    last_problem_ = e.what();
  }

  int slot = -1;
  if (outcome == CalibrationOutcome::kVisitorTables) {
    slot = claim_slot();
    Slot& s = slots_[slot];
    try {
      s.step.reset();  // the old contents die here, on the trainer thread
      s.tables = std::move(result.tables);
      s.step = std::make_unique<FrameStep>(s.tables, step_params_);
      s.generation.store(generation, std::memory_order_relaxed);
      s.state.store(kReady, std::memory_order_release);
    } catch (const std::exception& e) {
      s.state.store(kFree, std::memory_order_release);
      slot = -1;
      outcome = CalibrationOutcome::kFallbackTrainingFailed;
      last_problem_ = std::string("building the frame step: ") + e.what();
    }
  }
  publish(generation, slot, outcome, min_r2);
  expected = kTraining;  // a newer request (kRequested) stays for the next call
  job_.compare_exchange_strong(expected, kIdle, std::memory_order_acq_rel);
  return true;
}

}  // namespace kata
