#pragma once
// A visitor's calibration, between the control thread and a trainer thread
// (docs/kiosk.md, "Swap protocol"). The control thread records the visitor's frames
// into buffers allocated here at construction, asks for training, and later swaps in
// the FrameStep of the visitor's tables; the trainer thread (run(), created by the
// caller: engine/ creates no thread) copies the recordings out, trains with the sync
// protocol (kata::train, PairingProtocol::kSync) and builds the tables and FrameStep
// in one of two slots.
//
// Threads: the methods marked "control" are called from one thread (the control
// thread) and never allocate, throw, lock or block; run()/train_pending() from one
// other thread (they allocate); request_stop(), status getters from any thread.
//
// The hand-over, all with atomics (no lock anywhere):
//  - Recordings: job_ is kIdle, kRequested (control published the buffers: release),
//    kCopying (the trainer won the CAS kRequested -> kCopying and is reading them) or
//    kTraining (the trainer copied them: the buffers are the control thread's again).
//    The control thread writes the buffers only when recordings_free() (job_ is kIdle
//    or kTraining); it may cancel a job still kRequested (CAS kRequested -> kIdle).
//  - Slots: two, each {Tables, FrameStep}, with a state: kFree, kFilling (trainer),
//    kReady (published with release, carrying its session generation), kInUse (control
//    took it with CAS kReady -> kInUse). The trainer fills only a slot it won by CAS
//    from kFree or from kReady (a stale result nobody took); it never touches a kInUse
//    slot, and the control thread holds at most one, so a slot is always available.
//    The control thread gives a slot back with release() (store kFree); the trainer
//    destroys the old contents when it next fills that slot, so the control thread
//    never frees memory either.
//  - Result: result_ packs {generation, slot, outcome}, stored with release after the
//    slot is kReady; the control thread polls it (acquire) for its own generation.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/frame.hpp"
#include "engine/core/recording.hpp"
#include "engine/kiosk/kiosk_options.hpp"
#include "engine/ports/clock.hpp"
#include "engine/runtime/frame_step.hpp"
#include "engine/tables/tables.hpp"

namespace kata {

// How a visitor's calibration ended (KioskStatus::outcome).
enum class CalibrationOutcome : std::uint8_t {
  kNone = 0,                    // no calibration yet
  kInProgress = 1,              // recording or training
  kVisitorTables = 2,           // the visitor's tables are in use
  kFallbackPoorFit = 3,         // some primitive's R^2 below KioskOptions::min_r2: default tables
  kFallbackTooFewFrames = 4,    // a motion with fewer valid frames than min_valid_fraction: default tables
  kFallbackTrainingFailed = 5,  // training refused the recordings (no alignment, no regression): default tables
  kFallbackTimedOut = 6,        // the trainer did not deliver within training_timeout_s: default tables
  kAbandoned = 7,               // the session ended before the calibration did
};
const char* describe(CalibrationOutcome outcome) noexcept;
bool is_fallback(CalibrationOutcome outcome) noexcept;

struct CalibrationResult {
  bool ready = false;  // the trainer finished this generation's job
  CalibrationOutcome outcome = CalibrationOutcome::kNone;
  int slot = -1;  // with kVisitorTables: the slot to take()
};

class CalibrationTrainer {
 public:
  // installation: the default tables (outlive the trainer); its session motions' actor
  // recordings are rebuilt from them here. Throws std::invalid_argument for options
  // that do not suit the tables (validate_kiosk_options). Allocates everything the
  // control thread will use.
  CalibrationTrainer(const Tables& installation, const KioskOptions& options, const FrameStepParams& step_params);
  ~CalibrationTrainer();
  CalibrationTrainer(const CalibrationTrainer&) = delete;
  CalibrationTrainer& operator=(const CalibrationTrainer&) = delete;

  // ---- fixed at construction, any thread
  std::size_t session_motions() const noexcept { return session_.size(); }
  std::uint16_t session_motion(std::size_t index) const noexcept { return session_[index]; }  // installation motion id
  std::size_t recording_capacity(std::size_t index) const noexcept { return capacity_[index]; }  // frames
  int lag_frames() const noexcept { return lag_frames_; }

  // ---- control thread
  bool recordings_free() const noexcept;
  // Starts the recording of session motion `index` (every frame slot invalid until written).
  void begin_recording(std::size_t index) noexcept;
  // Stores `frame` as recording frame `at` (0-based, at the tables' rate); frames out of
  // capacity or of another marker count are ignored. Requires recordings_free().
  void record(std::size_t index, std::size_t at, const Frame& frame) noexcept;
  // Frames recorded so far that are valid (every root marker, half of the markers).
  std::size_t valid_frames(std::size_t index) const noexcept { return valid_[index]; }
  // Publishes the recordings for training as session `generation` (> 0). False when a
  // job is still being copied (then nothing changes).
  bool request_training(std::uint32_t generation) noexcept;
  // Withdraws a request the trainer has not picked up yet (a new session needs the buffers).
  void cancel_pending() noexcept;
  CalibrationResult poll(std::uint32_t generation) const noexcept;
  // CAS kReady -> kInUse of a slot that poll() named; null when it is no longer this
  // generation's (the trainer reclaimed it).
  FrameStep* take(int slot, std::uint32_t generation) noexcept;
  void release(int slot) noexcept;

  // ---- trainer thread
  // Polls for a job every poll_interval_us (sleeping on `clock`, the loop's), trains
  // it, until request_stop().
  void run(Clock& clock, unsigned poll_interval_us = 1000);
  // Trains the pending job, if any; true when there was one.
  bool train_pending();
  // The last training's problem in words ("" after a success); trainer thread only.
  const std::string& last_problem() const noexcept { return last_problem_; }

  // ---- any thread
  void request_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  // The smallest primitive R^2 of the last training, NaN when none finished.
  float last_min_r2() const noexcept { return last_min_r2_.load(std::memory_order_relaxed); }
  std::uint64_t trainings() const noexcept { return trainings_.load(std::memory_order_relaxed); }
  // The visitor tables of a slot (tests, reports): valid while the caller knows the
  // slot is kInUse and stays so.
  const Tables& slot_tables(int slot) const noexcept;

 private:
  enum JobState : std::uint8_t { kIdle, kRequested, kCopying, kTraining };
  enum SlotState : std::uint8_t { kFree, kFilling, kReady, kInUse };
  struct Slot {
    Tables tables;
    std::unique_ptr<FrameStep> step;
    std::atomic<std::uint8_t> state{kFree};
    std::atomic<std::uint32_t> generation{0};
  };
  static std::uint64_t pack(std::uint32_t generation, int slot, CalibrationOutcome outcome) noexcept {
    return (static_cast<std::uint64_t>(generation) << 16) | (static_cast<std::uint64_t>(slot + 1) << 8) |
           static_cast<std::uint64_t>(outcome);
  }
  void publish(std::uint32_t generation, int slot, CalibrationOutcome outcome, float min_r2) noexcept;
  int claim_slot() noexcept;

  const Tables& installation_;
  KioskOptions options_;
  FrameStepParams step_params_;
  std::vector<std::uint16_t> session_;
  std::vector<Recording> actors_;  // per session motion, rebuilt from the tables
  int lag_frames_ = 0;
  std::size_t markers_ = 0;
  std::vector<std::uint16_t> root_markers_;

  // Recording buffers: session motion i's frames at [offset_[i] + f] * markers_ + m.
  std::vector<std::size_t> capacity_, offset_, filled_, valid_;
  std::vector<Vec3f> positions_;
  std::vector<std::uint8_t> marker_valid_;

  std::atomic<std::uint8_t> job_{kIdle};
  std::atomic<std::uint32_t> job_generation_{0};
  std::atomic<std::uint64_t> result_{0};
  Slot slots_[2];

  std::atomic<bool> stop_{false};
  std::atomic<float> last_min_r2_;
  std::atomic<std::uint64_t> trainings_{0};
  std::string last_problem_;  // trainer thread
};

}  // namespace kata
