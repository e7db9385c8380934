#pragma once
// What an installation sets for its kiosk (docs/kiosk.md): which motions a visitor
// calibrates, the timers, and the rule that says a calibration is too poor to use.
// The integrator maps every field to a command-line and TOML key of the same name.
// Times in seconds of the loop clock; validated against the installation's tables.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/tables/tables.hpp"

namespace kata {

struct KioskOptions {
  // The button (or kStartSession) in ATTRACT: true, PLAY at once on the installation's
  // tables (pooled from many people, they fit a visitor nobody recorded), and the
  // button in PLAY starts a calibration that refines them for the visitor (CALIBRATE,
  // then PLAY on the visitor's tables); false, every session calibrates first.
  bool play_first = true;
  // Indices into the installation tables' motions, in the order a visitor calibrates
  // them (distinct, 1..kMaxMotions). Empty: every motion of the tables, in order.
  std::vector<std::uint16_t> session_motions;
  // Before each calibration motion the actor's first frame is held this long, so the
  // visitor can take the starting pose (nothing is recorded meanwhile).
  double get_ready_s = 1.0;
  // The longest reaction lag considered (the sync pairing's bound, as
  // TrainingParams::max_lag_s): each motion is recorded for its actor frames plus this
  // long, the actor's last frame held at the end.
  double max_lag_s = 0.6;
  // CALIBRATE -> ATTRACT after this long with no one moving in view (the visitor left).
  double calibration_absence_s = 5.0;
  // PLAY -> ATTRACT after this long with no one moving in view.
  double play_absence_s = 10.0;
  // A trainer that has not delivered after this long: PLAY with the default tables.
  double training_timeout_s = 10.0;
  // Movement: some marker at least this far (mm) from where it was at the last
  // movement. Larger than sensor noise (a few mm), smaller than any deliberate move.
  double presence_motion_mm = 20.0;
  // The visitor's tables are used only when every primitive's R^2 (full regression, on
  // the visitor's own pairs) is at least this; the paper reports >= 0.95 on careful
  // imitations, a kiosk visitor imitates once, so the floor is lower.
  double min_r2 = 0.8;
  // ... and when at least this fraction of each motion's recorded frames is valid (every
  // root marker and at least half of the markers seen).
  double min_valid_fraction = 0.6;
};

// The kiosk's numbers and the ranges they must lie in: the one list that
// kiosk_options_problem checks and that kata run's --kiosk-* options validate with (so a
// configuration file's bad values are each reported at their line).
struct KioskNumber {
  const char* field;  // the KioskOptions field, also the key in a configuration's [kiosk]
  double KioskOptions::*member;
  double low, high;
  bool above_low;    // (low, high] instead of [low, high]
  const char* unit;  // "s", "mm", or "" for a ratio
  const char* what;  // what it sets, as the command line's --help says
};
std::span<const KioskNumber> kiosk_numbers();

// The motions a session calibrates (session_motions, or every motion when empty).
std::vector<std::uint16_t> session_motion_list(const KioskOptions& options, const Tables& tables);

// "" when options suit tables, else the first problem, naming the field
// ("min_r2: 1.5 is outside [0, 1]").
std::string kiosk_options_problem(const KioskOptions& options, const Tables& tables);

// Throws std::invalid_argument with kiosk_options_problem's message when it is not "".
void validate_kiosk_options(const KioskOptions& options, const Tables& tables);

}  // namespace kata
