// UdpPoseSink over real UDP on loopback: a socket in the test receives what the sink
// sends and the project's decoder (engine/protocol/pose_stream) checks it.
#include "hal/net/udp_pose_sink.hpp"
#include "tests/support/loopback_udp.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/protocol/pose_packet.hpp"
#include "engine/protocol/pose_stream.hpp"

namespace kata::net {
namespace {

std::vector<std::string> g_log;
void record_log(const char* line) noexcept { g_log.emplace_back(line); }

// The display's end.
using Receiver = test::LoopbackUdpReceiver;

PosePacket packet_for(std::uint32_t sequence) {
  PosePacket p;
  p.sequence = sequence;
  p.flags = static_cast<std::uint8_t>(sequence % 16);
  p.motion = static_cast<std::uint16_t>(sequence % 5);
  p.primitive = static_cast<std::uint16_t>(sequence % 3);
  p.capture_time_ns = 1'000'000'000ull + sequence * 33'333'333ull;
  p.send_time_ns = p.capture_time_ns + 2'000'000;
  p.actor_frame = sequence * 7;
  p.estimate = 0.5f * static_cast<float>(sequence);
  p.score = 1.0f / (1.0f + static_cast<float>(sequence));
  return p;
}

TEST(UdpPoseSink, EveryPacketArrivesIntactWithoutSequenceGaps) {
  Receiver receiver;
  UdpPoseSink sink({"127.0.0.1", receiver.port()}, record_log);
  PoseStreamDecoder decoder;
  constexpr std::uint32_t kPackets = 3000;
  std::uint32_t intact = 0;
  for (std::uint32_t s = 0; s < kPackets; ++s) {
    std::array<std::uint8_t, kPosePacketBytes> bytes{};
    const PosePacket sent = packet_for(s);
    encode_pose_packet(sent, bytes);
    ASSERT_TRUE(sink.send(bytes)) << "packet " << s;
    // Received before the next send, so the socket buffer never overflows: any loss
    // is the sink's.
    const std::vector<std::uint8_t> datagram = receiver.receive(2000);
    ASSERT_EQ(datagram.size(), kPosePacketBytes) << "packet " << s;
    PosePacket got;
    ASSERT_EQ(decoder.decode_datagram(datagram, got), PoseDecodeError::kNone) << "packet " << s;
    if (got == sent) ++intact;
  }
  EXPECT_EQ(intact, kPackets);
  EXPECT_EQ(decoder.counters().packets, kPackets);
  EXPECT_EQ(decoder.counters().rejected_total(), 0u);
  EXPECT_EQ(decoder.counters().missing, 0u);
  EXPECT_EQ(decoder.counters().out_of_order, 0u);
  EXPECT_EQ(sink.counters().packets, kPackets);
  EXPECT_EQ(sink.counters().failures, 0u);
}

TEST(UdpPoseSink, FailedSendsAreCountedAndLoggedOncePerKind) {
  g_log.clear();
  Receiver receiver;
  UdpPoseSink sink({"127.0.0.1", receiver.port()}, record_log);
  const std::vector<std::uint8_t> too_big(70000, 0xAB);  // over the 65507-byte UDP limit: EMSGSIZE
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(sink.send(too_big));
  EXPECT_EQ(sink.counters().failures, 5u);
  ASSERT_EQ(g_log.size(), 1u);
  EXPECT_NE(g_log[0].find("127.0.0.1:"), std::string::npos) << g_log[0];
  EXPECT_NE(g_log[0].find("70000 bytes"), std::string::npos) << g_log[0];

  // The link still works for good packets afterwards.
  std::array<std::uint8_t, kPosePacketBytes> bytes{};
  encode_pose_packet(packet_for(1), bytes);
  EXPECT_TRUE(sink.send(bytes));
  EXPECT_EQ(receiver.receive(2000).size(), kPosePacketBytes);
  EXPECT_EQ(sink.counters().packets, 1u);

  // Broadcast without SO_BROADCAST: EACCES, another kind, another single log line.
  UdpPoseSink broadcast({"255.255.255.255", 9}, record_log);
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(broadcast.send(bytes));
  EXPECT_EQ(broadcast.counters().failures, 3u);
  EXPECT_EQ(g_log.size(), 2u);
}

TEST(UdpPoseSink, RefusesAnUnresolvableHostAtOpen) {
  try {
    UdpPoseSink sink({"no-such-display.invalid", 9000}, record_log);
    ADD_FAILURE() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-display.invalid"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace kata::net
