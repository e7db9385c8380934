// `kata run --gpio CHIP:BUTTON,LED,PIN` end to end: the real kata binary (a child
// process) drives the real libgpiod (v1) against the GPIO chip umockdev emulates in
// this process (tests/hal/gpio/emulated_gpio_chip), while sending pose packets over
// UDP on loopback to a receiver here. Checked: the lines kata requests, the latency
// pin toggled exactly once per packet sent, the status LED on while periods run and
// off at the end, the button read by the running loop. Runs under umockdev-wrapper;
// the child inherits its preload, extended by child_line_handles (see
// emulated_gpio_handles.hpp for why).
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "emulated_gpio_chip.hpp"
#include "emulated_gpio_handles.hpp"
#include "engine/core/recording.hpp"
#include "engine/io/trc.hpp"
#include "engine/tables/tables.hpp"
#include "tests/engine/runtime/step_tables.hpp"
#include "tests/tools/kata_command.hpp"
#include "tests/tools/udp_pose_receiver.hpp"

namespace kata {
namespace {

constexpr unsigned kButtonLine = 3;
constexpr unsigned kLedLine = 4;
constexpr unsigned kLatencyLine = 5;
constexpr std::size_t kFrames = 300;  // 3 s at 100 Hz

// A figure of the final stats line ("final stats: ... <name> <value> ...").
long long final_figure(const std::string& out, const std::string& name) {
  const auto line = out.find("final stats:");
  if (line == std::string::npos) return -1;
  const auto at = out.find(name + " ", line);
  if (at == std::string::npos) return -1;
  return std::atoll(out.c_str() + at + name.size() + 1);
}

class KataRunGpio : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(chip.available());
    dir_ = std::filesystem::temp_directory_path() / ("kata-run-gpio-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    // Constructed tables with a known answer and a user sweeping through their
    // primitives (tests/engine/runtime/step_tables.hpp), replayed from a TRC file.
    const test::StepTablesShape shape;
    write_tables(test::step_tables(shape), tables_path());
    MarkerLayout layout;
    for (std::size_t u = 0; u < shape.markers; ++u) layout.labels.push_back("U" + std::to_string(u));
    Recording rec(layout, 30.0);
    for (std::size_t i = 0; i < 100; ++i) {
      const std::size_t which = (i / 25) % (shape.motions * shape.primitives);
      const Frame f = test::step_user_frame(shape, which / shape.primitives, which % shape.primitives,
                                            static_cast<double>(i % 25) / 24.0);
      std::vector<Vec3f> positions(f.position_mm.begin(), f.position_mm.begin() + shape.markers);
      std::vector<bool> valid(shape.markers, true);
      rec.append_frame(positions, valid);
    }
    write_trc(rec, recording_path());
    // The child (and only the program named kata) opens the emulated line handles.
    const char* preload = std::getenv("LD_PRELOAD");
    ASSERT_NE(preload, nullptr) << "run under umockdev-wrapper";
    ::setenv("LD_PRELOAD", (std::string(preload) + ":" + KATA_GPIO_CHILD_PRELOAD).c_str(), 1);
    ::setenv(test::kGpioChildProgramVariable, std::filesystem::path(KATA_EXECUTABLE).filename().c_str(), 1);
  }
  void TearDown() override {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  std::string tables_path() const { return (dir_ / "step.tables").string(); }
  std::string recording_path() const { return (dir_ / "sweep.trc").string(); }

  test::EmulatedGpioChip chip;
  std::filesystem::path dir_;
};

TEST_F(KataRunGpio, TogglesTheLatencyPinOncePerPacketSentAndLightsTheLedWhileRunning) {
  chip.drive_input(kButtonLine, true);  // pull-up, active low: released
  test::UdpPoseReceiver receiver;
  test::CommandResult run;
  std::atomic<bool> finished{false};
  std::thread runner([&] {
    run = test::kata("run --tables " + tables_path() + " --source replay:" + recording_path() +
                     " --replay-pace loop --replay-loop --rate 100 --frames " + std::to_string(kFrames) +
                     " --gpio gpiochip0:" + std::to_string(kButtonLine) + "," + std::to_string(kLedLine) + "," +
                     std::to_string(kLatencyLine) + " --sink udp:127.0.0.1:" + std::to_string(receiver.port()));
    finished.store(true);
  });
  // While it runs: the LED comes on once periods are served, and the latency pin moves.
  bool led_seen_on = false;
  bool lines_seen_requested = false;
  std::uint64_t pin_writes_seen_running = 0;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!finished.load() && std::chrono::steady_clock::now() < give_up &&
         !(led_seen_on && pin_writes_seen_running > 10)) {
    if (chip.output_level(kLedLine)) led_seen_on = true;
    if (chip.requested_as_output(kLedLine) && chip.requested_as_output(kLatencyLine) && chip.requested(kButtonLine)) {
      lines_seen_requested = true;
    }
    pin_writes_seen_running = chip.writes(kLatencyLine);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  runner.join();
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const std::vector<PosePacket> packets = receiver.finish();

  EXPECT_TRUE(lines_seen_requested);
  EXPECT_EQ(chip.consumer(kLatencyLine), "kata");
  EXPECT_FALSE(chip.requested_as_output(kButtonLine));
  EXPECT_TRUE(chip.active_low(kButtonLine));
  EXPECT_TRUE(led_seen_on) << "the status LED never came on while kata ran";
  EXPECT_GT(pin_writes_seen_running, 10u) << "the latency pin did not move while kata ran";
  EXPECT_FALSE(chip.output_level(kLedLine)) << "the status LED is still on after the run";
  EXPECT_GT(chip.reads(kButtonLine), 0u) << "the running loop never read the button";
  EXPECT_EQ(chip.unknown_requests(), 0u);

  // One toggle per packet the sink took whole: kFrames packets, all received here.
  EXPECT_EQ(final_figure(run.out, "packets out"), static_cast<long long>(kFrames)) << run.out;
  EXPECT_EQ(packets.size(), kFrames);
  EXPECT_EQ(receiver.counters().rejected_total(), 0u);
  EXPECT_EQ(chip.writes(kLatencyLine), kFrames);
  EXPECT_EQ(chip.output_level(kLatencyLine), kFrames % 2 == 1);  // started low
  std::printf("%s", run.out.c_str());
  std::printf("latency pin writes %llu, LED writes %llu, button reads %llu\n",
              static_cast<unsigned long long>(chip.writes(kLatencyLine)),
              static_cast<unsigned long long>(chip.writes(kLedLine)),
              static_cast<unsigned long long>(chip.reads(kButtonLine)));
}

}  // namespace
}  // namespace kata
