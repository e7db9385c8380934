#include "engine/kiosk/kiosk_options.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace kata {

namespace {

std::string number(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// A duration that must be finite and within [low, high] seconds.
std::string seconds_problem(const char* field, double value, double low, double high) {
  if (!std::isfinite(value) || value < low || value > high) {
    return std::string(field) + ": " + number(value) + " s is outside [" + number(low) + ", " + number(high) + "] s";
  }
  return "";
}

}  // namespace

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
  for (const std::string& p : {seconds_problem("get_ready_s", options.get_ready_s, 0.0, 60.0),
                               seconds_problem("max_lag_s", options.max_lag_s, 0.0, 5.0),
                               seconds_problem("calibration_absence_s", options.calibration_absence_s, 0.1, 3600.0),
                               seconds_problem("play_absence_s", options.play_absence_s, 0.1, 86400.0),
                               seconds_problem("training_timeout_s", options.training_timeout_s, 0.1, 3600.0)}) {
    if (!p.empty()) return p;
  }
  if (!std::isfinite(options.presence_motion_mm) || options.presence_motion_mm <= 0.0 ||
      options.presence_motion_mm > 1000.0) {
    return "presence_motion_mm: " + number(options.presence_motion_mm) + " mm is outside (0, 1000] mm";
  }
  if (!std::isfinite(options.min_r2) || options.min_r2 < 0.0 || options.min_r2 > 1.0) {
    return "min_r2: " + number(options.min_r2) + " is outside [0, 1]";
  }
  if (!std::isfinite(options.min_valid_fraction) || options.min_valid_fraction < 0.0 ||
      options.min_valid_fraction > 1.0) {
    return "min_valid_fraction: " + number(options.min_valid_fraction) + " is outside [0, 1]";
  }
  return "";
}

void validate_kiosk_options(const KioskOptions& options, const Tables& tables) {
  if (const std::string problem = kiosk_options_problem(options, tables); !problem.empty()) {
    throw std::invalid_argument("kiosk options: " + problem);
  }
}

}  // namespace kata
