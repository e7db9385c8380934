// GpiodLines on libgpiod's v1 API (1.6, Debian 12): a chip handle and one line handle
// per role.
#include <cerrno>

#include <gpiod.h>

#include "hal/gpio/gpiod_lines.hpp"
#include "hal/gpio/libgpiod_gpio.hpp"

namespace kata {

struct GpiodLines::Handles {
  ~Handles() {
    // Closing the chip releases the lines it handed out.
    if (chip != nullptr) gpiod_chip_close(chip);
  }
  gpiod_chip* chip = nullptr;
  gpiod_line* button = nullptr;
  gpiod_line* led = nullptr;
  gpiod_line* latency = nullptr;
  std::string name;
  std::string label;
  unsigned line_count = 0;
};

GpiodLines::GpiodLines(const GpioConfig& config) : handles_(std::make_unique<Handles>()) {
  const std::string& chip = config.chip;
  errno = 0;
  handles_->chip = chip.front() == '/' ? gpiod_chip_open(chip.c_str()) : gpiod_chip_open_by_name(chip.c_str());
  if (handles_->chip == nullptr) throw_chip_cannot_open(config, errno);
  handles_->name = gpiod_chip_name(handles_->chip);
  handles_->label = gpiod_chip_label(handles_->chip);
  handles_->line_count = gpiod_chip_num_lines(handles_->chip);
}

GpiodLines::~GpiodLines() = default;

void GpiodLines::request_lines(const GpioConfig& config) {
  const auto refuse = [&](unsigned offset, const char* role) {
    throw_line_cannot_be_requested(config, offset, role, errno);
  };
  const auto get_line = [&](unsigned offset, const char* role) {
    gpiod_line* line = gpiod_chip_get_line(handles_->chip, offset);
    if (line == nullptr) refuse(offset, role);
    return line;
  };
  handles_->button = get_line(config.button_line, "button");
  const int input_flags = config.button_active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  if (gpiod_line_request_input_flags(handles_->button, config.consumer.c_str(), input_flags) != 0) {
    refuse(config.button_line, "button");
  }
  handles_->led = get_line(config.led_line, "LED");
  if (gpiod_line_request_output(handles_->led, config.consumer.c_str(), 0) != 0) refuse(config.led_line, "LED");
  handles_->latency = get_line(config.latency_line, "latency pin");
  if (gpiod_line_request_output(handles_->latency, config.consumer.c_str(), 0) != 0) {
    refuse(config.latency_line, "latency pin");
  }
}

int GpiodLines::read_button() noexcept {
  const int level = gpiod_line_get_value(handles_->button);
  return level < 0 ? -1 : level;
}
bool GpiodLines::write_led(bool on) noexcept { return gpiod_line_set_value(handles_->led, on ? 1 : 0) == 0; }
bool GpiodLines::write_latency(bool high) noexcept {
  return gpiod_line_set_value(handles_->latency, high ? 1 : 0) == 0;
}

const std::string& GpiodLines::chip_name() const noexcept { return handles_->name; }
const std::string& GpiodLines::chip_label() const noexcept { return handles_->label; }
unsigned GpiodLines::line_count() const noexcept { return handles_->line_count; }
std::string GpiodLines::api() {
  // The library actually loaded, which may be newer than the one built against.
  return std::string("libgpiod ") + gpiod_version_string() + " (v1 API)";
}

}  // namespace kata
