// UdpControlReceiver over real UDP on loopback with the real HMAC-SHA256: what is
// accepted and delivered, and every kind of refusal counted and ignored.
#include "hal/net/udp_control_receiver.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/loop/spsc_queue.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "tests/engine/protocol/counting_mac.hpp"
#include "tests/hal/net/control_test_support.hpp"
#include "tests/hal/net/manual_clock.hpp"

namespace kata::net {
namespace {

using test::LoopbackSender;
using test::pump_until;
using test::signed_datagram;

std::vector<std::string> g_log;
void record_log(const char* line) noexcept { g_log.emplace_back(line); }

constexpr std::int64_t kStartWallNs = 1'765'584'000'000'000'000;  // 2025-12-13, as CLOCK_REALTIME ns
constexpr std::int64_t kSecond = 1'000'000'000;
constexpr std::uint8_t kStart = static_cast<std::uint8_t>(KioskCommand::kStartSession);
constexpr std::uint8_t kAttract = static_cast<std::uint8_t>(KioskCommand::kAttract);

std::uint64_t at(std::int64_t offset_ns) { return static_cast<std::uint64_t>(kStartWallNs + offset_ns); }

using test::CountingMac;  // counts the tags checked: which rejections come before the MAC

class ControlReceiverTest : public ::testing::Test {
 protected:
  void SetUp() override { g_log.clear(); }

  ControlReceiverOptions options(std::vector<ControlPeer> peers = {{"127.0.0.1", 0}}) {
    ControlReceiverOptions o;
    o.bind = {"127.0.0.1", 0};
    o.peers = std::move(peers);
    o.freshness_window_ns = 30 * kSecond;
    o.log_interval_ns = 10 * kSecond;
    o.wall_clock = &wall;
    o.monotonic_clock = &monotonic;
    o.log = record_log;
    return o;
  }

  std::vector<KioskCommand> delivered() {
    std::vector<KioskCommand> out;
    KioskCommand command;
    while (queue.try_pop(command)) out.push_back(command);
    return out;
  }

  test::ManualClock wall{kStartWallNs};
  test::ManualClock monotonic{5 * kSecond};
  HmacSha256 mac{test::test_key()};
  HmacSha256 sender_mac{test::test_key()};  // the sender's own instance of the same key
  SpscQueue<KioskCommand> queue{16};
};

TEST_F(ControlReceiverTest, AcceptsAndDeliversSignedCommandsFromAPeer) {
  UdpControlReceiver receiver(options(), mac, deliver_to_queue(queue));
  LoopbackSender sender;
  sender.send(signed_datagram(sender_mac, kStart, at(1)), receiver.bound_port());
  pump_until(receiver, 1);
  wall.advance(2 * kSecond);
  sender.send(signed_datagram(sender_mac, kAttract, at(kSecond)), receiver.bound_port());
  pump_until(receiver, 2);
  EXPECT_EQ(delivered(), (std::vector<KioskCommand>{KioskCommand::kStartSession, KioskCommand::kAttract}));
  const ControlReceiverCounters c = receiver.counters();
  EXPECT_EQ(c.accepted, 2u);
  EXPECT_EQ(c.high_water, at(kSecond));
  for (const std::uint64_t n : c.rejected) EXPECT_EQ(n, 0u);
  ASSERT_EQ(g_log.size(), 1u) << "accepted commands share one log slot per interval";
  EXPECT_NE(g_log[0].find("accepted 'start' from 127.0.0.1:" + std::to_string(sender.port())), std::string::npos)
      << g_log[0];
}

TEST_F(ControlReceiverTest, CountsAndIgnoresMalformedDatagrams) {
  UdpControlReceiver receiver(options(), mac, deliver_to_queue(queue));
  LoopbackSender sender;
  const test::ControlBytes good = signed_datagram(sender_mac, kStart, at(1));
  std::vector<std::vector<std::uint8_t>> bad;
  bad.emplace_back();                                 // empty datagram
  bad.emplace_back(good.begin(), good.begin() + 47);  // short
  bad.emplace_back(good.begin(), good.begin() + 16);  // the fields without their tag: unsigned, short
  std::vector<std::uint8_t> longer(good.begin(), good.end());
  longer.push_back(0);
  bad.push_back(longer);         // long by one
  bad.emplace_back(2000, 0x55);  // much longer than the buffer
  std::array<std::uint8_t, kPosePacketBytes> pose{};
  encode_pose_packet(PosePacket{}, pose);
  bad.emplace_back(pose.begin(), pose.end());  // a pose packet: 48 bytes, magic KATA
  std::vector<std::uint8_t> version(good.begin(), good.end());
  version[4] = 9;
  bad.push_back(version);
  const test::ControlBytes reserved = signed_datagram(sender_mac, kStart, at(2), 1);  // authentic, reserved set
  bad.emplace_back(reserved.begin(), reserved.end());
  for (const auto& bytes : bad) sender.send(bytes, receiver.bound_port());
  pump_until(receiver, bad.size());
  EXPECT_EQ(receiver.rejected(ControlRejection::kMalformed), bad.size());
  EXPECT_EQ(receiver.counters().accepted, 0u);
  EXPECT_TRUE(delivered().empty());
  // The good one still goes through: nothing malformed moved the high-water mark.
  sender.send(good, receiver.bound_port());
  pump_until(receiver, bad.size() + 1);
  EXPECT_EQ(delivered(), std::vector<KioskCommand>{KioskCommand::kStartSession});
}

TEST_F(ControlReceiverTest, CountsAndIgnoresUnsignedAndForgedDatagrams) {
  UdpControlReceiver receiver(options(), mac, deliver_to_queue(queue));
  LoopbackSender sender;
  test::ControlBytes unsigned_bytes = signed_datagram(sender_mac, kStart, at(1));
  std::fill(unsigned_bytes.begin() + kControlMacOffset, unsigned_bytes.end(), 0);
  HmacSha256 wrong_key(test::test_key(1));
  const test::ControlBytes forged = signed_datagram(wrong_key, kStart, at(2));
  test::ControlBytes altered = signed_datagram(sender_mac, kStart, at(3));
  altered[5] = kAttract;  // the command changed after signing
  test::ControlBytes flipped_tag = signed_datagram(sender_mac, kStart, at(4));
  flipped_tag[47] ^= 0x80;
  for (const test::ControlBytes& bytes : {unsigned_bytes, forged, altered, flipped_tag}) {
    sender.send(bytes, receiver.bound_port());
  }
  pump_until(receiver, 4);
  EXPECT_EQ(receiver.rejected(ControlRejection::kBadMac), 4u);
  EXPECT_EQ(receiver.counters().accepted, 0u);
  EXPECT_EQ(receiver.counters().high_water, at(0)) << "forgeries must not move the high-water mark";
  EXPECT_TRUE(delivered().empty());
}

TEST_F(ControlReceiverTest, CountsAndIgnoresReplaysAndOlderCounters) {
  UdpControlReceiver receiver(options(), mac, deliver_to_queue(queue));
  LoopbackSender sender;
  const test::ControlBytes first = signed_datagram(sender_mac, kStart, at(5 * kSecond));
  sender.send(first, receiver.bound_port());
  sender.send(first, receiver.bound_port());  // the same datagram again
  pump_until(receiver, 2);
  sender.send(signed_datagram(sender_mac, kAttract, at(4 * kSecond)), receiver.bound_port());  // older counter
  sender.send(signed_datagram(sender_mac, kAttract, at(5 * kSecond)), receiver.bound_port());  // equal counter
  sender.send(signed_datagram(sender_mac, kAttract, at(-1)), receiver.bound_port());  // signed before the start
  pump_until(receiver, 5);
  EXPECT_EQ(receiver.counters().accepted, 1u);
  EXPECT_EQ(receiver.rejected(ControlRejection::kReplayed), 4u);
  EXPECT_EQ(delivered(), std::vector<KioskCommand>{KioskCommand::kStartSession});
  sender.send(signed_datagram(sender_mac, kAttract, at(5 * kSecond + 1)), receiver.bound_port());
  pump_until(receiver, 6);
  EXPECT_EQ(delivered(), std::vector<KioskCommand>{KioskCommand::kAttract});
}

TEST_F(ControlReceiverTest, ADatagramAcceptedBeforeARestartIsRefusedAfterIt) {
  LoopbackSender sender;
  const test::ControlBytes command = signed_datagram(sender_mac, kStart, at(kSecond));
  {
    UdpControlReceiver before(options(), mac, deliver_to_queue(queue));
    wall.advance(kSecond);
    sender.send(command, before.bound_port());
    pump_until(before, 1);
    EXPECT_EQ(before.counters().accepted, 1u);
  }
  wall.advance(kSecond / 2);  // restarted half a second later, well inside the window
  UdpControlReceiver after(options(), mac, deliver_to_queue(queue));
  sender.send(command, after.bound_port());
  pump_until(after, 1);
  EXPECT_EQ(after.counters().accepted, 0u);
  EXPECT_EQ(after.rejected(ControlRejection::kReplayed), 1u);
}

TEST_F(ControlReceiverTest, CountsAndIgnoresCountersOutsideTheFreshnessWindow) {
  UdpControlReceiver receiver(options(), mac, deliver_to_queue(queue));
  LoopbackSender sender;
  // Signed after the start but withheld: delivered 31 s later.
  const test::ControlBytes withheld = signed_datagram(sender_mac, kStart, at(kSecond));
  wall.advance(32 * kSecond);
  sender.send(withheld, receiver.bound_port());
  sender.send(signed_datagram(sender_mac, kStart, at(63 * kSecond)), receiver.bound_port());   // 31 s ahead
  sender.send(signed_datagram(sender_mac, kStart, ~std::uint64_t{0}), receiver.bound_port());  // beyond int64
  pump_until(receiver, 3);
  EXPECT_EQ(receiver.rejected(ControlRejection::kStale), 3u);
  EXPECT_EQ(receiver.counters().accepted, 0u);
  // The edges of the window are inside it.
  sender.send(signed_datagram(sender_mac, kStart, at(2 * kSecond)), receiver.bound_port());     // 30 s old
  sender.send(signed_datagram(sender_mac, kAttract, at(62 * kSecond)), receiver.bound_port());  // 30 s ahead
  pump_until(receiver, 5);
  EXPECT_EQ(delivered(), (std::vector<KioskCommand>{KioskCommand::kStartSession, KioskCommand::kAttract}));
  bool named = false;
  for (const std::string& line : g_log)
    named = named || line.find("-31.000 s from the receiver's clock") != std::string::npos;
  EXPECT_TRUE(named) << "the stale line says how far off the counter was";
}

TEST_F(ControlReceiverTest, CountsAndIgnoresUnknownPeersWithoutComputingTheirMac) {
  CountingMac counting(mac);
  UdpControlReceiver receiver(options(), counting, deliver_to_queue(queue));
  LoopbackSender stranger("127.0.0.2");
  stranger.send(signed_datagram(sender_mac, kStart, at(1)), receiver.bound_port());  // even with the right key
  stranger.send(std::vector<std::uint8_t>(10, 0), receiver.bound_port());
  pump_until(receiver, 2);
  EXPECT_EQ(receiver.rejected(ControlRejection::kUnknownPeer), 2u);
  EXPECT_EQ(counting.verified, 0);
  EXPECT_EQ(receiver.counters().accepted, 0u);
  ASSERT_FALSE(g_log.empty());
  EXPECT_NE(g_log[0].find("from 127.0.0.2:" + std::to_string(stranger.port()) + ": unknown peer"), std::string::npos)
      << g_log[0];
  // The peer's own address still gets in.
  LoopbackSender peer("127.0.0.1");
  peer.send(signed_datagram(sender_mac, kStart, at(2)), receiver.bound_port());
  pump_until(receiver, 3);
  EXPECT_EQ(delivered(), std::vector<KioskCommand>{KioskCommand::kStartSession});
}

TEST_F(ControlReceiverTest, APeerWithAPortAdmitsOnlyThatPort) {
  LoopbackSender peer;
  LoopbackSender other_port;  // same address, another port
  UdpControlReceiver receiver(options({{"127.0.0.1", peer.port()}}), mac, deliver_to_queue(queue));
  other_port.send(signed_datagram(sender_mac, kStart, at(1)), receiver.bound_port());
  pump_until(receiver, 1);
  EXPECT_EQ(receiver.rejected(ControlRejection::kUnknownPeer), 1u);
  peer.send(signed_datagram(sender_mac, kStart, at(2)), receiver.bound_port());
  pump_until(receiver, 2);
  EXPECT_EQ(delivered(), std::vector<KioskCommand>{KioskCommand::kStartSession});
}

TEST_F(ControlReceiverTest, CountsAndIgnoresAuthenticUnknownCommands) {
  UdpControlReceiver receiver(options(), mac, deliver_to_queue(queue));
  LoopbackSender sender;
  std::uint64_t counter = at(1);
  for (const int code : {0, 3, 200, 255}) {
    sender.send(signed_datagram(sender_mac, static_cast<std::uint8_t>(code), counter++), receiver.bound_port());
  }
  pump_until(receiver, 4);
  EXPECT_EQ(receiver.rejected(ControlRejection::kUnknownCommand), 4u);
  EXPECT_EQ(receiver.counters().accepted, 0u);
  EXPECT_TRUE(delivered().empty());
  ASSERT_FALSE(g_log.empty());
  EXPECT_NE(g_log[0].find("unknown command (code 0)"), std::string::npos) << g_log[0];
}

TEST_F(ControlReceiverTest, CountsCommandsTheFullConsumerCouldNotTake) {
  SpscQueue<KioskCommand> one{1};
  UdpControlReceiver receiver(options(), mac, deliver_to_queue(one));
  LoopbackSender sender;
  sender.send(signed_datagram(sender_mac, kStart, at(1)), receiver.bound_port());
  sender.send(signed_datagram(sender_mac, kAttract, at(2)), receiver.bound_port());
  pump_until(receiver, 2);
  EXPECT_EQ(receiver.counters().accepted, 1u);
  EXPECT_EQ(receiver.rejected(ControlRejection::kDeliveryDropped), 1u);
  EXPECT_EQ(one.counters().dropped_newest, 1u);
}

TEST_F(ControlReceiverTest, LogsAFloodAsOneLinePerKindPerInterval) {
  UdpControlReceiver receiver(options(), mac, deliver_to_queue(queue));
  LoopbackSender sender;
  test::ControlBytes forged = signed_datagram(sender_mac, kStart, at(1));
  forged[20] ^= 1;
  for (int i = 0; i < 200; ++i) sender.send(forged, receiver.bound_port());
  for (int i = 0; i < 50; ++i) sender.send(std::vector<std::uint8_t>(3, 0), receiver.bound_port());
  pump_until(receiver, 250);
  EXPECT_EQ(receiver.rejected(ControlRejection::kBadMac), 200u);
  EXPECT_EQ(receiver.rejected(ControlRejection::kMalformed), 50u);
  ASSERT_EQ(g_log.size(), 2u) << "one line per kind within the interval";
  // After the interval, the next poll sums up what was held back, once.
  monotonic.advance(10 * kSecond);
  receiver.poll();
  receiver.poll();
  ASSERT_EQ(g_log.size(), 4u);
  const std::string summaries = g_log[2] + "\n" + g_log[3];
  EXPECT_NE(summaries.find("199 more bad HMAC (unsigned or forged) in the last 10 s"), std::string::npos) << summaries;
  EXPECT_NE(summaries.find("49 more malformed in the last 10 s"), std::string::npos) << summaries;
  // A new event after a quiet interval is logged at once.
  monotonic.advance(10 * kSecond);
  sender.send(forged, receiver.bound_port());
  pump_until(receiver, 251);
  ASSERT_EQ(g_log.size(), 5u);
  EXPECT_NE(g_log[4].find("refused 48-byte datagram from 127.0.0.1"), std::string::npos) << g_log[4];
}

TEST_F(ControlReceiverTest, ReadsAtMostItsBatchPerPoll) {
  ControlReceiverOptions o = options();
  o.max_datagrams_per_poll = 4;
  UdpControlReceiver receiver(o, mac, deliver_to_queue(queue));
  LoopbackSender sender;
  for (int i = 0; i < 10; ++i) sender.send(std::vector<std::uint8_t>(5, 0), receiver.bound_port());
  pump_until(receiver, 1);
  EXPECT_LE(test::events_of(receiver.counters()), 4u);
  pump_until(receiver, 10);
  EXPECT_EQ(receiver.rejected(ControlRejection::kMalformed), 10u);
}

// Sends from an IPv6 socket bound to ::1.
void send_from_ipv6_loopback(const test::ControlBytes& bytes, std::uint16_t to_port) {
  const int fd = ::socket(AF_INET6, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in6 to{};
  to.sin6_family = AF_INET6;
  to.sin6_port = htons(to_port);
  to.sin6_addr = in6addr_loopback;
  EXPECT_EQ(::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to),
            static_cast<ssize_t>(bytes.size()));
  ::close(fd);
}

TEST_F(ControlReceiverTest, MatchesIpv6PeersAndIpv4PeersOnADualStackSocket) {
  const int probe = ::socket(AF_INET6, SOCK_DGRAM, 0);
  if (probe < 0) GTEST_SKIP() << "no IPv6 on this host";
  ::close(probe);
  ControlReceiverOptions o = options({{"127.0.0.1", 0}, parse_control_peer("[::1]")});
  o.bind = {"::", 0};  // dual-stack: IPv4 senders arrive as ::ffff:a.b.c.d
  UdpControlReceiver receiver(o, mac, deliver_to_queue(queue));
  LoopbackSender v4_peer("127.0.0.1");
  v4_peer.send(signed_datagram(sender_mac, kStart, at(1)), receiver.bound_port());
  pump_until(receiver, 1);
  send_from_ipv6_loopback(signed_datagram(sender_mac, kAttract, at(2)), receiver.bound_port());
  pump_until(receiver, 2);
  LoopbackSender v4_stranger("127.0.0.2");
  v4_stranger.send(signed_datagram(sender_mac, kStart, at(3)), receiver.bound_port());
  pump_until(receiver, 3);
  EXPECT_EQ(delivered(), (std::vector<KioskCommand>{KioskCommand::kStartSession, KioskCommand::kAttract}));
  EXPECT_EQ(receiver.rejected(ControlRejection::kUnknownPeer), 1u);
  // Only the IPv4 peer: ::1 is then a stranger.
  UdpControlReceiver v4_only(
      [&] {
        ControlReceiverOptions v4 = options({{"127.0.0.1", 0}});
        v4.bind = {"::", 0};
        return v4;
      }(),
      mac, deliver_to_queue(queue));
  send_from_ipv6_loopback(signed_datagram(sender_mac, kStart, at(4)), v4_only.bound_port());
  pump_until(v4_only, 1);
  EXPECT_EQ(v4_only.rejected(ControlRejection::kUnknownPeer), 1u);
}

TEST_F(ControlReceiverTest, RefusesBadOptionsSayingWhat) {
  const auto message = [&](ControlReceiverOptions o) -> std::string {
    try {
      UdpControlReceiver receiver(o, mac, deliver_to_queue(queue));
    } catch (const std::exception& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_NE(message(options({})).find("no peers configured"), std::string::npos);
  EXPECT_NE(message(options({{"localhost", 0}})).find("'localhost' is not a numeric"), std::string::npos);
  ControlReceiverOptions named = options();
  named.bind = {"localhost", 0};  // a name for the port's own address: refused like a peer's
  EXPECT_NE(message(named).find("bind address 'localhost' is not a numeric"), std::string::npos);
  ControlReceiverOptions o = options();
  o.freshness_window_ns = 0;
  EXPECT_NE(message(o).find("freshness window"), std::string::npos);
  o = options();
  o.bind = {"192.0.2.1", 0};  // TEST-NET-1: not an address of this host
  EXPECT_NE(message(o).find("cannot bind 192.0.2.1:0"), std::string::npos);
  EXPECT_THROW(UdpControlReceiver(options(), mac, ControlDelivery{}), std::invalid_argument);
}

TEST(ControlPeerSpec, ParsesAddressesWithAndWithoutPorts) {
  EXPECT_EQ(parse_control_peer("127.0.0.1").address, "127.0.0.1");
  EXPECT_EQ(parse_control_peer("127.0.0.1").port, 0);
  EXPECT_EQ(parse_control_peer("10.0.0.5:7001").address, "10.0.0.5");
  EXPECT_EQ(parse_control_peer("10.0.0.5:7001").port, 7001);
  EXPECT_EQ(parse_control_peer("::1").address, "::1");
  EXPECT_EQ(parse_control_peer("[fe80::1]").address, "fe80::1");
  EXPECT_EQ(parse_control_peer("[fe80::1]:9").port, 9);
  for (const char* bad :
       {"", "kiosk.local", "10.0.0.5:", "10.0.0.5:0", "10.0.0.5:70000", "[::1", "[::1]x", "[::1]:", "1.2.3:4"}) {
    EXPECT_THROW(parse_control_peer(bad), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace kata::net
