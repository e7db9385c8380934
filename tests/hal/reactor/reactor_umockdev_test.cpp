// The ReActor driver for real: the real libusb (asynchronous bulk-IN transfers, its
// event loop, its udev hotplug) against a USB device emulated by umockdev in this
// process (usb_device_model). Runs under umockdev-wrapper (see CMakeLists.txt).
#include <gtest/gtest.h>

#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <thread>

#include "hal/reactor/reactor_source.hpp"
#include "tests/hal/reactor/usb_device_model.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata::reactor {
namespace {

using test::UsbDeviceModel;
using Bytes = std::vector<std::uint8_t>;
using SteadyClock = std::chrono::steady_clock;

// The engine's clock as the test sees it: a counter that moves 1 us per reading, so
// capture times are distinct and checkable without a real clock.
class CountingClock final : public Clock {
 public:
  std::int64_t now_ns() noexcept override { return now_.fetch_add(1000) + 1000; }
  void sleep_until(std::int64_t deadline_ns) noexcept override {
    std::int64_t now = now_.load();
    while (now < deadline_ns && !now_.compare_exchange_weak(now, deadline_ns)) {
    }
  }
  std::int64_t peek() const { return now_.load(); }

 private:
  std::atomic<std::int64_t> now_{1'000'000'000};
};

Frame device_frame(std::uint32_t index) {
  Frame f;
  f.marker_count = kReactorMarkers;
  for (std::size_t i = 0; i < kReactorMarkers; ++i) {
    const float t = static_cast<float>(index) / 30.0f;
    f.set_marker(i, Vec3f(80.0f * static_cast<float>(i) + 40.0f * std::sin(t + static_cast<float>(i)),
                          300.0f * std::cos(t), 900.0f + 10.0f * static_cast<float>(i)));
  }
  f.set_marker((index * 7) % kReactorMarkers, Vec3f(std::numeric_limits<float>::quiet_NaN(), 0, 0));
  return f;
}

Bytes device_packet(std::uint32_t index, std::uint32_t device_sequence) {
  return encode_packet(device_frame(index), device_sequence, index * 33333u);
}

bool same_markers(const Frame& expected, const Frame& actual) {
  if (expected.marker_count != actual.marker_count) return false;
  for (std::size_t i = 0; i < expected.marker_count; ++i) {
    if (expected.valid[i] != actual.valid[i]) return false;
    if (!expected.valid[i]) continue;
    for (int a = 0; a < 3; ++a) {
      if (std::bit_cast<std::uint32_t>(expected.position_mm[i][a]) !=
          std::bit_cast<std::uint32_t>(actual.position_mm[i][a])) {
        return false;
      }
    }
  }
  return true;
}

// Reads frames until `count` arrived or `budget` of wall time passed (a generous
// bound against hangs, not a timing requirement).
std::vector<Frame> read_frames(ReactorSource& source, std::size_t count,
                               std::chrono::seconds budget = std::chrono::seconds(30)) {
  std::vector<Frame> frames;
  const auto give_up = SteadyClock::now() + budget;
  Frame frame;
  while (frames.size() < count && SteadyClock::now() < give_up) {
    if (source.next_frame(frame, 20'000'000) == SourceStatus::kFrame) frames.push_back(frame);
  }
  return frames;
}

// The device model sends in bursts far faster than 30 Hz (one 16 KiB transfer holds
// 43 packets), so the frame queue is made big enough that none is dropped for lack
// of room: a loss here can only be the decoder's.
ReactorSourceConfig burst_config() {
  ReactorSourceConfig config;
  config.frame_queue = 1024;
  return config;
}

class ReactorUmockdev : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = std::make_unique<UsbDeviceModel>(kDefaultReactorUsbId.vendor, kDefaultReactorUsbId.product);
    ASSERT_TRUE(UsbDeviceModel::in_mock_environment())
        << "this test must run under umockdev-wrapper (ctest does that; by hand: umockdev-wrapper "
           "./reactor_umockdev_tests)";
  }
  void TearDown() override { model_.reset(); }

  std::unique_ptr<UsbDeviceModel> model_;
  CountingClock clock_;
};

TEST_F(ReactorUmockdev, FindsTheDeviceByVendorProductAndKeepsTransfersInFlight) {
  model_->add_bystander(0x1d6b, 0x0002, 1);  // a root-hub-like device nobody should open
  model_->plug(2);

  ReactorSourceConfig wrong;
  wrong.usb.id = UsbDeviceId{0x1209, 0x00ff};
  try {
    ReactorSource absent(wrong, clock_);
    FAIL() << "a source for an absent device must not start";
  } catch (const UsbError& e) {
    EXPECT_NE(std::string(e.what()).find("no USB device 1209:00ff is connected"), std::string::npos) << e.what();
  }

  ReactorSource source(burst_config(), clock_);
  EXPECT_TRUE(source.streaming());
  EXPECT_EQ(source.layout().count(), 30u);
  EXPECT_EQ(source.layout().labels.front(), "LFHD");
  Frame frame;
  for (int i = 0; i < 5; ++i) EXPECT_EQ(source.next_frame(frame, 5'000'000), SourceStatus::kTimeout);
  const auto model = model_->counters();
  EXPECT_EQ(model.claims, 1u);
  EXPECT_EQ(model.max_urbs_pending, 4u) << "four bulk-IN transfers should be in flight at once";
  EXPECT_EQ(source.reactor_counters().usb.connects, 1u);
}

TEST_F(ReactorUmockdev, RefusesADeviceWithoutABulkInEndpointSayingWhy) {
  model_->plug(2, /*bulk_in=*/false);
  try {
    ReactorSource source(burst_config(), clock_);
    FAIL() << "a device without a bulk-IN endpoint must be refused";
  } catch (const UsbError& e) {
    EXPECT_NE(std::string(e.what()).find("interface 0 of 1209:0001 (bus 1, address 2) has no bulk-IN endpoint"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(ReactorUmockdev, StreamedFramesComeOutIntact) {
  model_->plug(2);
  ReactorSource source(burst_config(), clock_);
  constexpr std::uint32_t kFrames = 300;  // 10 s of ReActor output at 30 Hz
  const std::int64_t clock_before = clock_.peek();
  // The device sends in bursts, as a producer at its own pace would.
  std::size_t read = 0;
  std::vector<Frame> frames;
  for (std::uint32_t i = 0; i < kFrames; ++i) {
    model_->send(device_packet(i, 500 + i));
    if (i % 30 == 29) {
      auto burst = read_frames(source, i + 1 - read);
      read += burst.size();
      frames.insert(frames.end(), burst.begin(), burst.end());
    }
  }
  ASSERT_EQ(frames.size(), kFrames);
  std::int64_t previous_capture = clock_before;
  for (std::uint32_t i = 0; i < kFrames; ++i) {
    EXPECT_TRUE(same_markers(device_frame(i), frames[i])) << "frame " << i;
    EXPECT_EQ(frames[i].sequence, 500u + i);
    EXPECT_GE(frames[i].capture_time_ns, previous_capture) << "capture times come from the injected clock";
    previous_capture = frames[i].capture_time_ns;
  }
  EXPECT_LE(previous_capture, clock_.peek());
  const ReactorCounters c = source.reactor_counters();
  EXPECT_EQ(c.source.frames, kFrames);
  EXPECT_EQ(c.source.bad_input, 0u);
  EXPECT_EQ(c.decoder.skipped_bytes, 0u);
  EXPECT_EQ(c.decoder.sequence_gaps, 0u);
  EXPECT_EQ(c.usb.bytes_received, kFrames * kReactorPacketBytes);
  EXPECT_EQ(c.dropped_frames, 0u);
}

TEST_F(ReactorUmockdev, TheCounterSeesADeliberateNewAndMalloc) { test::expect_deliberate_allocations_counted(); }

// The acquisition thread's allocations (the process's allocation counter, switched on for
// this thread: operator new, and, outside sanitizers, the malloc family, which is how
// libusb's own C allocations are seen).
TEST_F(ReactorUmockdev, StreamingAllocatesNothingInKataCode) {
  model_->plug(2);
  ReactorSource source(burst_config(), clock_);
  for (std::uint32_t i = 0; i < 30; ++i) model_->send(device_packet(i, i));
  ASSERT_EQ(read_frames(source, 30).size(), 30u);  // warm: the stream is up

  const ReactorCounters start = source.reactor_counters();
  AllocationCounts allocations;
  std::size_t frames = 0;
  Frame frame;
  // One packet at a time, as the device sends at 30 Hz: one transfer per frame.
  for (std::uint32_t i = 30; i < 330; ++i) {
    model_->send(device_packet(i, i));
    const auto give_up = SteadyClock::now() + std::chrono::seconds(30);
    while (frames < i - 29 && SteadyClock::now() < give_up) {
      SourceStatus status = SourceStatus::kTimeout;
      {
        const AllocationCountScope counting(AllocationCountScope::Threads::kCalling);
        status = source.next_frame(frame, 20'000'000);
        allocations += counting.counts();
      }
      if (status == SourceStatus::kFrame) ++frames;
    }
  }
  ASSERT_EQ(frames, 300u);
  const ReactorCounters end = source.reactor_counters();
  const std::uint64_t transfers = end.usb.transfers_completed - start.usb.transfers_completed;
  std::printf(
      "[ measured ] acquisition thread over 300 frames (%llu transfers): %llu operator new, "
      "%llu malloc family%s\n",
      static_cast<unsigned long long>(transfers), static_cast<unsigned long long>(allocations.operator_new),
      static_cast<unsigned long long>(allocations.malloc_family),
      malloc_counted() ? "" : " (not counted: sanitizer build)");
  EXPECT_EQ(allocations.operator_new, 0u) << "kata's code allocated on the frame path";
  // Shortfall, pinned: libusb 1.0.26 (linux_usbfs submit_bulk_transfer) callocs its
  // URB array in every libusb_submit_transfer, i.e. once per resubmitted transfer.
  // Nothing else may allocate: at most one C allocation per completed transfer.
  EXPECT_LE(allocations.malloc_family, transfers);
}

TEST_F(ReactorUmockdev, OneMegabyteOfRandomBytesCostsOnlyTheFramesItTouches) {
  model_->plug(2);
  ReactorSource source(burst_config(), clock_);
  std::mt19937 rng(20261213);
  Bytes garbage(1 << 20);
  for (auto& b : garbage) b = static_cast<std::uint8_t>(rng());

  // Frames 0-99, 1 MB between two packets (touches none), frames 100-199, frame 200
  // split by another 1 MB (touches exactly that one), frames 201-299.
  std::size_t touched = 0;
  for (std::uint32_t i = 0; i < 300; ++i) {
    const Bytes packet = device_packet(i, i);
    if (i == 100) model_->send(garbage);
    if (i == 200) {
      model_->send(packet.data(), 100);
      model_->send(garbage);
      model_->send(packet.data() + 100, packet.size() - 100);
      ++touched;
    } else {
      model_->send(packet);
    }
    if (i % 50 == 49) {
      // Keep the device from running far ahead of the reader.
      while (model_->queued_bytes() > 0) {
        Frame f;
        source.next_frame(f, 1'000'000);  // counted by the source; checked below
      }
    }
  }
  // Collect everything: 300 sent, `touched` of them damaged.
  std::vector<Frame> frames;
  Frame frame;
  const auto give_up = SteadyClock::now() + std::chrono::seconds(30);
  while (SteadyClock::now() < give_up && source.reactor_counters().source.frames < 300 - touched) {
    source.next_frame(frame, 20'000'000);
  }
  const ReactorCounters c = source.reactor_counters();
  const std::uint64_t lost = 300 - c.source.frames - c.dropped_frames;
  std::printf(
      "[ measured ] 2 MiB of random bytes in a 300-frame stream: %llu frames lost, %zu touched, "
      "%llu bytes skipped, %llu bad headers, %llu bad CRCs\n",
      static_cast<unsigned long long>(lost), touched, static_cast<unsigned long long>(c.decoder.skipped_bytes),
      static_cast<unsigned long long>(c.decoder.bad_header), static_cast<unsigned long long>(c.decoder.bad_crc));
  EXPECT_EQ(c.dropped_frames, 0u);
  EXPECT_EQ(lost, touched);
  EXPECT_EQ(c.decoder.missing_packets, touched);
  EXPECT_EQ(c.decoder.sequence_gaps, touched);
  EXPECT_GE(c.decoder.skipped_bytes, 2 * garbage.size() - 4096);
  EXPECT_LE(c.decoder.skipped_bytes, 2 * garbage.size() + kReactorPacketBytes);
}

TEST_F(ReactorUmockdev, FramesAfterGarbageAreIntactAndInOrder) {
  model_->plug(2);
  ReactorSource source(burst_config(), clock_);
  std::mt19937 rng(99);
  Bytes garbage(1 << 20);
  for (auto& b : garbage) b = static_cast<std::uint8_t>(rng());
  for (std::uint32_t i = 0; i < 10; ++i) model_->send(device_packet(i, i));
  const Bytes cut = device_packet(10, 10);
  model_->send(cut.data(), 200);
  model_->send(garbage);
  model_->send(cut.data() + 200, cut.size() - 200);
  for (std::uint32_t i = 11; i < 16; ++i) model_->send(device_packet(i, i));
  const auto frames = read_frames(source, 15);
  ASSERT_EQ(frames.size(), 15u);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const std::uint32_t i = k < 10 ? static_cast<std::uint32_t>(k) : static_cast<std::uint32_t>(k + 1);
    EXPECT_EQ(frames[k].sequence, i);
    EXPECT_TRUE(same_markers(device_frame(i), frames[k])) << "frame " << i;
  }
}

TEST_F(ReactorUmockdev, UnplugAndReplugResumeStreamingInTheSameProcess) {
  model_->plug(2);
  ReactorSourceConfig config = burst_config();
  config.usb.reconnect_interval_ns = 50'000'000;
  ReactorSource source(config, clock_);
  for (std::uint32_t i = 0; i < 50; ++i) model_->send(device_packet(i, 1000 + i));
  auto before = read_frames(source, 50);
  ASSERT_EQ(before.size(), 50u);

  // Half a packet goes out, then the cable is pulled.
  const Bytes half = device_packet(50, 1050);
  model_->send(half.data(), half.size() / 2);
  while (model_->queued_bytes() > 0) {
    Frame f;
    source.next_frame(f, 1'000'000);
  }
  model_->unplug();
  Frame frame;
  const auto give_up = SteadyClock::now() + std::chrono::seconds(10);
  while (source.counters().disconnects == 0 && SteadyClock::now() < give_up) {
    EXPECT_EQ(source.next_frame(frame, 10'000'000), SourceStatus::kTimeout);
  }
  ASSERT_EQ(source.counters().disconnects, 1u) << "the unplug was not noticed";
  EXPECT_FALSE(source.streaming());
  EXPECT_NE(source.last_disconnect_reason().find("LIBUSB_TRANSFER_NO_DEVICE"), std::string::npos)
      << source.last_disconnect_reason();
  // While the device is away the source keeps answering, with timeouts.
  for (int i = 0; i < 5; ++i) EXPECT_EQ(source.next_frame(frame, 20'000'000), SourceStatus::kTimeout);
  EXPECT_FALSE(source.streaming());

  // Replug: the kernel gives it a new address; the device restarts its count at 0.
  const std::uint64_t attempts_before = source.reactor_counters().usb.open_attempts;
  const auto replugged_at = SteadyClock::now();
  model_->plug(3);
  while (!source.streaming() && SteadyClock::now() < replugged_at + std::chrono::seconds(10)) {
    source.next_frame(frame, 10'000'000);
  }
  const double reconnect_ms = std::chrono::duration<double, std::milli>(SteadyClock::now() - replugged_at).count();
  ASSERT_TRUE(source.streaming()) << source.last_problem();
  const ReactorCounters after_replug = source.reactor_counters();
  std::printf("[ measured ] reconnect after replug: %.1f ms, %llu looks for the device after the replug\n",
              reconnect_ms, static_cast<unsigned long long>(after_replug.usb.open_attempts - attempts_before));
  // Reconnecting at once is by construction: libusb's hotplug notice of the arrival
  // makes the source look (without hotplug support it would look every 50 ms). Counted,
  // not timed (a loaded machine stretches wall time; see platform notes).
  EXPECT_LE(after_replug.usb.open_attempts - attempts_before, 2u);
  EXPECT_EQ(after_replug.usb.connects, 2u);

  for (std::uint32_t i = 0; i < 50; ++i) model_->send(device_packet(100 + i, i));
  const auto after = read_frames(source, 50);
  ASSERT_EQ(after.size(), 50u);
  for (std::uint32_t i = 0; i < 50; ++i) {
    EXPECT_TRUE(same_markers(device_frame(100 + i), after[i])) << "frame " << i << " after the replug";
  }
  // The source's sequence goes on increasing across the reconnect: last before + 1.
  EXPECT_EQ(after.front().sequence, before.back().sequence + 1);
  EXPECT_EQ(after.back().sequence, before.back().sequence + 50);
  const ReactorCounters c = source.reactor_counters();
  EXPECT_EQ(c.source.frames, 100u);
  EXPECT_EQ(c.source.disconnects, 1u);
  EXPECT_EQ(c.decoder.sequence_gaps, 0u) << "a reconnect is not a gap";
}

TEST_F(ReactorUmockdev, StartsWithoutTheDeviceWhenAskedAndPicksItUpLater) {
  ReactorSourceConfig config = burst_config();
  config.require_device = false;
  ReactorSource source(config, clock_);
  EXPECT_FALSE(source.streaming());
  EXPECT_NE(source.last_problem().find("no USB device 1209:0001"), std::string::npos) << source.last_problem();
  Frame frame;
  EXPECT_EQ(source.next_frame(frame, 20'000'000), SourceStatus::kTimeout);
  model_->plug(4);
  for (std::uint32_t i = 0; i < 3; ++i) model_->send(device_packet(i, i));
  const auto frames = read_frames(source, 3, std::chrono::seconds(10));
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_TRUE(same_markers(device_frame(2), frames[2]));
}

// A kiosk switched on before its device: the device is taken on libusb's hotplug notice
// (udev, here umockdev's uevent), not at the next periodic look, which is set an hour
// away so that only the notice can explain the open.
TEST_F(ReactorUmockdev, ADevicePluggedAfterTheStartIsTakenOnItsHotplugNotice) {
  ReactorSourceConfig config = burst_config();
  config.require_device = false;
  config.usb.reconnect_interval_ns = 3'600'000'000'000;
  config.usb.hotplug_interval_ns = 3'600'000'000'000;
  ReactorSource source(config, clock_);
  ASSERT_TRUE(source.hotplug()) << "libusb announces no arrivals here (no udev hotplug support)";
  EXPECT_FALSE(source.streaming());
  Frame frame;
  EXPECT_EQ(source.next_frame(frame, 20'000'000), SourceStatus::kTimeout);
  const std::uint64_t looks_before = source.reactor_counters().usb.open_attempts;
  model_->plug(5);
  const auto give_up = SteadyClock::now() + std::chrono::seconds(10);
  while (!source.streaming() && SteadyClock::now() < give_up) source.next_frame(frame, 10'000'000);
  ASSERT_TRUE(source.streaming()) << source.last_problem();
  const ReactorCounters c = source.reactor_counters();
  EXPECT_GE(c.usb.hotplug_arrivals, 1u);
  EXPECT_GE(c.usb.open_attempts - looks_before, 1u);
  EXPECT_LE(c.usb.open_attempts - looks_before, c.usb.hotplug_arrivals) << "every look came from a notice";
  for (std::uint32_t i = 0; i < 3; ++i) model_->send(device_packet(i, i));
  const auto frames = read_frames(source, 3, std::chrono::seconds(10));
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_TRUE(same_markers(device_frame(2), frames[2]));
}

}  // namespace
}  // namespace kata::reactor
