// SerialPoseSink over real termios on a pty pair: the sink opens the slave's path, as
// it would /dev/ttyUSB0; the test reads the master, as the display would, and decodes
// with the project's decoder. The pty starts in the kernel's default cooked mode
// (ONLCR, ICANON, IXON, ISIG...), so it is the sink's raw setup that keeps 0x0A, 0x0D,
// 0x03, 0x11 and 0x13 intact. (A pty master's own line discipline is raw by construction;
// termios calls on the master fd act on the slave.)
#include "hal/serial/serial_pose_sink.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/protocol/cobs.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "engine/protocol/pose_stream.hpp"
#include "tests/hal/net/manual_clock.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata::serial {
namespace {

std::vector<std::string> g_log;
void record_log(const char* line) noexcept { g_log.emplace_back(line); }

std::size_t log_lines_containing(const std::string& text) {
  std::size_t n = 0;
  for (const auto& line : g_log) n += line.find(text) != std::string::npos ? 1 : 0;
  return n;
}

class Pty {
 public:
  Pty() {
    char name[256] = {};
    if (::openpty(&master_, &slave_, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    path_ = name;
    ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  }
  ~Pty() { close(); }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;

  const std::string& path() const { return path_; }
  int master() const { return master_; }
  int slave() const { return slave_; }
  // Tears the pair down: the device is gone, like an unplugged USB adapter.
  void close() {
    if (master_ >= 0) ::close(master_);
    if (slave_ >= 0) ::close(slave_);
    master_ = slave_ = -1;
  }
  // Whatever the master can read within timeout_ms (returns early once `want` bytes came).
  std::vector<std::uint8_t> read(std::size_t want, int timeout_ms) {
    std::vector<std::uint8_t> got;
    std::array<std::uint8_t, 4096> chunk{};
    while (got.size() < want) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, timeout_ms) != 1) break;
      const ssize_t n = ::read(master_, chunk.data(), chunk.size());
      if (n <= 0) break;
      got.insert(got.end(), chunk.begin(), chunk.begin() + n);
    }
    return got;
  }

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string path_;
};

// Reads the master until the decoder has yielded `count` more packets (or 2 s passed
// without a byte), handing each to on_packet.
template <class OnPacket>
void read_packets(Pty& pty, PoseStreamDecoder& decoder, std::uint64_t count, OnPacket&& on_packet) {
  const std::uint64_t target = decoder.counters().packets + count;
  while (decoder.counters().packets < target) {
    const std::vector<std::uint8_t> chunk = pty.read(1, 2000);
    if (chunk.empty()) return;
    decoder.feed_stream(chunk, on_packet);
  }
}

// A stable device name (like /dev/serial/by-id/...) in a folder of its own, removed
// with it: it points at a pty while the device is there and is gone while it is not, as
// udev keeps a by-id link. A pty's own /dev/pts number is handed to the next pty any
// process opens, so a test that reopens after a close must give the sink this name,
// never the pty's path: a reopen would find that other pty (a parallel test's).
class StableName {
 public:
  explicit StableName(const std::string& tag)
      : dir_(std::filesystem::temp_directory_path() / ("kata_serial_" + tag + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~StableName() {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  StableName(const StableName&) = delete;
  StableName& operator=(const StableName&) = delete;

  std::string path() const { return (dir_ / "display").string(); }
  void point_at(const std::string& device) const { std::filesystem::create_symlink(device, dir_ / "display"); }
  void remove() const { std::filesystem::remove(dir_ / "display"); }

 private:
  std::filesystem::path dir_;
};

// The sink opens and closes on its reopener thread; send() picks the result up at its
// next call. These wait for the thread in real time (at most 2 s), the injected clock
// standing still, so that the counts stay those of the clock's schedule.
void wait_for_reopener(const SerialPoseSink& sink) {
  for (int i = 0; i < 2000 && sink.reopen_in_flight(); ++i) ::usleep(1000);
}

// Sends `packet` until it goes out (the first try may only request the reopening).
bool send_once_reopened(SerialPoseSink& sink, std::span<const std::uint8_t> packet) {
  for (int i = 0; i < 2000; ++i) {
    if (sink.send(packet)) return true;
    wait_for_reopener(sink);
  }
  return false;
}

// Packets whose bytes include the ones a cooked tty would eat or rewrite.
PosePacket awkward_packet(std::uint32_t s) {
  PosePacket p;
  p.sequence = s;
  p.flags = static_cast<std::uint8_t>(s % 16);
  p.motion = static_cast<std::uint16_t>(s % 2 == 0 ? 0x0D03 : 0x0A00);
  p.primitive = static_cast<std::uint16_t>(s % 3 == 0 ? 0x1113 : 0x0000);
  p.capture_time_ns = 0x0D0A03000D0A0300ull + s;
  p.send_time_ns = 0x1100130000000000ull + s;
  p.actor_frame = 0x7F1C0D0Au ^ s;
  p.estimate = 0.0f;
  p.score = static_cast<float>(s) * 0.001f;
  return p;
}

std::array<std::uint8_t, kPosePacketBytes> bytes_of(const PosePacket& p) {
  std::array<std::uint8_t, kPosePacketBytes> b{};
  encode_pose_packet(p, b);
  return b;
}

TEST(SerialPoseSink, PutsTheLineInRawModeAtTheRequestedBaud) {
  Pty pty;
  termios before{};
  ASSERT_EQ(::tcgetattr(pty.slave(), &before), 0);
  ASSERT_NE(before.c_lflag & ICANON, 0u) << "the test expects a cooked pty to begin with";
  test::ManualClock clock;
  SerialPoseSink sink({pty.path(), 921600}, clock, record_log);
  termios after{};
  ASSERT_EQ(::tcgetattr(pty.slave(), &after), 0);
  EXPECT_EQ(after.c_lflag & (ICANON | ECHO | ISIG | IEXTEN), 0u);
  EXPECT_EQ(after.c_oflag & OPOST, 0u);
  EXPECT_EQ(after.c_iflag & (IXON | ICRNL | INLCR | ISTRIP), 0u);
  EXPECT_EQ(after.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_NE(after.c_cflag & CLOCAL, 0u);
  EXPECT_EQ(::cfgetospeed(&after), static_cast<speed_t>(B921600));
  EXPECT_TRUE(sink.connected());
}

TEST(SerialPoseSink, ASecondWriterOnTheSameLineIsRefused) {
  // Two instances on one line would interleave their frames; the second is told why.
  Pty pty;
  test::ManualClock clock;
  SerialPoseSink first({pty.path(), 115200}, clock, record_log);
  try {
    SerialPoseSink second({pty.path(), 115200}, clock, record_log);
    ADD_FAILURE() << "a second sink opened the same line";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("in use by another process"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(first.connected());
}

TEST(SerialPoseSink, ADeviceAbsentAtStartIsOpenedWhenItAppears) {
  const StableName name("late");
  test::ManualClock clock(0);
  constexpr std::int64_t kInterval = 250'000'000;
  SerialPoseSink sink({name.path(), 115200, kInterval}, clock, record_log);
  EXPECT_FALSE(sink.connected());
  EXPECT_FALSE(sink.send(bytes_of(awkward_packet(0))));  // nothing there yet: counted, not thrown
  Pty pty;
  name.point_at(pty.path());
  clock.advance(kInterval);
  EXPECT_TRUE(send_once_reopened(sink, bytes_of(awkward_packet(1))));
  EXPECT_TRUE(sink.connected());
  PoseStreamDecoder decoder;
  std::vector<std::uint32_t> got;
  read_packets(pty, decoder, 1, [&](const PosePacket& p) { got.push_back(p.sequence); });
  EXPECT_EQ(got, (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(sink.counters().reopens, 1u);
}

TEST(SerialPoseSink, ThreeThousandPacketsArriveByteExact) {
  Pty pty;
  test::ManualClock clock;
  SerialPoseSink sink({pty.path(), 115200}, clock, record_log);
  PoseStreamDecoder decoder;
  CobsFrameReader frames;
  constexpr std::uint32_t kPackets = 3000;
  std::uint32_t exact = 0;
  std::uint64_t wire_bytes = 0;
  for (std::uint32_t s = 0; s < kPackets; ++s) {
    const auto sent = bytes_of(awkward_packet(s));
    ASSERT_TRUE(sink.send(sent)) << "packet " << s;
    // Read this packet's frame before sending the next, so the pty never fills.
    std::vector<std::uint8_t> got;
    std::size_t framed_here = 0;
    while (framed_here == 0) {
      const std::vector<std::uint8_t> chunk = pty.read(1, 2000);
      ASSERT_FALSE(chunk.empty()) << "packet " << s << " did not arrive";
      wire_bytes += chunk.size();
      frames.feed(chunk, [&](std::span<const std::uint8_t> frame) {
        ++framed_here;
        if (frame.size() == sent.size() && std::equal(frame.begin(), frame.end(), sent.begin())) ++exact;
      });
      decoder.feed_stream(chunk, [](const PosePacket&) {});
    }
    ASSERT_EQ(framed_here, 1u) << "packet " << s;
  }
  EXPECT_EQ(exact, kPackets);
  EXPECT_EQ(wire_bytes, kPackets * (kPosePacketBytes + 2)) << "49-byte COBS frame + delimiter each";
  EXPECT_EQ(decoder.counters().packets, kPackets);
  EXPECT_EQ(decoder.counters().missing, 0u);
  EXPECT_EQ(decoder.counters().rejected_total(), 0u);
  EXPECT_EQ(decoder.counters().framing_errors, 0u);
  EXPECT_EQ(sink.counters().packets, kPackets);
  EXPECT_EQ(sink.counters().failures, 0u);
}

TEST(SerialPoseSink, AFullBufferDropsPacketsButNeverCorruptsOnes) {
  g_log.clear();
  Pty pty;
  test::ManualClock clock;
  SerialPoseSink sink({pty.path(), 115200}, clock, record_log);
  // Nobody reads: the pty's buffers fill and writes start to fail (EAGAIN) or tear.
  constexpr std::uint32_t kPackets = 20000;
  for (std::uint32_t s = 0; s < kPackets; ++s) sink.send(bytes_of(awkward_packet(s)));
  const SinkCounters c = sink.counters();
  ASSERT_GT(c.failures, 0u) << "the pty never filled: the test proves nothing";
  EXPECT_EQ(c.packets + c.failures, kPackets);
  RecordProperty("written_whole", static_cast<int>(c.packets));
  RecordProperty("busy", static_cast<int>(sink.faults().busy));
  RecordProperty("torn", static_cast<int>(sink.faults().torn));
  EXPECT_EQ(sink.faults().busy + sink.faults().torn, c.failures);
  EXPECT_EQ(log_lines_containing("output buffer full"), 1u);
  // Then the display catches up, and one more packet goes out.
  PoseStreamDecoder decoder;
  std::uint64_t intact = 0;
  const auto count_intact = [&](const PosePacket& p) { intact += p == awkward_packet(p.sequence) ? 1 : 0; };
  for (std::vector<std::uint8_t> chunk = pty.read(1 << 20, 200); !chunk.empty(); chunk = pty.read(1 << 20, 200)) {
    decoder.feed_stream(chunk, count_intact);
  }
  ASSERT_TRUE(sink.send(bytes_of(awkward_packet(kPackets))));
  read_packets(pty, decoder, 1, count_intact);
  EXPECT_EQ(decoder.counters().packets, c.packets + 1) << "every packet counted as sent arrives";
  EXPECT_EQ(intact, c.packets + 1);
  // A torn frame, cut off by the sink's resync delimiter, is either not COBS or decodes
  // to fewer than 48 bytes; nothing else may be rejected.
  EXPECT_EQ(decoder.counters().rejected_total(), decoder.counters().rejected_of(PoseDecodeError::kShort));
  EXPECT_LE(decoder.counters().framing_errors + decoder.counters().rejected_of(PoseDecodeError::kShort),
            sink.faults().torn);
}

TEST(SerialPoseSink, AVanishedDeviceIsCountedLoggedOnceAndReopened) {
  g_log.clear();
  // The sink opens a stable name (like /dev/serial/by-id/...) that points at the pty.
  const StableName name("vanish");
  auto pty = std::make_unique<Pty>();
  name.point_at(pty->path());
  test::ManualClock clock(0);
  constexpr std::int64_t kInterval = 250'000'000;
  SerialPoseSink sink({name.path(), 115200, kInterval}, clock, record_log);

  PoseStreamDecoder decoder;
  std::uint32_t s = 0;
  for (; s < 100; ++s) {
    ASSERT_TRUE(sink.send(bytes_of(awkward_packet(s))));
    read_packets(*pty, decoder, 1, [](const PosePacket&) {});
  }
  EXPECT_EQ(decoder.counters().packets, 100u);

  // Mid-stream, the device goes away, and its stable name with it: every send fails,
  // fast, and is counted.
  pty->close();
  name.remove();
  std::uint32_t failed = 0;
  for (int i = 0; i < 300; ++i, ++s) {
    clock.advance(10'000'000);  // 3 s of 10 ms periods
    failed += sink.send(bytes_of(awkward_packet(s))) ? 0 : 1;
    wait_for_reopener(sink);
  }
  EXPECT_EQ(failed, 300u);
  EXPECT_FALSE(sink.connected());
  EXPECT_EQ(sink.faults().vanished, 1u);
  EXPECT_EQ(sink.counters().failures, 300u);
  // Reopen attempts at most every 250 ms of 3 s: no more than 12.
  EXPECT_GE(sink.faults().reopen_failures, 10u);
  EXPECT_LE(sink.faults().reopen_failures, 12u);
  EXPECT_EQ(log_lines_containing("device vanished"), 1u);
  EXPECT_EQ(log_lines_containing("reopen failed"), 1u);

  // The device comes back under the same name: the sink reopens it on its schedule.
  auto replugged = std::make_unique<Pty>();
  name.point_at(replugged->path());
  clock.advance(kInterval);
  PoseStreamDecoder after;
  std::vector<std::uint32_t> seen;
  for (int i = 0; i < 50; ++i, ++s) {
    ASSERT_TRUE(i == 0 ? send_once_reopened(sink, bytes_of(awkward_packet(s))) : sink.send(bytes_of(awkward_packet(s))))
        << i;
    read_packets(*replugged, after, 1, [&](const PosePacket& p) {
      if (p == awkward_packet(p.sequence)) seen.push_back(p.sequence);
    });
  }
  EXPECT_TRUE(sink.connected());
  EXPECT_EQ(sink.counters().reopens, 1u);
  EXPECT_EQ(seen.size(), 50u);
  EXPECT_EQ(after.counters().missing, 0u);
  EXPECT_EQ(after.counters().framing_errors, 0u);
  EXPECT_EQ(log_lines_containing("reopened"), 1u);
}

TEST(SerialPoseSink, AHangupIsAVanishAndTheSameDeviceReopens) {
  g_log.clear();
  Pty pty;
  test::ManualClock clock(0);
  SerialPoseSink sink({pty.path(), 115200, 100'000'000}, clock, record_log);
  PoseStreamDecoder decoder;
  std::vector<std::uint32_t> seen;
  const auto collect = [&](const PosePacket& p) { seen.push_back(p.sequence); };
  ASSERT_TRUE(sink.send(bytes_of(awkward_packet(0))));
  read_packets(pty, decoder, 1, collect);  // before the hangup, which flushes the line
  // A hangup of the slave tty (what carrier loss does): every open descriptor of it,
  // the sink's included, now fails with EIO. Needs CAP_SYS_ADMIN (the tests run as root).
  ASSERT_EQ(::ioctl(pty.slave(), TIOCVHANGUP), 0) << "TIOCVHANGUP refused: " << std::strerror(errno);
  EXPECT_FALSE(sink.send(bytes_of(awkward_packet(1))));
  EXPECT_EQ(sink.faults().vanished, 1u);
  wait_for_reopener(sink);  // the vanished descriptor closed
  EXPECT_FALSE(sink.send(bytes_of(awkward_packet(2)))) << "no reopen before the interval";
  EXPECT_FALSE(sink.reopen_in_flight());
  clock.advance(100'000'000);
  // The send that finds the attempt due only hands it to the reopener thread: the
  // open() and the termios set-up are not made on the sender's (the control) thread.
  EXPECT_FALSE(sink.send(bytes_of(awkward_packet(3))));
  ASSERT_TRUE(send_once_reopened(sink, bytes_of(awkward_packet(3))));
  EXPECT_EQ(sink.counters().reopens, 1u);
  read_packets(pty, decoder, 1, collect);
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{0, 3}));
}

std::uint64_t g_counted_lines = 0;
void count_line(const char*) noexcept { ++g_counted_lines; }

TEST(SerialPoseSink, TheCounterSeesADeliberateNewAndMalloc) { test::expect_deliberate_allocations_counted(); }

TEST(SerialPoseSink, SendingNeverAllocatesNotEvenWhileTheDeviceIsGone) {
  const StableName name("alloc");  // it vanishes with the device
  auto pty = std::make_unique<Pty>();
  name.point_at(pty->path());
  test::ManualClock clock(0);
  SerialPoseSink sink({name.path(), 115200, 50'000'000}, clock, count_line);
  std::vector<std::array<std::uint8_t, kPosePacketBytes>> packets;
  for (std::uint32_t s = 0; s < 1000; ++s) packets.push_back(bytes_of(awkward_packet(s)));
  PoseStreamDecoder decoder;
  std::uint64_t allocations = 0;
  for (std::uint32_t s = 0; s < 500; ++s) {
    bool sent = false;
    {
      const AllocationCountScope counting;
      sent = sink.send(packets[s]);
      allocations += counting.allocations();
    }
    ASSERT_TRUE(sent);
    read_packets(*pty, decoder, 1, [](const PosePacket&) {});
  }
  pty->close();  // vanish, failed reopens (on the reopener thread, which the count sees too), logging
  name.remove();
  for (std::uint32_t s = 500; s < 1000; ++s) {
    clock.advance(10'000'000);
    {
      const AllocationCountScope counting;
      sink.send(packets[s]);
      allocations += counting.allocations();
    }
    wait_for_reopener(sink);
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(sink.counters().packets, 500u);
  EXPECT_EQ(sink.counters().failures, 500u);
  EXPECT_GE(sink.faults().reopen_failures, 90u);
  EXPECT_EQ(g_counted_lines, 2u) << "vanished, reopen failed: once each";
}

TEST(SerialPoseSink, RefusesUnsupportedBaudsAndMissingDevicesClearly) {
  test::ManualClock clock;
  try {
    SerialPoseSink sink({"/dev/null", 12345}, clock, record_log);
    ADD_FAILURE() << "accepted 12345 baud";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("12345"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("115200"), std::string::npos) << e.what();
  }
  {
    // A device that is not there is waited for (it may be plugged in later), not refused.
    g_log.clear();
    SerialPoseSink sink({"/dev/kata-no-such-tty", 115200}, clock, record_log);
    EXPECT_FALSE(sink.connected());
    EXPECT_EQ(log_lines_containing("/dev/kata-no-such-tty: waiting for the device"), 1u);
  }
  try {
    SerialPoseSink sink({"/dev/null", 115200}, clock, record_log);
    ADD_FAILURE() << "opened /dev/null as a terminal";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a terminal"), std::string::npos) << e.what();
  }
}

TEST(SerialPoseSink, ParsesDeviceAndBaudSpecs) {
  SerialSpec s = parse_serial_spec("/dev/ttyUSB0");
  EXPECT_EQ(s.device, "/dev/ttyUSB0");
  EXPECT_EQ(s.baud, 115200);
  s = parse_serial_spec("/dev/ttyAMA0@921600");
  EXPECT_EQ(s.device, "/dev/ttyAMA0");
  EXPECT_EQ(s.baud, 921600);
  EXPECT_THROW(parse_serial_spec("/dev/ttyS0@1200"), std::invalid_argument);
  EXPECT_THROW(parse_serial_spec("/dev/ttyS0@fast"), std::invalid_argument);
  EXPECT_THROW(parse_serial_spec("/dev/ttyS0@"), std::invalid_argument);
  EXPECT_THROW(parse_serial_spec("@115200"), std::invalid_argument);
  EXPECT_TRUE(is_supported_baud(9600));
  EXPECT_FALSE(is_supported_baud(0));
}

}  // namespace
}  // namespace kata::serial
