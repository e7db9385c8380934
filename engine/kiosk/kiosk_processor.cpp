#include "engine/kiosk/kiosk_processor.hpp"

#include <cmath>
#include <stdexcept>

namespace kata {

namespace {

std::int64_t seconds_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

KioskTimings timings_for(const Tables& tables, const KioskOptions& options) {
  validate_kiosk_options(options, tables);
  const std::vector<std::uint16_t> session = session_motion_list(options, tables);
  KioskTimings t;
  t.motions = session.size();
  const auto lag = static_cast<double>(std::lround(options.max_lag_s * tables.rate_hz));
  for (std::size_t i = 0; i < session.size(); ++i) {
    t.recording_ns[i] = seconds_ns((tables.motions[session[i]].actor_frames + lag) / tables.rate_hz);
  }
  t.get_ready_ns = seconds_ns(options.get_ready_s);
  t.calibration_absence_ns = seconds_ns(options.calibration_absence_s);
  t.play_absence_ns = seconds_ns(options.play_absence_s);
  t.training_timeout_ns = seconds_ns(options.training_timeout_s);
  t.play_first = options.play_first;
  return t;
}

}  // namespace

const char* describe(const KioskStatus& status) noexcept { return describe(status.outcome); }

KioskProcessor::KioskProcessor(const Tables& installation, const KioskOptions& options,
                               const FrameStepParams& step_params, CalibrationTrainer& trainer, std::int64_t start_ns,
                               std::size_t command_capacity, const MoveDetectorParams& moves)
    : installation_(installation),
      options_(options),
      trainer_(trainer),
      default_step_(installation, step_params),
      detector_(installation, moves),
      commands_(command_capacity),
      machine_(timings_for(installation, options), start_ns),
      presence_(options.presence_motion_mm),
      active_step_(&default_step_),
      attract_start_ns_(start_ns) {
  if (trainer.session_motions() != session_motion_list(options, installation).size()) {
    throw std::invalid_argument("KioskProcessor: the trainer was built for another session");
  }
  for (const MotionTable& m : installation.motions) attract_cycle_frames_ += m.actor_frames;
  phase_start_ns_.store(start_ns, std::memory_order_relaxed);
}

std::uint32_t KioskProcessor::frames_since(std::int64_t since_ns, std::int64_t now_ns) const noexcept {
  if (now_ns <= since_ns) return 0;
  const double frames = static_cast<double>(now_ns - since_ns) * 1e-9 * installation_.rate_hz;
  return frames >= 4e9 ? 0xFFFFFFFFu : static_cast<std::uint32_t>(frames);
}

void KioskProcessor::demo_pose(std::uint16_t motion, std::uint32_t frame, const PeriodInput& in,
                               PoseOutput& out) const noexcept {
  const MotionTable& m = installation_.motions[motion];
  if (frame >= m.actor_frames) frame = m.actor_frames - 1;
  out = PoseOutput{};
  out.motion = motion;
  out.actor_frame = frame;
  for (std::size_t p = 0; p < m.primitives.size(); ++p) {
    const PrimitiveTable& prim = m.primitives[p];
    if (frame >= prim.actor_start && frame < prim.actor_end) {
      out.primitive = static_cast<std::uint16_t>(p);
      out.estimate = prim.objective[frame - prim.actor_start];
      break;
    }
  }
  out.flags = kPoseValid | kPoseDemo;
  out.capture_time_ns = in.frame != nullptr ? in.frame->capture_time_ns : in.now_ns;
  out.input_sequence = in.frame != nullptr ? in.frame->sequence : 0;
}

void KioskProcessor::attract_pose(const PeriodInput& in, PoseOutput& out) const noexcept {
  std::uint64_t f = frames_since(attract_start_ns_, in.now_ns) % attract_cycle_frames_;
  std::uint16_t motion = 0;
  while (motion + 1u < installation_.motions.size() && f >= installation_.motions[motion].actor_frames) {
    f -= installation_.motions[motion].actor_frames;
    ++motion;
  }
  demo_pose(motion, static_cast<std::uint32_t>(f), in, out);
}

void KioskProcessor::play_period(const PeriodInput& in, PeriodResult& out) noexcept {
  step_user_period(*active_step_, detector_, in.frame, last_pose_, out);
  // The visitor's tables hold the session motions only: report the installation's ids
  // (last_pose_ keeps the tables' own, so a held pose is mapped the same way).
  if (!active_is_visitor_) return;
  if (out.pose.motion != kNoMotion && out.pose.motion < trainer_.session_motions()) {
    out.pose.motion = trainer_.session_motion(out.pose.motion);
  }
  if (out.has_event && out.event.motion < trainer_.session_motions()) {
    out.event.motion = trainer_.session_motion(out.event.motion);
  }
}

void KioskProcessor::use_step(FrameStep* step, bool visitor) noexcept {
  active_step_ = step;
  active_is_visitor_ = visitor;
  // Before a visitor slot is released (the trainer may destroy its tables) and when
  // another is taken: the detector never reads tables that are not in use.
  detector_.rebind(step->tables());
}

void KioskProcessor::enter_attract() noexcept {
  trainer_.cancel_pending();
  const int released = visitor_slot_;
  use_step(&default_step_, false);
  if (released >= 0) trainer_.release(released);
  visitor_slot_ = -1;
  presence_.reset();
}

void KioskProcessor::finish_calibration(CalibrationOutcome outcome) noexcept {
  calibration_decided_ = true;
  outcome_.store(static_cast<std::uint8_t>(outcome), std::memory_order_relaxed);
  if (outcome != CalibrationOutcome::kVisitorTables) {
    counts_.bump(&KioskCounts::fallbacks);
    use_step(&default_step_, false);
  }
}

void KioskProcessor::handle(const KioskUpdate& u, std::int64_t now) noexcept {
  if (u.events & kEventStartIgnored) counts_.bump(&KioskCounts::ignored_starts);
  if (u.events & kEventSessionStarted) {
    ++generation_;
    enter_attract();  // a clean slate: default step, no slot, no pending job
    calibration_decided_ = false;
    training_requested_ = false;
    counts_.bump(&KioskCounts::sessions);
    outcome_.store(static_cast<std::uint8_t>(CalibrationOutcome::kInProgress), std::memory_order_relaxed);
  }
  if (u.events & kEventRecordingStarted) trainer_.begin_recording(machine_.calibration_index());
  if (u.events & kEventAllRecorded) {
    for (std::size_t i = 0; i < trainer_.session_motions(); ++i) {
      const double needed = options_.min_valid_fraction * static_cast<double>(trainer_.recording_capacity(i));
      if (static_cast<double>(trainer_.valid_frames(i)) < needed) {
        finish_calibration(CalibrationOutcome::kFallbackTooFewFrames);
        break;
      }
    }
  }
  if (u.events & kEventTrainingTimedOut) {
    trainer_.cancel_pending();
    finish_calibration(CalibrationOutcome::kFallbackTimedOut);
  }
  if (u.events & kEventPlayAtOnce) {
    // No calibration for this visitor (yet): the latest outcome was someone else's.
    outcome_.store(static_cast<std::uint8_t>(CalibrationOutcome::kNone), std::memory_order_relaxed);
  }
  if (u.events & kEventEnteredPlay) {
    active_step_->reset();  // a new user: body size and recognition history start again
    detector_.reset();      // ... and no move under way
    last_pose_ = PoseOutput{};
  }
  if (u.events & kEventEnteredAttract) {
    if (!calibration_decided_ && generation_ != 0) {
      calibration_decided_ = true;
      outcome_.store(static_cast<std::uint8_t>(CalibrationOutcome::kAbandoned), std::memory_order_relaxed);
    }
    enter_attract();
    attract_start_ns_ = now;
    attract_reason_.store(static_cast<std::uint8_t>(u.attract_reason), std::memory_order_relaxed);
    if (u.attract_reason == AttractReason::kCalibrationAbsence || u.attract_reason == AttractReason::kPlayAbsence) {
      counts_.bump(&KioskCounts::absence_timeouts);
    }
  }
}

void KioskProcessor::process(const PeriodInput& in, PeriodResult& out) noexcept {
  KioskSignals s;
  s.now_ns = in.now_ns;
  s.start_requested = in.button_pressed;
  KioskCommand command{};
  while (commands_.try_pop(command)) {
    counts_.bump(&KioskCounts::commands);
    if (command == KioskCommand::kStartSession) {
      s.start_requested = true;
    } else if (command == KioskCommand::kAttract) {
      s.attract_requested = true;
    } else {
      counts_.bump(&KioskCounts::bad_commands);
    }
  }
  const PresenceDetector::Verdict seen = presence_.update(in.frame);
  s.person_moving = seen.moving;
  s.person_in_view = seen.in_view;

  // The hand-over, at this frame boundary: ask for training once every motion is
  // recorded; take the visitor's tables as soon as the trainer published them.
  if (machine_.phase() == CalibrationPhase::kTraining && !calibration_decided_) {
    if (!training_requested_) training_requested_ = trainer_.request_training(generation_);
    const CalibrationResult r = training_requested_ ? trainer_.poll(generation_) : CalibrationResult{};
    if (r.ready) {
      FrameStep* visitor =
          r.outcome == CalibrationOutcome::kVisitorTables ? trainer_.take(r.slot, generation_) : nullptr;
      if (visitor != nullptr) {
        use_step(visitor, true);
        visitor_slot_ = r.slot;
        counts_.bump(&KioskCounts::swaps);
        finish_calibration(CalibrationOutcome::kVisitorTables);
      } else {
        finish_calibration(r.outcome == CalibrationOutcome::kVisitorTables ? CalibrationOutcome::kFallbackTrainingFailed
                                                                           : r.outcome);
      }
    }
  }
  s.recording_ready = trainer_.recordings_free();
  s.training_finished = calibration_decided_;

  handle(machine_.update(s), in.now_ns);

  switch (machine_.mode()) {
    case KioskMode::kAttract: attract_pose(in, out.pose); break;
    case KioskMode::kCalibrate: {
      const std::size_t index = machine_.calibration_index();
      const std::uint16_t motion = trainer_.session_motion(index);
      switch (machine_.phase()) {
        case CalibrationPhase::kRecording: {
          if (in.frame != nullptr && in.frame->capture_time_ns + 1 >= machine_.phase_start_ns()) {
            const double at = std::round(static_cast<double>(in.frame->capture_time_ns - machine_.phase_start_ns()) *
                                         1e-9 * installation_.rate_hz);
            trainer_.record(index, static_cast<std::size_t>(at < 0 ? 0 : at), *in.frame);
          }
          demo_pose(motion, frames_since(machine_.phase_start_ns(), in.now_ns), in, out.pose);
          break;
        }
        case CalibrationPhase::kTraining:
          demo_pose(motion, 0xFFFFFFFFu, in, out.pose);  // the last motion's last frame, held
          break;
        default:
          demo_pose(motion, 0, in, out.pose);  // get ready: the starting pose
          break;
      }
      break;
    }
    case KioskMode::kPlay: play_period(in, out); break;
  }
  publish_status();
}

void KioskProcessor::publish_status() noexcept {
  mode_.store(static_cast<std::uint8_t>(machine_.mode()), std::memory_order_relaxed);
  phase_.store(static_cast<std::uint8_t>(machine_.phase()), std::memory_order_relaxed);
  calibration_index_.store(static_cast<std::uint16_t>(machine_.calibration_index()), std::memory_order_relaxed);
  phase_start_ns_.store(machine_.phase_start_ns(), std::memory_order_relaxed);
  last_presence_ns_.store(machine_.last_presence_ns(), std::memory_order_relaxed);
  visitor_tables_.store(active_is_visitor_, std::memory_order_relaxed);
  session_.store(generation_, std::memory_order_release);
}

KioskStatus KioskProcessor::status() const noexcept {
  KioskStatus s;
  s.session = session_.load(std::memory_order_acquire);
  s.mode = static_cast<KioskMode>(mode_.load(std::memory_order_relaxed));
  s.phase = static_cast<CalibrationPhase>(phase_.load(std::memory_order_relaxed));
  s.calibration_index = calibration_index_.load(std::memory_order_relaxed);
  s.phase_start_ns = phase_start_ns_.load(std::memory_order_relaxed);
  s.last_presence_ns = last_presence_ns_.load(std::memory_order_relaxed);
  s.outcome = static_cast<CalibrationOutcome>(outcome_.load(std::memory_order_relaxed));
  s.last_attract_reason = static_cast<AttractReason>(attract_reason_.load(std::memory_order_relaxed));
  s.visitor_tables = visitor_tables_.load(std::memory_order_relaxed);
  s.last_min_r2 = trainer_.last_min_r2();
  s.counts = counts_.snapshot();
  return s;
}

}  // namespace kata
