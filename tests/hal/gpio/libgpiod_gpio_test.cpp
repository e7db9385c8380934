// The real libgpiod (v1 or v2, whichever the build found) against an emulated GPIO
// character device (umockdev). Runs under umockdev-wrapper (see CMakeLists.txt).
#include "hal/gpio/libgpiod_gpio.hpp"

#include <gtest/gtest.h>

#include <string>

#include "emulated_gpio_chip.hpp"
#include "hal/sim/simulated_clock.hpp"

namespace kata {
namespace {

constexpr std::int64_t kMs = 1'000'000;

class LibgpiodGpioTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(chip.available()); }

  GpioConfig config(unsigned button = 3, unsigned led = 4, unsigned pin = 5) const {
    GpioConfig c;
    c.chip = chip.device_path();
    c.button_line = button;
    c.led_line = led;
    c.latency_line = pin;
    c.debounce_ns = 20 * kMs;
    return c;
  }

  static std::string open_error(const GpioConfig& c, Clock& clock) {
    try {
      LibgpiodGpio gpio(c, clock);
    } catch (const GpioError& error) {
      return error.what();
    }
    return "no error";
  }

  test::EmulatedGpioChip chip;
  SimulatedClock clock;
};

TEST_F(LibgpiodGpioTest, OpensTheChipAndRequestsTheThreeLines) {
  chip.drive_input(3, true);  // pull-up: released
  LibgpiodGpio gpio(config(), clock);
  EXPECT_EQ(gpio.chip_name(), "gpiochip0");
  EXPECT_EQ(gpio.chip_label(), "kata-emulated");
  EXPECT_EQ(gpio.chip_line_count(), test::EmulatedGpioChip::kLines);
  EXPECT_TRUE(chip.requested(3));
  EXPECT_FALSE(chip.requested_as_output(3));
  EXPECT_TRUE(chip.active_low(3));
  EXPECT_TRUE(chip.requested_as_output(4));
  EXPECT_TRUE(chip.requested_as_output(5));
  EXPECT_FALSE(chip.output_level(4));
  EXPECT_FALSE(chip.output_level(5));
  EXPECT_EQ(chip.consumer(4), "kata");
  EXPECT_FALSE(chip.requested(0));
  EXPECT_EQ(chip.unknown_requests(), 0u);
}

TEST_F(LibgpiodGpioTest, OpensByNameToo) {
  GpioConfig c = config();
  c.chip = "gpiochip0";
  LibgpiodGpio gpio(c, clock);
  EXPECT_EQ(gpio.chip_name(), "gpiochip0");
}

TEST_F(LibgpiodGpioTest, DrivesTheStatusLed) {
  LibgpiodGpio gpio(config(), clock);
  Gpio& port = gpio;
  port.set_status_led(true);
  EXPECT_TRUE(chip.output_level(4));
  port.set_status_led(false);
  EXPECT_FALSE(chip.output_level(4));
  EXPECT_EQ(chip.writes(4), 2u);
  EXPECT_EQ(gpio.counters().write_failures, 0u);
}

TEST_F(LibgpiodGpioTest, TogglesTheLatencyPinOnEveryCall) {
  LibgpiodGpio gpio(config(), clock);
  for (int i = 1; i <= 5; ++i) {
    gpio.toggle_latency_pin();
    EXPECT_EQ(chip.output_level(5), i % 2 == 1) << i;
  }
  EXPECT_EQ(chip.writes(5), 5u);
}

TEST_F(LibgpiodGpioTest, DebouncesTheActiveLowButtonOnTheInjectedClock) {
  chip.drive_input(3, true);  // released (pull-up)
  LibgpiodGpio gpio(config(), clock);
  EXPECT_FALSE(gpio.button_pressed());
  chip.drive_input(3, false);  // pressed: the line goes low
  EXPECT_FALSE(gpio.button_pressed());
  clock.advance(10 * kMs);
  chip.drive_input(3, true);  // a bounce
  EXPECT_FALSE(gpio.button_pressed());
  chip.drive_input(3, false);
  EXPECT_FALSE(gpio.button_pressed());
  clock.advance(19 * kMs);
  EXPECT_FALSE(gpio.button_pressed());
  clock.advance(1 * kMs);
  EXPECT_TRUE(gpio.button_pressed());  // low for 20 ms
  chip.drive_input(3, true);
  EXPECT_TRUE(gpio.button_pressed());
  clock.advance(20 * kMs);
  EXPECT_FALSE(gpio.button_pressed());
  EXPECT_EQ(gpio.counters().button_changes, 2u);
  EXPECT_GE(chip.reads(3), 8u);
}

TEST_F(LibgpiodGpioTest, AnActiveHighButtonReadsTheLevelAsIs) {
  GpioConfig c = config();
  c.button_active_low = false;
  c.debounce_ns = 0;
  LibgpiodGpio gpio(c, clock);
  EXPECT_FALSE(chip.active_low(3));
  chip.drive_input(3, true);
  EXPECT_TRUE(gpio.button_pressed());
  chip.drive_input(3, false);
  EXPECT_FALSE(gpio.button_pressed());
}

TEST_F(LibgpiodGpioTest, FailingLineIoIsCountedAndTheLastStateKept) {
  GpioConfig c = config();
  c.debounce_ns = 0;
  LibgpiodGpio gpio(c, clock);
  chip.drive_input(3, false);
  EXPECT_TRUE(gpio.button_pressed());
  chip.fail_values(true);
  EXPECT_TRUE(gpio.button_pressed());  // the last debounced state
  gpio.set_status_led(true);
  gpio.toggle_latency_pin();
  const GpioCounters counters = gpio.counters();
  EXPECT_EQ(counters.read_failures, 1u);
  EXPECT_EQ(counters.write_failures, 2u);
  chip.fail_values(false);
  gpio.toggle_latency_pin();  // the failed toggle did not flip the remembered level
  EXPECT_TRUE(chip.output_level(5));
}

TEST_F(LibgpiodGpioTest, ClosingReleasesTheLinesForTheNextOwner) {
  { LibgpiodGpio first(config(), clock); }
  EXPECT_FALSE(chip.requested(3));
  EXPECT_FALSE(chip.requested(4));
  EXPECT_FALSE(chip.requested(5));
  LibgpiodGpio second(config(), clock);
  EXPECT_TRUE(chip.requested(4));
}

TEST_F(LibgpiodGpioTest, OpeningErrorsSayWhichChipAndLine) {
  GpioConfig missing = config();
  missing.chip = "/dev/gpiochip7";
  EXPECT_NE(open_error(missing, clock).find("gpio chip '/dev/gpiochip7': cannot open"), std::string::npos)
      << open_error(missing, clock);

  EXPECT_NE(open_error(config(3, 40, 5), clock).find("LED line 40 does not exist (the chip has 8 lines)"),
            std::string::npos);
  EXPECT_NE(open_error(config(3, 3, 5), clock).find("three different lines"), std::string::npos);
  // Offsets are checked before any line is requested: the failures above held none.
  EXPECT_FALSE(chip.requested(3));

  LibgpiodGpio owner(config(), clock);
  const std::string busy = open_error(config(0, 1, 5), clock);
  EXPECT_NE(busy.find("cannot request latency pin line 5 (Device or resource busy)"), std::string::npos) << busy;
  // What the failed open had requested before the busy line is released again.
  EXPECT_FALSE(chip.requested(0));
  EXPECT_FALSE(chip.requested(1));
}

// The library loaded is the one pkg-config found at configure time, spoken through its
// own API's file (v1: Debian 12's 1.6; v2: 2.x, docs/gpio.md).
TEST_F(LibgpiodGpioTest, SpeaksTheApiOfTheLibraryItWasBuiltWith) {
  const std::string expected = std::string("libgpiod ") + KATA_LIBGPIOD_VERSION + " (v" +
                               std::string(KATA_LIBGPIOD_VERSION).substr(0, 1) + " API)";
  EXPECT_EQ(LibgpiodGpio::api(), expected);
}

}  // namespace
}  // namespace kata
