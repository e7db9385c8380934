#pragma once
// A GPIO chip for tests, served to the real libgpiod (v1 or v2) through umockdev: the
// character device /dev/<name> with its sysfs entries, and an ioctl handler that
// answers the uAPI as the kernel would: chip info; v1 line info, line-handle requests
// and get/set values; v2 line requests (each line's flags and output value from the
// request's attributes) and get/set values; active-low on both. A line request returns a second file descriptor; those
// are pre-opened emulated nodes (/dev/kata-gpio-handleN) whose ioctls the same handler
// serves; closing one releases its lines. The process must run under umockdev-wrapper
// (the preload library).
//
// A child process may use the chip instead (the kata binary under test): started with
// LD_PRELOAD extended by child_line_handles (kata_test_gpio_child_handles) and
// KATA_TEST_GPIO_CHILD=<its program name>, it opens the handle nodes itself and its
// line requests get its own descriptors (emulated_gpio_handles.hpp). One such child per
// chip; the lines it requested stay requested after it exits (its descriptors cannot
// be watched from here).
#include <array>
#include <cstdint>
#include <memory>
#include <string>

namespace kata::test {

class EmulatedGpioChip {
 public:
  static constexpr unsigned kLines = 8;

  // Creates the testbed and the device. Fails the current test (and leaves
  // available() false) when not running under umockdev-wrapper.
  explicit EmulatedGpioChip(std::string name = "gpiochip0", std::string label = "kata-emulated");
  ~EmulatedGpioChip();
  EmulatedGpioChip(const EmulatedGpioChip&) = delete;
  EmulatedGpioChip& operator=(const EmulatedGpioChip&) = delete;

  bool available() const;
  std::string device_path() const;  // "/dev/<name>"

  // The outside world: drives an input line to a physical level (true = high).
  void drive_input(unsigned line, bool physical_high);
  // What the program drives on an output line (physical level).
  bool output_level(unsigned line) const;
  // Value writes the program made to a line, and reads of it.
  std::uint64_t writes(unsigned line) const;
  std::uint64_t reads(unsigned line) const;
  bool requested(unsigned line) const;
  bool requested_as_output(unsigned line) const;
  bool active_low(unsigned line) const;
  std::string consumer(unsigned line) const;
  // Makes every later value read or write fail with EIO (a device gone bad).
  void fail_values(bool fail);
  // Ioctls the handler did not know (each one answered with ENOTTY).
  std::uint64_t unknown_requests() const;

  struct State;

 private:
  std::unique_ptr<State> state_;
};

}  // namespace kata::test
