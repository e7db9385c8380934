#include "hal/gpio/button_debouncer.hpp"

#include <gtest/gtest.h>

#include "hal/gpio/libgpiod_gpio.hpp"
#include "hal/sim/simulated_clock.hpp"

namespace kata {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(ButtonDebouncer, AcceptsALevelOnlyAfterItHeldForTheSettleTime) {
  SimulatedClock clock;
  ButtonDebouncer debouncer(20 * kMs);
  EXPECT_FALSE(debouncer.update(false, clock.now_ns()));
  EXPECT_FALSE(debouncer.update(true, clock.now_ns()));  // pressed at t = 0
  clock.advance(19 * kMs);
  EXPECT_FALSE(debouncer.update(true, clock.now_ns()));
  clock.advance(1 * kMs);
  EXPECT_TRUE(debouncer.update(true, clock.now_ns()));  // held 20 ms
  EXPECT_EQ(debouncer.changes(), 1u);
}

TEST(ButtonDebouncer, ContactBounceNeverReachesTheCaller) {
  SimulatedClock clock;
  ButtonDebouncer debouncer(10 * kMs);
  // 30 ms of chatter, flipping every 2 ms: never steady for 10 ms.
  for (int i = 0; i < 15; ++i) {
    EXPECT_FALSE(debouncer.update(i % 2 == 0, clock.now_ns())) << i;
    clock.advance(2 * kMs);
  }
  // Then it settles pressed.
  EXPECT_FALSE(debouncer.update(true, clock.now_ns()));
  clock.advance(10 * kMs);
  EXPECT_TRUE(debouncer.update(true, clock.now_ns()));
  // Release with a bounce: one glitch back to pressed restarts the wait.
  clock.advance(kMs);
  EXPECT_TRUE(debouncer.update(false, clock.now_ns()));
  clock.advance(6 * kMs);
  EXPECT_TRUE(debouncer.update(true, clock.now_ns()));
  clock.advance(kMs);
  EXPECT_TRUE(debouncer.update(false, clock.now_ns()));
  clock.advance(9 * kMs);
  EXPECT_TRUE(debouncer.update(false, clock.now_ns()));
  clock.advance(kMs);
  EXPECT_FALSE(debouncer.update(false, clock.now_ns()));
  EXPECT_EQ(debouncer.changes(), 2u);
}

TEST(ButtonDebouncer, ZeroSettleTimeFollowsTheRawLevel) {
  ButtonDebouncer debouncer(0);
  EXPECT_TRUE(debouncer.update(true, 0));
  EXPECT_FALSE(debouncer.update(false, 0));
  EXPECT_TRUE(ButtonDebouncer(-5).update(true, 0));
}

TEST(ButtonDebouncer, StartsFromTheGivenState) {
  ButtonDebouncer debouncer(5 * kMs, true);
  EXPECT_TRUE(debouncer.state());
  EXPECT_TRUE(debouncer.update(false, 0));
  EXPECT_FALSE(debouncer.update(false, 5 * kMs));
}

TEST(GpioSpec, ParsesChipAndThreeLines) {
  const GpioConfig config = parse_gpio_spec("gpiochip0:17,27,22");
  EXPECT_EQ(config.chip, "gpiochip0");
  EXPECT_EQ(config.button_line, 17u);
  EXPECT_EQ(config.led_line, 27u);
  EXPECT_EQ(config.latency_line, 22u);
  EXPECT_EQ(parse_gpio_spec("/dev/gpiochip1:1,2,3").chip, "/dev/gpiochip1");
}

TEST(GpioSpec, SaysWhatIsWrong) {
  const auto message = [](const char* spec) {
    try {
      parse_gpio_spec(spec);
    } catch (const GpioError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("gpiochip0").find("expected CHIP:BUTTON,LED,PIN"), std::string::npos);
  EXPECT_NE(message(":1,2,3").find("expected CHIP"), std::string::npos);
  EXPECT_NE(message("gpiochip0:1,2").find("three line numbers"), std::string::npos);
  EXPECT_NE(message("gpiochip0:1,2,3,4").find("three line numbers"), std::string::npos);
  EXPECT_NE(message("gpiochip0:1,x,3").find("LED line 'x' is not a line number"), std::string::npos);
  EXPECT_NE(message("gpiochip0:1,2,").find("latency pin line '' is not a line number"), std::string::npos);
  EXPECT_NE(message("gpiochip0:-1,2,3").find("button line '-1'"), std::string::npos);
}

}  // namespace
}  // namespace kata
