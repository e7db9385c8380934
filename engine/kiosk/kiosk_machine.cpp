#include "engine/kiosk/kiosk_machine.hpp"

namespace kata {

const char* describe(KioskMode mode) noexcept {
  switch (mode) {
    case KioskMode::kAttract: return "attract";
    case KioskMode::kCalibrate: return "calibrate";
    case KioskMode::kPlay: return "play";
  }
  return "?";
}

const char* describe(CalibrationPhase phase) noexcept {
  switch (phase) {
    case CalibrationPhase::kNone: return "none";
    case CalibrationPhase::kGetReady: return "get-ready";
    case CalibrationPhase::kRecording: return "recording";
    case CalibrationPhase::kTraining: return "training";
  }
  return "?";
}

const char* describe(AttractReason reason) noexcept {
  switch (reason) {
    case AttractReason::kNone: return "none";
    case AttractReason::kCommand: return "attract command";
    case AttractReason::kCalibrationAbsence: return "no one in view during calibration";
    case AttractReason::kPlayAbsence: return "no one in view during play";
  }
  return "?";
}

KioskMachine::KioskMachine(const KioskTimings& timings, std::int64_t start_ns) noexcept
    : timings_(timings), phase_start_ns_(start_ns), last_presence_ns_(start_ns) {}

void KioskMachine::enter_attract(std::int64_t now, AttractReason reason, KioskUpdate& u) noexcept {
  mode_ = KioskMode::kAttract;
  phase_ = CalibrationPhase::kNone;
  index_ = 0;
  phase_start_ns_ = now;
  u.events |= kEventEnteredAttract;
  u.attract_reason = reason;
}

KioskUpdate KioskMachine::update(const KioskSignals& s) noexcept {
  KioskUpdate u;
  const std::int64_t now = s.now_ns;
  // Waiting for the trainer, a visitor standing still is expected: being in view counts.
  const bool present = s.person_moving || (phase_ == CalibrationPhase::kTraining && s.person_in_view);
  if (present) last_presence_ns_ = now;

  const auto start_calibration = [&] {
    mode_ = KioskMode::kCalibrate;
    phase_ = CalibrationPhase::kGetReady;
    index_ = 0;
    phase_start_ns_ = now;
    last_presence_ns_ = now;  // the button was pressed by someone
    u.events |= kEventSessionStarted;
  };
  if (mode_ == KioskMode::kAttract) {
    if (s.start_requested && timings_.play_first) {
      // PLAY at once on the installation's tables.
      mode_ = KioskMode::kPlay;
      phase_start_ns_ = now;
      last_presence_ns_ = now;
      u.events |= kEventEnteredPlay | kEventPlayAtOnce;
    } else if (s.start_requested) {
      start_calibration();
    }
    return u;
  }
  if (s.start_requested && mode_ == KioskMode::kPlay && timings_.play_first && !s.attract_requested) {
    start_calibration();  // the visitor asks for tables of their own
    return u;
  }

  if (s.start_requested) u.events |= kEventStartIgnored;
  if (s.attract_requested) {
    enter_attract(now, AttractReason::kCommand, u);
    return u;
  }

  if (mode_ == KioskMode::kPlay) {
    if (now - last_presence_ns_ >= timings_.play_absence_ns) enter_attract(now, AttractReason::kPlayAbsence, u);
    return u;
  }

  // CALIBRATE
  if (now - last_presence_ns_ >= timings_.calibration_absence_ns) {
    enter_attract(now, AttractReason::kCalibrationAbsence, u);
    return u;
  }
  switch (phase_) {
    case CalibrationPhase::kGetReady:
      if (now - phase_start_ns_ >= timings_.get_ready_ns && s.recording_ready) {
        phase_ = CalibrationPhase::kRecording;
        phase_start_ns_ = now;
        u.events |= kEventRecordingStarted;
      }
      break;
    case CalibrationPhase::kRecording:
      if (now - phase_start_ns_ >= timings_.recording_ns[index_]) {
        u.events |= kEventRecordingEnded;
        u.ended_index = index_;
        phase_start_ns_ = now;
        if (index_ + 1 < timings_.motions) {
          ++index_;
          phase_ = CalibrationPhase::kGetReady;
        } else {
          phase_ = CalibrationPhase::kTraining;
          u.events |= kEventAllRecorded;
        }
      }
      break;
    case CalibrationPhase::kTraining: {
      const bool timed_out = now - phase_start_ns_ >= timings_.training_timeout_ns;
      if (s.training_finished || timed_out) {
        if (!s.training_finished) u.events |= kEventTrainingTimedOut;
        mode_ = KioskMode::kPlay;
        phase_ = CalibrationPhase::kNone;
        phase_start_ns_ = now;
        last_presence_ns_ = now;
        u.events |= kEventEnteredPlay;
      }
      break;
    }
    case CalibrationPhase::kNone: break;
  }
  return u;
}

PresenceDetector::Verdict PresenceDetector::update(const Frame* frame) noexcept {
  Verdict v;
  if (frame == nullptr) return v;
  v.in_view = frame->valid.any();
  if (!v.in_view) {
    has_anchor_ = false;  // the next person to appear counts as movement
    return v;
  }
  bool moved = !has_anchor_;
  const std::size_t n = frame->marker_count < kMaxMarkers ? frame->marker_count : kMaxMarkers;
  for (std::size_t i = 0; i < n && !moved; ++i) {
    if (!frame->valid[i] || !anchor_.valid[i]) continue;
    moved = static_cast<double>((frame->position_mm[i] - anchor_.position_mm[i]).squaredNorm()) >= motion_mm_sq_;
  }
  if (moved) {
    anchor_ = *frame;
    has_anchor_ = true;
  }
  v.moving = moved;
  return v;
}

}  // namespace kata
