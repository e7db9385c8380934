// The control port after open: what the receiver itself allocates while it reads,
// checks, refuses, logs and delivers (the process's allocation counter,
// tools/instrument/allocation_counter, interposes malloc, so OpenSSL's allocations are
// seen too).
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/loop/spsc_queue.hpp"
#include "hal/net/udp_control_receiver.hpp"
#include "tests/hal/net/control_test_support.hpp"
#include "tests/hal/net/manual_clock.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata::net {
namespace {

std::uint64_t g_lines = 0;
void count_line(const char*) noexcept { ++g_lines; }

constexpr std::int64_t kStartWallNs = 1'765'584'000'000'000'000;
constexpr int kEach = 40;

class ControlReceiverAllocations : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!malloc_counted()) GTEST_SKIP() << "malloc cannot be interposed in this build (sanitizer)";
    // The counter sees allocations (a zero below means something).
    test::expect_deliberate_allocations_counted();
    options.bind = {"127.0.0.1", 0};
    options.peers = {{"127.0.0.1", 0}};
    options.wall_clock = &wall;
    options.monotonic_clock = &monotonic;
    options.log = count_line;
  }

  // Allocations while the receiver handles everything sent so far (`events` in all).
  std::uint64_t allocations_while_handling(UdpControlReceiver& receiver, std::uint64_t events) {
    reset_allocation_count();
    set_allocation_counting(true);
    test::pump_until(receiver, events);
    set_allocation_counting(false);
    return allocation_count();
  }

  test::ManualClock wall{kStartWallNs};
  test::ManualClock monotonic{0};  // the log's intervals: one line per kind in this test
  ControlReceiverOptions options;
  HmacSha256 mac{test::test_key()};
  HmacSha256 sender_mac{test::test_key()};
  SpscQueue<KioskCommand> queue{static_cast<std::size_t>(kEach)};
};

TEST_F(ControlReceiverAllocations, NoneForStrangersAndMalformedDatagrams) {
  UdpControlReceiver receiver(options, mac, deliver_to_queue(queue));
  test::LoopbackSender stranger("127.0.0.2");
  test::LoopbackSender peer;
  const test::ControlBytes good = test::signed_datagram(sender_mac, 1, static_cast<std::uint64_t>(kStartWallNs) + 1);
  test::ControlBytes bad_magic = good;
  bad_magic[0] = 'X';
  for (int i = 0; i < kEach; ++i) {
    stranger.send(good, receiver.bound_port());
    peer.send(std::span(good).first(20), receiver.bound_port());
    peer.send(bad_magic, receiver.bound_port());
  }
  EXPECT_EQ(allocations_while_handling(receiver, 3 * kEach), 0u);
  EXPECT_EQ(receiver.rejected(ControlRejection::kUnknownPeer), static_cast<std::uint64_t>(kEach));
  EXPECT_EQ(receiver.rejected(ControlRejection::kMalformed), 2u * kEach);
  EXPECT_EQ(g_lines, 2u);
}

TEST_F(ControlReceiverAllocations, OnlyOpenSslsPerMessageBlocksForDatagramsWhoseTagIsChecked) {
  UdpControlReceiver receiver(options, mac, deliver_to_queue(queue));
  test::LoopbackSender peer;
  std::uint64_t counter = static_cast<std::uint64_t>(kStartWallNs) + 1;
  for (int i = 0; i < kEach; ++i) {
    test::ControlBytes forged = test::signed_datagram(sender_mac, 1, counter);
    forged[30] ^= 1;
    peer.send(forged, receiver.bound_port());
    peer.send(test::signed_datagram(sender_mac, 1 + i % 2, counter++), receiver.bound_port());
  }
  const std::uint64_t allocations = allocations_while_handling(receiver, 2 * kEach);
  EXPECT_EQ(receiver.counters().accepted, static_cast<std::uint64_t>(kEach));
  EXPECT_EQ(receiver.rejected(ControlRejection::kBadMac), static_cast<std::uint64_t>(kEach));
  // Shortfall, measured: the goal is none after open. OpenSSL 3.0's HMAC allocates 2
  // small blocks per message (tests/platform/hmac_sha256_test); the receiver adds none
  // (refusing, logging and delivering are allocation-free). Pinned at that figure.
  RecordProperty("allocations_per_checked_datagram", std::to_string(static_cast<double>(allocations) / (2 * kEach)));
  EXPECT_LE(allocations, 2u * 2u * kEach);
  EXPECT_GT(allocations, 0u) << "if OpenSSL stopped allocating, tighten this test to zero";
}

}  // namespace
}  // namespace kata::net
