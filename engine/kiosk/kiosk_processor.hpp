#pragma once
// The kiosk as the control loop's PeriodProcessor (docs/kiosk.md): ATTRACT plays the
// actor's motions in a loop, CALIBRATE plays each session motion and records the
// visitor, PLAY runs the frame step on the visitor's tables (or the installation's, as
// the fallback), all on the loop clock. The modes are KioskMachine's; the recording,
// training and table swap are CalibrationTrainer's.
//
// Poses: ATTRACT and CALIBRATE send the actor's frames with kPoseValid | kPoseDemo
// (motion = installation motion id, actor_frame at the tables' rate, primitive = the
// one containing the frame or kNoMotion, estimate = its objective or 0). PLAY sends the
// frame step's output as StepProcessor does (a period without a frame repeats the last
// pose flagged kPoseNoInput); motion ids are always the installation's (the visitor's
// tables hold the session motions only, mapped back), and actor frames index the same
// actor recordings. Primitive ids in PLAY are those of the tables in use (the visitor's
// tables re-segment the same actor with the same parameters). PLAY also runs a
// MoveDetector over the tables in use and sends its events as StepProcessor does (at
// most one per period, after the pose); their motion ids are the installation's too.
// ATTRACT and CALIBRATE send no events. The detector is built at construction, rebound
// (no allocation) whenever the tables in use change, and reset when PLAY begins.
//
// Threads: process() on the control thread (no allocation, exception, lock or block);
// commands() is the producer end for exactly one other thread; status() from any thread.
#include <atomic>
#include <cstdint>

#include "engine/kiosk/calibration_trainer.hpp"
#include "engine/kiosk/kiosk_machine.hpp"
#include "engine/kiosk/kiosk_options.hpp"
#include "engine/loop/counters.hpp"
#include "engine/loop/period_processor.hpp"
#include "engine/loop/spsc_queue.hpp"
#include "engine/protocol/kiosk_command.hpp"
#include "engine/runtime/frame_step.hpp"
#include "engine/runtime/move_detector.hpp"

namespace kata {

// A snapshot of the kiosk's status; each field read atomically (not all at one instant).
// What the control thread counted since the kiosk started (each only grows).
struct KioskCounts {
  std::uint64_t sessions = 0;          // sessions started
  std::uint64_t swaps = 0;             // visitor tables swapped in
  std::uint64_t fallbacks = 0;         // sessions that played on the default tables
  std::uint64_t absence_timeouts = 0;  // returns to ATTRACT because no one was in view
  std::uint64_t ignored_starts = 0;    // start requests outside ATTRACT
  std::uint64_t commands = 0;          // commands taken from the queue
  std::uint64_t bad_commands = 0;      // queue entries that are no KioskCommand
};

struct KioskStatus {
  KioskMode mode = KioskMode::kAttract;
  CalibrationPhase phase = CalibrationPhase::kNone;
  std::uint16_t calibration_index = 0;  // the session motion being calibrated
  std::int64_t phase_start_ns = 0;      // loop clock: when the mode or phase began
  std::int64_t last_presence_ns = 0;    // loop clock: someone last moved in view (the absence timers' origin)
  CalibrationOutcome outcome = CalibrationOutcome::kNone;  // of the latest session
  AttractReason last_attract_reason = AttractReason::kNone;
  bool visitor_tables = false;  // PLAY uses the visitor's tables (else the installation's)
  float last_min_r2 = 0.0f;     // the latest training's smallest primitive R^2 (NaN: none)
  std::uint32_t session = 0;    // session generation, +1 per session started
  KioskCounts counts;
};
const char* describe(const KioskStatus& status) noexcept;  // the outcome's words

class KioskProcessor final : public PeriodProcessor {
 public:
  // installation: the default tables, outliving the processor (as does trainer, built
  // on the same tables and options). start_ns: the loop clock now (ATTRACT begins).
  // Allocates the default FrameStep, the move detector and the command queue; throws
  // std::invalid_argument for bad options (naming the field) or move parameters.
  KioskProcessor(const Tables& installation, const KioskOptions& options, const FrameStepParams& step_params,
                 CalibrationTrainer& trainer, std::int64_t start_ns, std::size_t command_capacity = 16,
                 const MoveDetectorParams& moves = {});

  void process(const PeriodInput& in, PeriodResult& out) noexcept override;

  SpscQueue<KioskCommand>& commands() noexcept { return commands_; }
  const MoveDetector& move_detector() const noexcept { return detector_; }  // control thread only
  KioskStatus status() const noexcept;

 private:
  void handle(const KioskUpdate& u, std::int64_t now) noexcept;
  void enter_attract() noexcept;
  void finish_calibration(CalibrationOutcome outcome) noexcept;
  void demo_pose(std::uint16_t motion, std::uint32_t frame, const PeriodInput& in, PoseOutput& out) const noexcept;
  void attract_pose(const PeriodInput& in, PoseOutput& out) const noexcept;
  void play_period(const PeriodInput& in, PeriodResult& out) noexcept;
  void use_step(FrameStep* step, bool visitor) noexcept;
  std::uint32_t frames_since(std::int64_t since_ns, std::int64_t now_ns) const noexcept;
  void publish_status() noexcept;

  const Tables& installation_;
  KioskOptions options_;
  CalibrationTrainer& trainer_;
  FrameStep default_step_;
  MoveDetector detector_;  // bound to active_step_'s tables
  SpscQueue<KioskCommand> commands_;
  KioskMachine machine_;
  PresenceDetector presence_;
  std::uint64_t attract_cycle_frames_ = 0;

  // Control thread's own state.
  FrameStep* active_step_ = nullptr;
  bool active_is_visitor_ = false;
  int visitor_slot_ = -1;
  bool calibration_decided_ = false;
  bool training_requested_ = false;
  std::uint32_t generation_ = 0;
  std::int64_t attract_start_ns_ = 0;
  PoseOutput last_pose_{};

  // Published for status(), written by the control thread only.
  std::atomic<std::uint8_t> mode_{0}, phase_{0}, outcome_{0}, attract_reason_{0};
  std::atomic<std::uint16_t> calibration_index_{0};
  std::atomic<std::int64_t> phase_start_ns_{0}, last_presence_ns_{0};
  std::atomic<bool> visitor_tables_{false};
  std::atomic<std::uint32_t> session_{0};
  CountsOf<KioskCounts> counts_;
};

}  // namespace kata
