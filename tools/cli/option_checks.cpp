#include "tools/cli/option_checks.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "engine/loop/periodic_timer.hpp"

namespace kata::cli {

namespace {

CLI::Validator number_check(double lo, double hi, bool lo_included) {
  const std::string range = (lo_included ? "[" : "(") + number_text(lo) + ", " + number_text(hi) + "]";
  return CLI::Validator(
      [lo, hi, lo_included, range](std::string& input) -> std::string {
        char* end = nullptr;
        const double value = std::strtod(input.c_str(), &end);
        const bool whole = !input.empty() && end != nullptr && *end == '\0';
        const bool inside = std::isfinite(value) && (lo_included ? value >= lo : value > lo) && value <= hi;
        if (whole && inside) return {};
        return "'" + input + "' is not a number in " + range;
      },
      "in " + range);
}

}  // namespace

CLI::Validator number_in(double lo, double hi) { return number_check(lo, hi, true); }
CLI::Validator number_above(double lo, double hi) { return number_check(lo, hi, false); }

CLI::Validator loop_rate() { return number_in(0.1, kMaxLoopRateHz); }

void check_output_folder(const std::string& option, const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::error_code error;
  if (dir.empty() || std::filesystem::is_directory(dir, error)) return;
  throw usage_error((option.empty() ? "" : option + " ") + path + ": no directory " + dir.string());
}

}  // namespace kata::cli
