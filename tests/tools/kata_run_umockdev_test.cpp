// `kata run` against devices umockdev emulates in this process, end to end: the real
// kata binary (a child process, inheriting umockdev-wrapper's preload) sends pose
// packets over UDP on loopback to a receiver here, and
//  - with --gpio CHIP:BUTTON,LED,PIN drives the real libgpiod (v1 or v2) against the GPIO
//    chip of tests/hal/gpio: the lines it requests, the latency pin toggled exactly
//    once per packet sent, the status LED on while periods run and off at the end,
//    the button read by the running loop (the preload is extended by
//    child_line_handles; emulated_gpio_handles.hpp says why);
//  - with --source reactor:VID:PID reads the real libusb against the ReActor device
//    model of tests/hal/reactor: every frame the device streams is stepped once, in
//    order, and the packets equal an offline frame step over the same frames.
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
#include "engine/runtime/frame_step.hpp"
#include "engine/tables/tables.hpp"
#include "hal/reactor/reactor_codec.hpp"
#include "hal/reactor/usb_transport.hpp"
#include "platform/linux/atomic_file.hpp"
#include "tests/engine/runtime/step_tables.hpp"
#include "tests/hal/reactor/usb_device_model.hpp"
#include "tests/tools/kata_command.hpp"
#include "tests/tools/pose_receivers.hpp"

namespace kata {
namespace {

constexpr unsigned kButtonLine = 3;
constexpr unsigned kLedLine = 4;
constexpr unsigned kLatencyLine = 5;
constexpr std::size_t kFrames = 300;  // 3 s at 100 Hz

// A temporary directory of the test's own, removed at the end.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// Constructed tables with a known answer (tests/engine/runtime/step_tables.hpp), and
// frame i of a user sweeping through their primitives, 25 frames each.
const test::StepTablesShape kShape;
Frame sweep_frame(std::size_t i) {
  const std::size_t which = (i / 25) % (kShape.motions * kShape.primitives);
  return test::step_user_frame(kShape, which / kShape.primitives, which % kShape.primitives,
                               static_cast<double>(i % 25) / 24.0);
}

class KataRunGpio : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(chip.available());
    write_file_atomically(tables_path(), encode_tables(test::step_tables(kShape)));
    // The sweep, replayed from a TRC file.
    MarkerLayout layout;
    for (std::size_t u = 0; u < kShape.markers; ++u) layout.labels.push_back("U" + std::to_string(u));
    Recording rec(layout, 30.0);
    for (std::size_t i = 0; i < 100; ++i) {
      const Frame f = sweep_frame(i);
      std::vector<Vec3f> positions(f.position_mm.begin(), f.position_mm.begin() + kShape.markers);
      std::vector<bool> valid(kShape.markers, true);
      rec.append_frame(positions, valid);
    }
    write_file_atomically(recording_path(), format_trc(rec, recording_path()));
    // The child (and only the program named kata) opens the emulated line handles.
    const char* preload = std::getenv("LD_PRELOAD");
    ASSERT_NE(preload, nullptr) << "run under umockdev-wrapper";
    wrapper_preload_ = preload;
    ::setenv("LD_PRELOAD", (wrapper_preload_ + ":" + KATA_GPIO_CHILD_PRELOAD).c_str(), 1);
    ::setenv(test::kGpioChildProgramVariable, std::filesystem::path(KATA_EXECUTABLE).filename().c_str(), 1);
  }
  // The next test in this process (one process runs them all under ASan) starts its
  // children with the wrapper's preload alone.
  void TearDown() override {
    if (!wrapper_preload_.empty()) ::setenv("LD_PRELOAD", wrapper_preload_.c_str(), 1);
    ::unsetenv(test::kGpioChildProgramVariable);
  }

  std::string tables_path() const { return dir_.file("step.tables"); }
  std::string recording_path() const { return dir_.file("sweep.trc"); }

  test::EmulatedGpioChip chip;
  TempDir dir_{"kata-run-gpio"};
  std::string wrapper_preload_;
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
  EXPECT_EQ(test::final_stats_figure(run.out, "packets out"), static_cast<long long>(kFrames)) << run.out;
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

// The ReActor: the tables' user markers are the first of the device's 30 labels; the
// device streams the sweep on those and fixed positions on the others.
class KataRunReactor : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(test::UsbDeviceModel::in_mock_environment()) << "run under umockdev-wrapper";
    tables_ = test::step_tables(kShape);
    const std::vector<std::string>& labels = reactor::reactor_marker_labels();
    for (std::size_t u = 0; u < kShape.markers; ++u) tables_.user_markers[u] = labels[u];
    write_file_atomically(dir_.file("reactor.tables"), encode_tables(tables_));
  }

  // Frame i as the device sends it: all 30 markers.
  static Frame device_frame(std::size_t i) {
    const Frame user = sweep_frame(i);
    Frame f;
    f.marker_count = reactor::kReactorMarkers;
    for (std::size_t m = 0; m < reactor::kReactorMarkers; ++m) {
      f.set_marker(m,
                   m < kShape.markers ? user.position_mm[m] : Vec3f(100.0f * static_cast<float>(m), -500.0f, 1200.0f));
    }
    return f;
  }

  // Once kata has transfers in flight, the device streams device_frame(0, 1, ...) in
  // lock step with the link: the next packet only after the pose packet for the
  // previous frame has arrived, until kata has finished (or give_up). Returns how many
  // packets the device sent.
  std::size_t stream_in_lock_step(const test::UdpPoseReceiver& receiver, const std::atomic<bool>& finished,
                                  std::chrono::steady_clock::time_point give_up) {
    while (!finished.load() && model_->counters().urbs_submitted == 0 && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::size_t sent = 0;
    while (!finished.load() && std::chrono::steady_clock::now() < give_up) {
      model_->send(reactor::encode_packet(device_frame(sent), static_cast<std::uint32_t>(sent),
                                          static_cast<std::uint32_t>(sent * 33'333)));
      ++sent;
      while (!finished.load() && receiver.new_frame_packets() < sent && std::chrono::steady_clock::now() < give_up) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
    return sent;
  }

  std::unique_ptr<test::UsbDeviceModel> model_ = std::make_unique<test::UsbDeviceModel>(
      reactor::kDefaultReactorUsbId.vendor, reactor::kDefaultReactorUsbId.product);
  Tables tables_;
  TempDir dir_{"kata-run-reactor"};
};

TEST_F(KataRunReactor, EveryFrameTheDeviceStreamsIsSteppedOnceAndSentAsTheOfflineStepDecides) {
  constexpr std::size_t kSteps = 30;
  model_->plug(2);
  test::UdpPoseReceiver receiver;
  test::CommandResult run;
  std::atomic<bool> finished{false};
  std::thread runner([&] {
    const std::string id = reactor::to_string(reactor::kDefaultReactorUsbId);
    run =
        test::kata("run --tables " + dir_.file("reactor.tables") + " --source reactor:" + id + " --rate 30 --frames " +
                   std::to_string(kSteps) + " --stats 1 --sink udp:127.0.0.1:" + std::to_string(receiver.port()));
    finished.store(true);
  });
  // The device streams once kata has transfers in flight, in lock step with the link:
  // the next packet only after the pose packet for the previous frame has arrived here,
  // so no frame can be superseded by the next before its period, however late a busy
  // machine wakes the loop, and the packets can be compared frame by frame below.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  const std::size_t sent = stream_in_lock_step(receiver, finished, give_up);
  runner.join();
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const std::vector<PosePacket> packets = receiver.finish();
  std::printf("%s", run.out.c_str());
  std::printf("device packets sent %zu, pose packets received %zu\n", sent, packets.size());

  EXPECT_EQ(test::final_stats_figure(run.out, "stepped"), static_cast<long long>(kSteps)) << run.out;
  EXPECT_EQ(test::final_stats_figure(run.out, "superseded"), 0) << run.out;
  EXPECT_EQ(test::final_stats_figure(run.out, "bad input"), 0) << run.out;
  EXPECT_EQ(test::final_stats_figure(run.out, "disconnects"), 0) << run.out;
  EXPECT_EQ(receiver.counters().rejected_total(), 0u);
  EXPECT_EQ(static_cast<long long>(packets.size()), test::final_stats_figure(run.out, "packets out")) << run.out;
  ASSERT_GE(sent, kSteps);

  // The packets carrying a new frame, in order, against the same frame step here over
  // the frames the device sent (the tables' markers of each).
  std::vector<PosePacket> fresh;
  for (std::size_t i = 0; i < packets.size(); ++i) {
    EXPECT_EQ(packets[i].sequence, i) << "sequence gap or reordering at packet " << i;
    if ((packets[i].flags & kPoseNoInput) == 0) fresh.push_back(packets[i]);
  }
  ASSERT_EQ(fresh.size(), kSteps);
  FrameStep step(tables_, FrameStepParams{});
  std::size_t valid = 0;
  for (std::size_t i = 0; i < kSteps; ++i) {
    const PoseOutput expected = step.step(sweep_frame(i));
    EXPECT_EQ(fresh[i].flags, expected.flags) << "frame " << i;
    EXPECT_EQ(fresh[i].motion, expected.motion) << "frame " << i;
    EXPECT_EQ(fresh[i].primitive, expected.primitive) << "frame " << i;
    EXPECT_EQ(fresh[i].actor_frame, expected.actor_frame) << "frame " << i;
    EXPECT_EQ(fresh[i].estimate, expected.estimate) << "frame " << i;
    if ((expected.flags & kPoseValid) != 0) ++valid;
  }
  EXPECT_GT(valid, kSteps / 2);  // the comparison is about real decisions
}

TEST_F(KataRunReactor, AReactorAbsentAtStartIsWaitedForWhileIdlePacketsGoOut) {
  // A kiosk switched on before its device: kata runs, says it waits, sends no-input
  // packets at its rate, and takes the device when it appears.
  constexpr std::size_t kSteps = 10;
  test::UdpPoseReceiver receiver;
  test::CommandResult run;
  std::atomic<bool> finished{false};
  std::thread runner([&] {
    const std::string id = reactor::to_string(reactor::kDefaultReactorUsbId);
    run = test::kata("run --tables " + dir_.file("reactor.tables") + " --source reactor:" + id +
                     " --rate 30 --frames " + std::to_string(kSteps) +
                     " --stats 0.2 --status stderr --sink udp:127.0.0.1:" + std::to_string(receiver.port()));
    finished.store(true);
  });
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  // About a second without the device: idle packets only.
  while (!finished.load() && receiver.pose_packets() < 20 && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_FALSE(finished.load()) << run.out;
  EXPECT_EQ(receiver.new_frame_packets(), 0u);
  model_->plug(2);
  stream_in_lock_step(receiver, finished, give_up);
  runner.join();
  const std::vector<PosePacket> packets = receiver.finish();
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::printf("%s", run.out.c_str());
  EXPECT_NE(run.out.find("kata: waiting for the ReActor (no USB device"), std::string::npos) << run.out;
  // The status line says so while it waits (journal, STATUS=, UDP alike), and that the
  // source receives once the device is there.
  const std::string waiting =
      "| source waiting for the ReActor " + reactor::to_string(reactor::kDefaultReactorUsbId) + " |";
  const auto first_waiting = run.out.find(waiting);
  EXPECT_NE(first_waiting, std::string::npos) << run.out;
  EXPECT_NE(run.out.find("| source receiving |", first_waiting), std::string::npos) << run.out;
  EXPECT_EQ(test::final_stats_figure(run.out, "stepped"), static_cast<long long>(kSteps)) << run.out;
  EXPECT_GE(packets.size(), 20u + kSteps);  // the idle packets, then the stepped frames
  for (std::size_t i = 0; i < 20; ++i) EXPECT_NE(packets[i].flags & kPoseNoInput, 0) << "packet " << i;
}

}  // namespace
}  // namespace kata
