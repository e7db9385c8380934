// LibgpiodGpio: the checks, the debouncing and the counts, whichever libgpiod API the
// build has (the calls are in gpiod_lines_v1.cpp or gpiod_lines_v2.cpp).
#include "hal/gpio/libgpiod_gpio.hpp"

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>

#include "hal/gpio/button_debouncer.hpp"
#include "hal/gpio/gpiod_lines.hpp"

namespace kata {

namespace {

unsigned parse_line_number(std::string_view text, std::string_view what, std::string_view spec) {
  unsigned value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || end != text.data() + text.size()) {
    throw GpioError("gpio spec '" + std::string(spec) + "': " + std::string(what) + " line '" + std::string(text) +
                    "' is not a line number");
  }
  return value;
}

}  // namespace

void throw_chip_cannot_open(const GpioConfig& config, int error) {
  throw GpioError("gpio chip '" + config.chip + "': cannot open (" + std::strerror(error != 0 ? error : ENODEV) + ")");
}

void throw_line_cannot_be_requested(const GpioConfig& config, unsigned offset, const char* role, int error) {
  throw GpioError("gpio chip '" + config.chip + "': cannot request " + role + " line " + std::to_string(offset) + " (" +
                  std::strerror(error) + ")");
}

GpioConfig parse_gpio_spec(std::string_view spec) {
  const std::size_t colon = spec.rfind(':');
  if (colon == std::string_view::npos || colon == 0) {
    throw GpioError("gpio spec '" + std::string(spec) + "': expected CHIP:BUTTON,LED,PIN");
  }
  GpioConfig config;
  config.chip = std::string(spec.substr(0, colon));
  std::string_view lines = spec.substr(colon + 1);
  const std::size_t first = lines.find(',');
  const std::size_t second = first == std::string_view::npos ? first : lines.find(',', first + 1);
  if (second == std::string_view::npos || lines.find(',', second + 1) != std::string_view::npos) {
    throw GpioError("gpio spec '" + std::string(spec) + "': expected three line numbers BUTTON,LED,PIN after ':'");
  }
  config.button_line = parse_line_number(lines.substr(0, first), "button", spec);
  config.led_line = parse_line_number(lines.substr(first + 1, second - first - 1), "LED", spec);
  config.latency_line = parse_line_number(lines.substr(second + 1), "latency pin", spec);
  return config;
}

struct LibgpiodGpio::Lines {
  Lines(const GpioConfig& config, Clock& clock) : clock(clock), debouncer(config.debounce_ns), gpiod(config) {}

  Clock& clock;
  ButtonDebouncer debouncer;
  GpiodLines gpiod;
  bool latency_level = false;
  // Two writers: the control thread (button, status LED) and the output thread (the
  // latency pin) both count write failures, so these are read-modify-writes, unlike
  // the one-writer counts of engine/loop/counters.hpp (a failure is rare: the locked
  // add costs nothing that matters).
  std::atomic<std::uint64_t> read_failures{0};
  std::atomic<std::uint64_t> write_failures{0};
};

namespace {

// The configuration is checked before the chip is opened: it is refused for what it
// says, whatever the machine has.
const GpioConfig& checked(const GpioConfig& config) {
  if (config.chip.empty()) throw GpioError("gpio: no chip given");
  if (config.button_line == config.led_line || config.button_line == config.latency_line ||
      config.led_line == config.latency_line) {
    throw GpioError("gpio chip '" + config.chip + "': button, LED and latency pin need three different lines (got " +
                    std::to_string(config.button_line) + ", " + std::to_string(config.led_line) + ", " +
                    std::to_string(config.latency_line) + ")");
  }
  return config;
}

}  // namespace

LibgpiodGpio::LibgpiodGpio(const GpioConfig& config, Clock& clock)
    : lines_(std::make_unique<Lines>(checked(config), clock)) {
  // Every offset is checked before any line is requested, so a wrong configuration
  // leaves the chip untouched.
  const unsigned line_count = lines_->gpiod.line_count();
  const auto check_offset = [&](unsigned offset, const char* role) {
    if (offset >= line_count) {
      throw GpioError("gpio chip '" + config.chip + "': " + role + " line " + std::to_string(offset) +
                      " does not exist (the chip has " + std::to_string(line_count) + " lines)");
    }
  };
  check_offset(config.button_line, "button");
  check_offset(config.led_line, "LED");
  check_offset(config.latency_line, "latency pin");
  lines_->gpiod.request_lines(config);
}

LibgpiodGpio::~LibgpiodGpio() = default;

bool LibgpiodGpio::button_pressed() noexcept {
  const int level = lines_->gpiod.read_button();  // active-low already applied
  if (level < 0) {
    lines_->read_failures.fetch_add(1, std::memory_order_relaxed);
    return lines_->debouncer.state();
  }
  return lines_->debouncer.update(level == 1, lines_->clock.now_ns());
}

void LibgpiodGpio::set_status_led(bool on) noexcept {
  if (!lines_->gpiod.write_led(on)) lines_->write_failures.fetch_add(1, std::memory_order_relaxed);
}

void LibgpiodGpio::toggle_latency_pin() noexcept {
  const bool next = !lines_->latency_level;
  if (!lines_->gpiod.write_latency(next)) {
    lines_->write_failures.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  lines_->latency_level = next;
}

GpioCounters LibgpiodGpio::counters() const noexcept {
  return GpioCounters{lines_->read_failures.load(std::memory_order_relaxed),
                      lines_->write_failures.load(std::memory_order_relaxed), lines_->debouncer.changes()};
}

const std::string& LibgpiodGpio::chip_name() const noexcept { return lines_->gpiod.chip_name(); }
const std::string& LibgpiodGpio::chip_label() const noexcept { return lines_->gpiod.chip_label(); }
unsigned LibgpiodGpio::chip_line_count() const noexcept { return lines_->gpiod.line_count(); }
std::string LibgpiodGpio::api() { return GpiodLines::api(); }

}  // namespace kata
