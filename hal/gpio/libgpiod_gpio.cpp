// The one file that speaks libgpiod's v1 API (1.6).
#include "hal/gpio/libgpiod_gpio.hpp"

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>

#include <gpiod.h>

#include "hal/gpio/button_debouncer.hpp"

namespace kata {

namespace {

std::string reason(int error) { return std::strerror(error); }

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
  Lines(const GpioConfig& config, Clock& clock) : clock(clock), debouncer(config.debounce_ns) {}
  ~Lines() {
    // Closing the chip releases the lines it handed out.
    if (chip != nullptr) gpiod_chip_close(chip);
  }

  Clock& clock;
  ButtonDebouncer debouncer;
  gpiod_chip* chip = nullptr;
  gpiod_line* button = nullptr;
  gpiod_line* led = nullptr;
  gpiod_line* latency = nullptr;
  std::string chip_name;
  std::string chip_label;
  unsigned line_count = 0;
  bool latency_level = false;
  // Two writers: the control thread (button, status LED) and the output thread (the
  // latency pin) both count write failures, so these are read-modify-writes, unlike
  // the one-writer counts of engine/loop/counters.hpp (a failure is rare: the locked
  // add costs nothing that matters).
  std::atomic<std::uint64_t> read_failures{0};
  std::atomic<std::uint64_t> write_failures{0};
};

LibgpiodGpio::LibgpiodGpio(const GpioConfig& config, Clock& clock) : lines_(std::make_unique<Lines>(config, clock)) {
  const std::string& chip = config.chip;
  if (chip.empty()) throw GpioError("gpio: no chip given");
  if (config.button_line == config.led_line || config.button_line == config.latency_line ||
      config.led_line == config.latency_line) {
    throw GpioError("gpio chip '" + chip + "': button, LED and latency pin need three different lines (got " +
                    std::to_string(config.button_line) + ", " + std::to_string(config.led_line) + ", " +
                    std::to_string(config.latency_line) + ")");
  }
  errno = 0;
  lines_->chip = chip.front() == '/' ? gpiod_chip_open(chip.c_str()) : gpiod_chip_open_by_name(chip.c_str());
  if (lines_->chip == nullptr) {
    const int error = errno != 0 ? errno : ENODEV;
    throw GpioError("gpio chip '" + chip + "': cannot open (" + reason(error) + ")");
  }
  lines_->chip_name = gpiod_chip_name(lines_->chip);
  lines_->chip_label = gpiod_chip_label(lines_->chip);
  lines_->line_count = gpiod_chip_num_lines(lines_->chip);

  // Every offset is checked before any line is requested, so a wrong configuration
  // leaves the chip untouched.
  const auto check_offset = [&](unsigned offset, const char* role) {
    if (offset >= lines_->line_count) {
      throw GpioError("gpio chip '" + chip + "': " + role + " line " + std::to_string(offset) +
                      " does not exist (the chip has " + std::to_string(lines_->line_count) + " lines)");
    }
  };
  check_offset(config.button_line, "button");
  check_offset(config.led_line, "LED");
  check_offset(config.latency_line, "latency pin");
  const auto get_line = [&](unsigned offset, const char* role) {
    gpiod_line* line = gpiod_chip_get_line(lines_->chip, offset);
    if (line == nullptr) {
      throw GpioError("gpio chip '" + chip + "': " + role + " line " + std::to_string(offset) + " (" + reason(errno) +
                      ")");
    }
    return line;
  };
  const auto refuse = [&](unsigned offset, const char* role) {
    throw GpioError("gpio chip '" + chip + "': cannot request " + role + " line " + std::to_string(offset) + " (" +
                    reason(errno) + ")");
  };

  lines_->button = get_line(config.button_line, "button");
  const int input_flags = config.button_active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  if (gpiod_line_request_input_flags(lines_->button, config.consumer.c_str(), input_flags) != 0) {
    refuse(config.button_line, "button");
  }
  lines_->led = get_line(config.led_line, "LED");
  if (gpiod_line_request_output(lines_->led, config.consumer.c_str(), 0) != 0) refuse(config.led_line, "LED");
  lines_->latency = get_line(config.latency_line, "latency pin");
  if (gpiod_line_request_output(lines_->latency, config.consumer.c_str(), 0) != 0) {
    refuse(config.latency_line, "latency pin");
  }
}

LibgpiodGpio::~LibgpiodGpio() = default;

bool LibgpiodGpio::button_pressed() noexcept {
  const int level = gpiod_line_get_value(lines_->button);  // active-low already applied
  if (level < 0) {
    lines_->read_failures.fetch_add(1, std::memory_order_relaxed);
    return lines_->debouncer.state();
  }
  return lines_->debouncer.update(level == 1, lines_->clock.now_ns());
}

void LibgpiodGpio::set_status_led(bool on) noexcept {
  if (gpiod_line_set_value(lines_->led, on ? 1 : 0) != 0)
    lines_->write_failures.fetch_add(1, std::memory_order_relaxed);
}

void LibgpiodGpio::toggle_latency_pin() noexcept {
  const bool next = !lines_->latency_level;
  if (gpiod_line_set_value(lines_->latency, next ? 1 : 0) != 0) {
    lines_->write_failures.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  lines_->latency_level = next;
}

GpioCounters LibgpiodGpio::counters() const noexcept {
  return GpioCounters{lines_->read_failures.load(std::memory_order_relaxed),
                      lines_->write_failures.load(std::memory_order_relaxed), lines_->debouncer.changes()};
}

const std::string& LibgpiodGpio::chip_name() const noexcept { return lines_->chip_name; }
const std::string& LibgpiodGpio::chip_label() const noexcept { return lines_->chip_label; }
unsigned LibgpiodGpio::chip_line_count() const noexcept { return lines_->line_count; }

}  // namespace kata
