#pragma once
// The three lines kata uses on one GPIO chip, as libgpiod hands them out: the only
// interface between LibgpiodGpio (libgpiod_gpio.cpp, which validates, debounces and
// counts) and the library. Two implementations, one per libgpiod API, chosen at
// configure time by the version pkg-config finds (hal/gpio/CMakeLists.txt):
// gpiod_lines_v1.cpp (libgpiod 1.x: Debian 12) and gpiod_lines_v2.cpp (2.x: Debian 13,
// Ubuntu 24.04). Everything a version changes stays in its file.
// Opening and requesting throw GpioError with the system's reason; afterwards each call
// is one ioctl, allocates nothing and throws nothing.
#include <memory>
#include <string>

namespace kata {

struct GpioConfig;

// The refusals both implementations throw (GpioError), worded once here
// (libgpiod_gpio.cpp): users and the tests read them the same on v1 and v2.
// `error` is errno after the failed call; opening takes 0 as ENODEV.
[[noreturn]] void throw_chip_cannot_open(const GpioConfig& config, int error);
[[noreturn]] void throw_line_cannot_be_requested(const GpioConfig& config, unsigned offset, const char* role,
                                                 int error);

class GpiodLines {
 public:
  // Opens config.chip (a path, or a name under /dev) and reads its name, label and
  // line count. Throws GpioError (the chip, the reason).
  explicit GpiodLines(const GpioConfig& config);
  ~GpiodLines();
  GpiodLines(const GpiodLines&) = delete;
  GpiodLines& operator=(const GpiodLines&) = delete;

  const std::string& chip_name() const noexcept;
  const std::string& chip_label() const noexcept;
  unsigned line_count() const noexcept;

  // Requests the button as an input (active-low as configured) and the LED and the
  // latency pin as outputs driven low, in that order, with config.consumer as owner.
  // Offsets are known to exist. Throws GpioError naming the role and the reason.
  void request_lines(const GpioConfig& config);

  // The button's logical level (active-low applied): 1, 0, or -1 on failure.
  int read_button() noexcept;
  // Logical levels; false on failure.
  bool write_led(bool on) noexcept;
  bool write_latency(bool high) noexcept;

  // The library loaded and the API this build speaks, e.g. "libgpiod 1.6.3 (v1 API)".
  static std::string api();

 private:
  struct Handles;
  std::unique_ptr<Handles> handles_;
};

}  // namespace kata
