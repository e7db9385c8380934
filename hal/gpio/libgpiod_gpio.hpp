#pragma once
// kata::Gpio on a Linux GPIO character device through libgpiod, v1 (1.6) or v2 (2.x),
// whichever the build found (every libgpiod call is in gpiod_lines_v1.cpp or
// gpiod_lines_v2.cpp, behind gpiod_lines.hpp):
// the start/mode button (input, debounced in software with ButtonDebouncer on the
// injected clock), the status LED and the latency pin (outputs, both low at start).
// Opened at start-up (errors are thrown there, naming the chip and line); afterwards no
// call throws or allocates: a failing read or write is counted and the last state kept.
// Threads: button_pressed() from one thread (it owns the debouncer); the outputs from
// any one thread each. Each call is one ioctl on the line's file descriptor.
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

#include "engine/ports/clock.hpp"
#include "engine/ports/gpio.hpp"

namespace kata {

struct GpioConfig {
  std::string chip = "gpiochip0";  // a path ("/dev/gpiochip0") or a name under /dev
  unsigned button_line = 0;        // line offsets on that chip
  unsigned led_line = 1;
  unsigned latency_line = 2;
  bool button_active_low = true;          // a button to ground with a pull-up reads 0 when pressed
  std::int64_t debounce_ns = 20'000'000;  // the level must hold this long (20 ms)
  std::string consumer = "kata";          // the owner name the kernel shows for the lines
};

// "CHIP:BUTTON,LED,PIN" as `kata run --gpio` takes it, e.g. "gpiochip0:17,27,22".
// Throws GpioError saying what is wrong with the text.
GpioConfig parse_gpio_spec(std::string_view spec);

class GpioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct GpioCounters {
  std::uint64_t read_failures = 0;
  std::uint64_t write_failures = 0;
  std::uint64_t button_changes = 0;  // debounced transitions
};

class LibgpiodGpio final : public Gpio {
 public:
  // Opens config.chip and requests the three lines. Throws GpioError (which chip, which
  // line, the system's reason) when the chip is missing, a line does not exist or is
  // in use, or two roles name the same line. clock must outlive the object.
  LibgpiodGpio(const GpioConfig& config, Clock& clock);
  ~LibgpiodGpio() override;
  LibgpiodGpio(const LibgpiodGpio&) = delete;
  LibgpiodGpio& operator=(const LibgpiodGpio&) = delete;

  bool button_pressed() noexcept override;
  void set_status_led(bool on) noexcept override;
  void toggle_latency_pin() noexcept override;

  GpioCounters counters() const noexcept;
  const std::string& chip_name() const noexcept;   // the kernel's name, e.g. "gpiochip0"
  const std::string& chip_label() const noexcept;  // the driver's label
  unsigned chip_line_count() const noexcept;
  // The library loaded and the API this build speaks, e.g. "libgpiod 2.2.1 (v2 API)".
  static std::string api();

 private:
  struct Lines;
  std::unique_ptr<Lines> lines_;
};

}  // namespace kata
