// GpiodLines on libgpiod's v2 API (2.x, Debian 13, Ubuntu 24.04): a chip, and one line
// request per role (so that a refusal names the role, as on v1). v2 opens chips by
// path only: a bare name means /dev/NAME.
#include <cerrno>
#include <cstring>

#include <gpiod.h>

#include "hal/gpio/gpiod_lines.hpp"
#include "hal/gpio/libgpiod_gpio.hpp"

namespace kata {

namespace {

// libgpiod's configuration objects, freed on every path out of request_line.
struct Settings {
  gpiod_line_settings* line = gpiod_line_settings_new();
  gpiod_line_config* lines = gpiod_line_config_new();
  gpiod_request_config* request = gpiod_request_config_new();
  ~Settings() {
    gpiod_request_config_free(request);
    gpiod_line_config_free(lines);
    gpiod_line_settings_free(line);
  }
  Settings() = default;
  Settings(const Settings&) = delete;
  Settings& operator=(const Settings&) = delete;
};

}  // namespace

struct GpiodLines::Handles {
  ~Handles() {
    for (gpiod_line_request* r : {button, led, latency}) {
      if (r != nullptr) gpiod_line_request_release(r);
    }
    if (chip != nullptr) gpiod_chip_close(chip);
  }
  gpiod_chip* chip = nullptr;
  gpiod_line_request* button = nullptr;
  gpiod_line_request* led = nullptr;
  gpiod_line_request* latency = nullptr;
  unsigned button_offset = 0;
  unsigned led_offset = 0;
  unsigned latency_offset = 0;
  std::string name;
  std::string label;
  unsigned line_count = 0;
};

GpiodLines::GpiodLines(const GpioConfig& config) : handles_(std::make_unique<Handles>()) {
  const std::string& chip = config.chip;
  const std::string path = chip.front() == '/' ? chip : "/dev/" + chip;
  errno = 0;
  handles_->chip = gpiod_chip_open(path.c_str());
  if (handles_->chip == nullptr) throw_chip_cannot_open(config, errno);
  gpiod_chip_info* info = gpiod_chip_get_info(handles_->chip);
  if (info == nullptr) {
    throw GpioError("gpio chip '" + chip + "': cannot read its information (" + std::strerror(errno) + ")");
  }
  handles_->name = gpiod_chip_info_get_name(info);
  handles_->label = gpiod_chip_info_get_label(info);
  handles_->line_count = static_cast<unsigned>(gpiod_chip_info_get_num_lines(info));
  gpiod_chip_info_free(info);
}

GpiodLines::~GpiodLines() = default;

void GpiodLines::request_lines(const GpioConfig& config) {
  const auto request_line = [&](unsigned offset, const char* role, bool output, bool active_low) {
    const auto refuse = [&] { throw_line_cannot_be_requested(config, offset, role, errno != 0 ? errno : EINVAL); };
    Settings settings;
    if (settings.line == nullptr || settings.lines == nullptr || settings.request == nullptr) refuse();
    errno = 0;
    if (gpiod_line_settings_set_direction(settings.line,
                                          output ? GPIOD_LINE_DIRECTION_OUTPUT : GPIOD_LINE_DIRECTION_INPUT) != 0) {
      refuse();
    }
    gpiod_line_settings_set_active_low(settings.line, active_low);
    if (output && gpiod_line_settings_set_output_value(settings.line, GPIOD_LINE_VALUE_INACTIVE) != 0) refuse();
    if (gpiod_line_config_add_line_settings(settings.lines, &offset, 1, settings.line) != 0) refuse();
    gpiod_request_config_set_consumer(settings.request, config.consumer.c_str());
    gpiod_line_request* request = gpiod_chip_request_lines(handles_->chip, settings.request, settings.lines);
    if (request == nullptr) refuse();
    return request;
  };
  handles_->button_offset = config.button_line;
  handles_->button = request_line(config.button_line, "button", false, config.button_active_low);
  handles_->led_offset = config.led_line;
  handles_->led = request_line(config.led_line, "LED", true, false);
  handles_->latency_offset = config.latency_line;
  handles_->latency = request_line(config.latency_line, "latency pin", true, false);
}

int GpiodLines::read_button() noexcept {
  const gpiod_line_value level = gpiod_line_request_get_value(handles_->button, handles_->button_offset);
  if (level == GPIOD_LINE_VALUE_ERROR) return -1;
  return level == GPIOD_LINE_VALUE_ACTIVE ? 1 : 0;
}
bool GpiodLines::write_led(bool on) noexcept {
  return gpiod_line_request_set_value(handles_->led, handles_->led_offset,
                                      on ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE) == 0;
}
bool GpiodLines::write_latency(bool high) noexcept {
  return gpiod_line_request_set_value(handles_->latency, handles_->latency_offset,
                                      high ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE) == 0;
}

const std::string& GpiodLines::chip_name() const noexcept { return handles_->name; }
const std::string& GpiodLines::chip_label() const noexcept { return handles_->label; }
unsigned GpiodLines::line_count() const noexcept { return handles_->line_count; }
std::string GpiodLines::api() {
  // The library actually loaded, which may be newer than the one built against.
  return std::string("libgpiod ") + gpiod_api_version() + " (v2 API)";
}

}  // namespace kata
