#include "engine/kiosk/kiosk_options.hpp"

#include <cmath>
#include <stdexcept>

#include "engine/io/input_error.hpp"

namespace kata {

namespace {

constexpr KioskNumber kNumbers[] = {
    {"get_ready_s", &KioskOptions::get_ready_s, 0.0, 60.0, false, "s",
     "seconds the actor's first frame is held before each motion"},
    {"max_lag_s", &KioskOptions::max_lag_s, 0.0, 5.0, false, "s",
     "longest reaction lag (s): recorded after the actor ends"},
    {"calibration_absence_s", &KioskOptions::calibration_absence_s, 0.1, 3600.0, false, "s",
     "CALIBRATE -> ATTRACT after this many seconds with no one moving in view"},
    {"play_absence_s", &KioskOptions::play_absence_s, 0.1, 86400.0, false, "s",
     "PLAY -> ATTRACT after this many seconds with no one moving in view"},
    {"training_timeout_s", &KioskOptions::training_timeout_s, 0.1, 3600.0, false, "s",
     "seconds training may take before PLAY falls back to the default tables"},
    {"presence_motion_mm", &KioskOptions::presence_motion_mm, 0.0, 1000.0, true, "mm",
     "movement (mm) that counts as someone there"},
    {"min_r2", &KioskOptions::min_r2, 0.0, 1.0, false, "",
     "the visitor's tables are used only if every primitive's R^2 reaches this"},
    {"min_valid_fraction", &KioskOptions::min_valid_fraction, 0.0, 1.0, false, "",
     "... and this fraction of each motion's recorded frames is valid"},
};

// "min_r2: 1.5 is outside [0, 1]", "get_ready_s: 90 s is outside [0, 60] s"; "" inside.
std::string number_problem(const KioskNumber& n, double value) {
  const bool inside = std::isfinite(value) && (n.above_low ? value > n.low : value >= n.low) && value <= n.high;
  if (inside) return "";
  const std::string unit = *n.unit != '\0' ? std::string(" ") + n.unit : std::string();
  return std::string(n.field) + ": " + number_text(value) + unit + " is outside " + (n.above_low ? "(" : "[") +
         number_text(n.low) + ", " + number_text(n.high) + "]" + unit;
}

}  // namespace

std::span<const KioskNumber> kiosk_numbers() { return kNumbers; }

std::vector<std::uint16_t> session_motion_list(const KioskOptions& options, const Tables& tables) {
  if (!options.session_motions.empty()) return options.session_motions;
  std::vector<std::uint16_t> all;
  for (std::size_t m = 0; m < tables.motions.size(); ++m) all.push_back(static_cast<std::uint16_t>(m));
  return all;
}

std::string kiosk_options_problem(const KioskOptions& options, const Tables& tables) {
  if (options.session_motions.size() > kMaxMotions) {
    return "session_motions: " + std::to_string(options.session_motions.size()) + " motions, at most " +
           std::to_string(kMaxMotions);
  }
  for (std::size_t i = 0; i < options.session_motions.size(); ++i) {
    const std::uint16_t m = options.session_motions[i];
    if (m >= tables.motions.size()) {
      return "session_motions[" + std::to_string(i) + "]: motion " + std::to_string(m) +
             " does not exist (the tables have " + std::to_string(tables.motions.size()) + ")";
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (options.session_motions[j] == m) {
        return "session_motions[" + std::to_string(i) + "]: motion " + std::to_string(m) + " is listed twice";
      }
    }
  }
  for (const KioskNumber& n : kNumbers) {
    if (std::string p = number_problem(n, options.*n.member); !p.empty()) return p;
  }
  return "";
}

void validate_kiosk_options(const KioskOptions& options, const Tables& tables) {
  if (const std::string problem = kiosk_options_problem(options, tables); !problem.empty()) {
    throw std::invalid_argument("kiosk options: " + problem);
  }
}

}  // namespace kata
