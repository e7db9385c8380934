// NatNetSource against a server made of the real Motive 2.1 packets (natnet_test_server):
// the handshake, the layout named from the model definitions, the markers where the
// real frame puts them (mm, Z up), multicast on the loopback interface and unicast with
// keep-alives, damaged packets counted, a model change, and a server that goes away
// for 2 s and comes back. Real sockets, real time; the data port is Motive's 1511, so
// these tests hold the resource lock natnet_data_port (ctest runs them one at a time).
#include "hal/natnet/natnet_source.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "platform/linux/monotonic_clock.hpp"
#include "tests/hal/natnet/natnet_test_server.hpp"
#include "tests/hal/net/manual_clock.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tests/support/mocap_data.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata::natnet {
namespace {

std::vector<std::string> lines;
void record_line(const char* line) noexcept { lines.emplace_back(line); }
void quiet(const char*) noexcept {}

NatNetSourceOptions options_for(const test::NatNetTestServer& server) {
  NatNetSourceOptions options;
  options.server = net::HostPort{"127.0.0.1", server.command_port()};
  options.local_address = "127.0.0.1";
  return options;
}

// Reads frames for about `seconds`; returns how many came.
std::size_t read_for(NatNetSource& source, double seconds, Frame& last) {
  MonotonicClock clock;
  const std::int64_t end = clock.now_ns() + static_cast<std::int64_t>(seconds * 1e9);
  std::size_t frames = 0;
  Frame f;
  while (clock.now_ns() < end) {
    if (source.next_frame(f, 50'000'000) == SourceStatus::kFrame) {
      ++frames;
      last = f;
    }
  }
  return frames;
}

class NatNetSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    lines.clear();
    if (!std::filesystem::is_directory(test::natnet_dir())) {
      FAIL() << "the real NatNet packets are not at '" << test::natnet_dir()
             << "': set KATA_NATNET_DIR to the folder of ../shared/data/natnet";
    }
  }
  test::NatNetTestServerOptions server_options(bool unicast = false) const {
    return {.packets_dir = test::natnet_dir(), .unicast = unicast};
  }
  MonotonicClock clock_;
};

TEST_F(NatNetSourceTest, MulticastFramesCarryTheRigidBodysFiveMarkersInMillimetresZUp) {
  test::NatNetTestServer server(server_options());
  NatNetSource source(options_for(server), clock_, record_line);
  EXPECT_FALSE(source.unicast());
  EXPECT_STREQ(source.server_info().application_name.data(), "Motive");
  EXPECT_EQ(source.server_info().data_port, 1511);
  EXPECT_EQ(source.layout().labels,
            (std::vector<std::string>{"RaceQuad:Marker1", "RaceQuad:Marker2", "RaceQuad:Marker3", "RaceQuad:Marker4",
                                      "RaceQuad:Marker5"}));
  EXPECT_NEAR(source.rate_hz(), 120.0, 0.5);
  Frame last;
  const std::size_t frames = read_for(source, 1.0, last);
  EXPECT_GE(frames, 100u);  // 120 Hz, on a shared machine
  ASSERT_EQ(last.marker_count, 5u);
  // The capture's marker 1 at (0.1272162, 1.5050275, -0.8858284) m, Y up.
  ASSERT_TRUE(last.valid[0]);
  EXPECT_NEAR(last.position_mm[0].x(), 127.2162, 1e-3);
  EXPECT_NEAR(last.position_mm[0].y(), 885.8284, 1e-3);
  EXPECT_NEAR(last.position_mm[0].z(), 1505.0275, 1e-3);
  EXPECT_NEAR(last.position_mm[4].z(), 1414.6513, 1e-3);  // marker 5's y
  for (std::size_t m = 0; m < 5; ++m) EXPECT_TRUE(last.valid[m]) << m;
  const NatNetCounts counts = source.counts();
  EXPECT_EQ(counts.frames, frames);
  EXPECT_EQ(counts.bad_packets, 0u);
  EXPECT_EQ(counts.frame_gaps, 0u);
  EXPECT_EQ(counts.unknown_markers, 0u);  // 50007 is of no model: skipped, not unknown
  EXPECT_GE(counts.echo_replies, 1u);
  // The test server stamps exposure 4.6 ms before it sends: the estimate sees that.
  EXPECT_GT(counts.latency_ns, 4'000'000u);
  EXPECT_LT(counts.latency_ns, 30'000'000u);
  EXPECT_EQ(server.keepalives(), 0u);  // multicast needs none
}

TEST_F(NatNetSourceTest, UnicastFramesComeToTheCommandSocketWhichKeepsTheServerAlive) {
  test::NatNetTestServer server(server_options(true));
  NatNetSource source(options_for(server), clock_, record_line);
  EXPECT_TRUE(source.unicast());
  Frame last;
  EXPECT_GE(read_for(source, 1.5, last), 120u);
  EXPECT_GE(server.keepalives(), 1u);
  EXPECT_TRUE(last.valid[2]);
}

TEST_F(NatNetSourceTest, DamagedPacketsAreCountedAndAModelChangeRequestsTheDefinitionsAgain) {
  test::NatNetTestServer server(server_options());
  NatNetSource source(options_for(server), clock_, record_line);
  const std::uint64_t requests = server.model_requests();
  server.send_damaged_packets();
  server.flag_models_changed();
  Frame last;
  EXPECT_GE(read_for(source, 0.5, last), 40u);
  const NatNetCounts counts = source.counts();
  EXPECT_EQ(counts.bad_packets, 2u);
  EXPECT_EQ(source.refused(DecodeError::kTruncated), 1u);
  EXPECT_EQ(source.refused(DecodeError::kShort), 1u);
  EXPECT_EQ(server.model_requests(), requests + 1);
  EXPECT_EQ(counts.model_changes, 1u);
  EXPECT_TRUE(last.valid[0]);  // the layout mapped again, by name
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines[0].find("refused"), std::string::npos) << lines[0];
}

TEST_F(NatNetSourceTest, AServerLostFor2sIsReconnectedWithoutARestart) {
  test::NatNetTestServer server(server_options());
  NatNetSource source(options_for(server), clock_, record_line);
  Frame last;
  ASSERT_GE(read_for(source, 0.5, last), 40u);
  const std::uint64_t connects = server.connects();
  server.set_paused(true);
  // Frames the server sent before it paused may still wait in the socket's buffer (on a
  // loaded machine the test reads them late): they are real frames, read them first.
  Frame f;
  int buffered = 0;
  while (source.next_frame(f, 33'000'000) == SourceStatus::kFrame) ASSERT_LT(++buffered, 200);
  // The loop goes on calling next_frame with its own timeout: each call returns within it.
  const std::int64_t begin = clock_.now_ns();
  std::int64_t longest_call = 0;
  while (clock_.now_ns() - begin < 2'000'000'000) {
    const std::int64_t before = clock_.now_ns();
    EXPECT_EQ(source.next_frame(f, 33'000'000), SourceStatus::kTimeout);
    longest_call = std::max(longest_call, clock_.now_ns() - before);
  }
  EXPECT_LT(longest_call, 33'000'000 + 20'000'000);  // the timeout, and some scheduling slack
  EXPECT_EQ(source.counts().lost, 1u);
  server.set_paused(false);
  EXPECT_GE(read_for(source, 1.0, last), 60u);
  const NatNetCounts counts = source.counts();
  EXPECT_EQ(counts.lost, 1u);
  EXPECT_GE(counts.reconnects, 1u);
  EXPECT_GT(server.connects(), connects);  // it said NAT_CONNECT again
  EXPECT_GE(counts.frame_gaps, 200u);      // the frames the paused server numbered but never sent
  EXPECT_TRUE(last.valid[0]);
}

TEST_F(NatNetSourceTest, ABurstOfBadDatagramsDoesNotHoldTheCallerPastItsTimeout) {
  test::NatNetTestServer server(server_options());
  test::ManualClock clock(1'000'000'000, 1000);  // 1 us a reading: a deadline is a count of readings
  NatNetSource source(options_for(server), clock, quiet);
  Frame f;
  std::size_t frames = 0;
  for (int i = 0; i < 2000 && frames == 0; ++i) frames += source.next_frame(f, 10'000'000) == SourceStatus::kFrame;
  ASSERT_GT(frames, 0u) << "no frame from the test server";
  server.set_paused(true);
  int buffered = 0;
  while (source.next_frame(f, 30'000'000) == SourceStatus::kFrame) ASSERT_LT(++buffered, 200);
  // 200 datagrams of no message, all waiting in the data socket before the call.
  const int sender = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(sender, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(1511);  // the data port the real server info names
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  constexpr std::uint64_t kBurst = 200;
  const std::uint8_t junk[4] = {0xde, 0xad, 0xbe, 0xef};
  for (std::uint64_t i = 0; i < kBurst; ++i) {
    ASSERT_EQ(::sendto(sender, junk, sizeof junk, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(sizeof junk));
  }
  ::close(sender);
  const std::uint64_t before = source.counts().bad_packets;
  // 50 us: some 50 readings of the clock.
  EXPECT_EQ(source.next_frame(f, 50'000), SourceStatus::kTimeout);
  const std::uint64_t first_call = source.counts().bad_packets - before;
  EXPECT_GT(first_call, 0u);
  EXPECT_LT(first_call, kBurst) << "one call read the whole burst: the drain ignored its deadline";
  // The next calls read the rest.
  for (int i = 0; i < 100 && source.counts().bad_packets - before < kBurst; ++i) source.next_frame(f, 50'000);
  EXPECT_EQ(source.counts().bad_packets - before, kBurst);
}

TEST_F(NatNetSourceTest, ReadingFramesAllocatesNothing) {
  test::NatNetTestServer server(server_options());
  NatNetSource source(options_for(server), clock_, quiet);  // the recording log would allocate
  server.send_damaged_packets();
  server.flag_models_changed();  // the definitions decoded again, into their own storage
  Frame f;
  std::size_t frames = 0;
  std::uint64_t allocations = 0;
  {
    const AllocationCountScope counting(AllocationCountScope::Threads::kCalling);
    const std::int64_t end = clock_.now_ns() + 700'000'000;
    while (clock_.now_ns() < end) frames += source.next_frame(f, 50'000'000) == SourceStatus::kFrame;
    allocations = counting.allocations();
  }
  EXPECT_GE(frames, 60u);
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(source.counts().model_changes, 1u);
}

TEST_F(NatNetSourceTest, NoServerIsAClearError) {
  NatNetSourceOptions options;
  options.server = net::HostPort{"127.0.0.1", 9};  // discard: nobody answers
  options.answer_timeout_ns = 100'000'000;
  options.attempts = 2;
  try {
    NatNetSource source(options, clock_, record_line);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no NAT_SERVERINFO answer to 2 NAT_CONNECT"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace kata::natnet
