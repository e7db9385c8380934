#pragma once
// The kiosk's modes as a pure state machine (docs/kiosk.md): no I/O, no clock of its
// own, no allocation. KioskProcessor feeds it one KioskSignals per control period and
// acts on the events it returns; tests drive it directly.
//
//   play_first (the default):
//     ATTRACT --start--> PLAY (the installation's tables)
//     PLAY --start--> CALIBRATE (refining them for the visitor)
//   else:
//     ATTRACT --start--> CALIBRATE
//   CALIBRATE (per session motion: GET_READY -> RECORDING; then TRAINING)
//   CALIBRATE --training finished or timed out--> PLAY (the visitor's tables, or the installation's)
//   CALIBRATE --no one moving for calibration_absence_s, or kAttract--> ATTRACT
//   PLAY --no one moving for play_absence_s, or kAttract--> ATTRACT
// Any other start request is ignored (and reported as such).
#include <array>
#include <cstddef>
#include <cstdint>

#include "engine/core/frame.hpp"
#include "engine/tables/tables.hpp"

namespace kata {

enum class KioskMode : std::uint8_t { kAttract = 0, kCalibrate = 1, kPlay = 2 };
enum class CalibrationPhase : std::uint8_t {
  kNone = 0,       // not calibrating
  kGetReady = 1,   // the actor's first frame held; nothing recorded
  kRecording = 2,  // the actor's motion playing, the visitor's frames recorded
  kTraining = 3,   // every motion recorded; waiting for the trainer
};

const char* describe(KioskMode mode) noexcept;
const char* describe(CalibrationPhase phase) noexcept;

struct KioskSignals {
  std::int64_t now_ns = 0;
  bool start_requested = false;    // button edge or KioskCommand::kStartSession
  bool attract_requested = false;  // KioskCommand::kAttract
  bool person_moving = false;      // PresenceDetector: someone in view moved this period
  bool person_in_view = false;     // PresenceDetector: some marker valid this period
  bool recording_ready = false;    // the recording buffers may be written (the trainer holds none)
  bool training_finished = false;  // this session's calibration is decided (tables or fallback)
};

// Bits of KioskUpdate::events: what happened in this update, in this order.
enum KioskEvent : std::uint16_t {
  kEventSessionStarted = 1u << 0,    // ATTRACT -> CALIBRATE
  kEventRecordingStarted = 1u << 1,  // calibration_index()'s recording begins now
  kEventRecordingEnded = 1u << 2,    // the recording of `ended_index` is complete
  kEventAllRecorded = 1u << 3,       // -> TRAINING: hand the recordings to the trainer
  kEventTrainingTimedOut = 1u << 4,  // TRAINING gave up waiting: PLAY with the default tables
  kEventEnteredPlay = 1u << 5,       // -> PLAY
  kEventEnteredAttract = 1u << 6,    // -> ATTRACT (see `attract_reason`)
  kEventStartIgnored = 1u << 7,      // a start request the mode does not take
  kEventPlayAtOnce = 1u << 8,        // with kEventEnteredPlay: ATTRACT -> PLAY, no calibration (play_first)
};

enum class AttractReason : std::uint8_t {
  kNone = 0,
  kCommand = 1,             // KioskCommand::kAttract
  kCalibrationAbsence = 2,  // no one moving in view during CALIBRATE
  kPlayAbsence = 3,         // no one moving in view during PLAY
};
const char* describe(AttractReason reason) noexcept;

struct KioskUpdate {
  std::uint16_t events = 0;
  std::size_t ended_index = 0;  // with kEventRecordingEnded
  AttractReason attract_reason = AttractReason::kNone;
};

struct KioskTimings {
  std::size_t motions = 0;                               // session motions, 1..kMaxMotions
  std::array<std::int64_t, kMaxMotions> recording_ns{};  // per session motion: actor frames + lag
  std::int64_t get_ready_ns = 0;
  std::int64_t calibration_absence_ns = 0;
  std::int64_t play_absence_ns = 0;
  std::int64_t training_timeout_ns = 0;
  bool play_first = false;  // KioskOptions::play_first
};

class KioskMachine {
 public:
  // Starts in ATTRACT at start_ns. timings.motions must be 1..kMaxMotions.
  KioskMachine(const KioskTimings& timings, std::int64_t start_ns) noexcept;

  KioskUpdate update(const KioskSignals& signals) noexcept;

  KioskMode mode() const noexcept { return mode_; }
  CalibrationPhase phase() const noexcept { return phase_; }
  std::size_t calibration_index() const noexcept { return index_; }         // the session motion being calibrated
  std::int64_t phase_start_ns() const noexcept { return phase_start_ns_; }  // when the mode or phase began
  std::int64_t last_presence_ns() const noexcept { return last_presence_ns_; }

 private:
  void enter_attract(std::int64_t now, AttractReason reason, KioskUpdate& u) noexcept;

  KioskTimings timings_;
  KioskMode mode_ = KioskMode::kAttract;
  CalibrationPhase phase_ = CalibrationPhase::kNone;
  std::size_t index_ = 0;
  std::int64_t phase_start_ns_ = 0;
  std::int64_t last_presence_ns_ = 0;
};

// Is anyone there? A frame shows a person in view when some marker is valid; the person
// moved when some marker valid now and at the anchor is at least motion_mm from its
// anchor position, or when the view was empty before (someone stepped in). The anchor is
// the frame of the last movement. No allocation (the anchor is a Frame copy).
class PresenceDetector {
 public:
  explicit PresenceDetector(double motion_mm) noexcept : motion_mm_sq_(motion_mm * motion_mm) {}
  struct Verdict {
    bool in_view = false;
    bool moving = false;
  };
  // frame may be null (no frame this period: nothing seen, the anchor kept).
  Verdict update(const Frame* frame) noexcept;
  void reset() noexcept { has_anchor_ = false; }

 private:
  double motion_mm_sq_;
  Frame anchor_{};
  bool has_anchor_ = false;
};

}  // namespace kata
