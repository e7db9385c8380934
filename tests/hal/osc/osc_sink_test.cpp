// The OSC sink over a real UDP socket on loopback: every datagram decoded by liblo's
// own parser (lo_message_deserialise), its address, type tags and every argument
// checked against the packet it came from; no allocation per send.
#include "hal/osc/osc_sink.hpp"

#include <lo/lo.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/protocol/move_event_packet.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "tests/engine/runtime/step_tables.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tests/support/loopback_udp.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata::osc {
namespace {

using Receiver = test::LoopbackUdpReceiver;

// A datagram as liblo reads it.
struct Decoded {
  std::string path;
  std::string types;
  std::vector<lo_arg> numbers;       // by argument position (strings left default)
  std::vector<std::string> strings;  // in order
};
Decoded decode(std::vector<std::uint8_t> bytes) {
  Decoded d;
  if (bytes.empty()) return d;
  d.path = reinterpret_cast<const char*>(bytes.data());
  int result = 0;
  lo_message m = lo_message_deserialise(bytes.data(), bytes.size(), &result);
  EXPECT_EQ(result, 0) << "liblo refused the datagram";
  if (m == nullptr) return d;
  d.types = lo_message_get_types(m);
  lo_arg** argv = lo_message_get_argv(m);
  for (std::size_t i = 0; i < d.types.size(); ++i) {
    d.numbers.push_back(lo_arg{});
    if (d.types[i] == 's') {
      d.strings.emplace_back(reinterpret_cast<const char*>(argv[i]));
    } else {
      std::memcpy(&d.numbers.back(), static_cast<const void*>(argv[i]), 4);
    }
  }
  lo_message_free(m);
  return d;
}

std::array<std::uint8_t, kPosePacketBytes> pose_bytes(const PosePacket& p) {
  std::array<std::uint8_t, kPosePacketBytes> out{};
  encode_pose_packet(p, out);
  return out;
}

class OscSinkTest : public ::testing::Test {
 protected:
  Tables tables_ = test::step_tables({.motions = 2, .primitives = 3});
  Receiver receiver_;
  OscSink sink_{{"127.0.0.1", receiver_.port()}, tables_};
};

TEST_F(OscSinkTest, APosePacketBecomesKataPoseWithTheNamesAndEveryNumber) {
  PosePacket p;
  p.flags = kPoseValid | kPoseDegraded;
  p.motion = 1;
  p.primitive = 2;
  p.sequence = 4000000000u;  // beyond int32: sent as its 32 bits
  p.actor_frame = 77;
  p.estimate = -12.5f;
  p.score = 0.25f;
  ASSERT_TRUE(sink_.send(pose_bytes(p)));
  const Decoded d = decode(receiver_.receive(2000));
  EXPECT_EQ(d.path, "/kata/pose");
  EXPECT_EQ(d.types, kPoseTypes);
  ASSERT_EQ(d.strings.size(), 2u);
  EXPECT_EQ(d.strings[0], "motion1");
  EXPECT_EQ(d.strings[1], "primitive2");
  EXPECT_EQ(static_cast<std::uint32_t>(d.numbers[0].i), 4000000000u);
  EXPECT_EQ(d.numbers[1].i, 1);
  EXPECT_EQ(d.numbers[3].i, 2);
  EXPECT_EQ(d.numbers[5].i, 77);
  EXPECT_EQ(d.numbers[6].f, -12.5f);
  EXPECT_EQ(d.numbers[7].f, 0.25f);
  EXPECT_EQ(d.numbers[8].i, kPoseValid | kPoseDegraded);
}

TEST_F(OscSinkTest, IdleIsMinusOneAndEmptyNamesAndAMotionWithoutPrimitiveNamesOnlyTheMotion) {
  PosePacket idle;  // motion and primitive 0xFFFF, no input
  ASSERT_TRUE(sink_.send(pose_bytes(idle)));
  Decoded d = decode(receiver_.receive(2000));
  EXPECT_EQ(d.numbers[1].i, -1);
  EXPECT_EQ(d.numbers[3].i, -1);
  EXPECT_EQ(d.strings, (std::vector<std::string>{"", ""}));
  EXPECT_EQ(d.numbers[8].i, kPoseNoInput);

  PosePacket between;
  between.motion = 0;
  between.primitive = kNoMotion;
  ASSERT_TRUE(sink_.send(pose_bytes(between)));
  d = decode(receiver_.receive(2000));
  EXPECT_EQ(d.numbers[1].i, 0);
  EXPECT_EQ(d.numbers[3].i, -1);
  EXPECT_EQ(d.strings, (std::vector<std::string>{"motion0", ""}));

  // An id the tables do not have (other tables at the far end): the ids as they are, no names.
  PosePacket unknown;
  unknown.motion = 9;
  unknown.primitive = 1;
  ASSERT_TRUE(sink_.send(pose_bytes(unknown)));
  d = decode(receiver_.receive(2000));
  EXPECT_EQ(d.numbers[1].i, 9);
  EXPECT_EQ(d.numbers[3].i, 1);
  EXPECT_EQ(d.strings, (std::vector<std::string>{"", ""}));
}

TEST_F(OscSinkTest, AMoveEventBecomesKataMoveWithItsDuration) {
  MoveEvent e;
  e.motion = 1;
  e.primitive = 0;
  e.start_capture_ns = 1'000'000'000;
  e.end_capture_ns = 1'750'000'000;
  e.peak_speed_mm_s = 2500.0f;
  e.quality = 0.75f;
  std::array<std::uint8_t, kMoveEventPacketBytes> bytes{};
  encode_move_event_packet(make_move_event_packet(e, 5, 1234, 2'000'000'000), bytes);
  ASSERT_TRUE(sink_.send(bytes));
  Decoded d = decode(receiver_.receive(2000));
  EXPECT_EQ(d.path, "/kata/move");
  EXPECT_EQ(d.types, kMoveTypes);
  EXPECT_EQ(d.strings, (std::vector<std::string>{"motion1", "primitive0"}));
  EXPECT_EQ(d.numbers[0].i, 5);
  EXPECT_EQ(d.numbers[1].i, 1);
  EXPECT_EQ(d.numbers[3].i, 0);
  EXPECT_FLOAT_EQ(d.numbers[5].f, 0.75f);
  EXPECT_EQ(d.numbers[6].f, 2500.0f);
  EXPECT_EQ(d.numbers[7].f, 0.75f);
  EXPECT_EQ(d.numbers[8].i, 1234);

  e.primitive = kWholeMotion;
  encode_move_event_packet(make_move_event_packet(e, 6, 1235, 2'000'000'000), bytes);
  ASSERT_TRUE(sink_.send(bytes));
  d = decode(receiver_.receive(2000));
  EXPECT_EQ(d.numbers[3].i, -1);
  EXPECT_EQ(d.strings, (std::vector<std::string>{"motion1", ""}));
}

TEST_F(OscSinkTest, WhatIsNeitherPacketIsAFailureAndNothingIsSent) {
  std::array<std::uint8_t, kPosePacketBytes> corrupt = pose_bytes(PosePacket{});
  corrupt[20] ^= 1;  // CRC no longer matches
  EXPECT_FALSE(sink_.send(corrupt));
  std::array<std::uint8_t, 7> short_bytes{};
  EXPECT_FALSE(sink_.send(short_bytes));
  EXPECT_EQ(sink_.counters().failures, 2u);
  EXPECT_EQ(sink_.counters().packets, 0u);
}

TEST(OscSink, ThePrefixIsConfigurableAndCheckedAsAnOscAddress) {
  const Tables tables = test::step_tables({.motions = 1, .primitives = 1});
  Receiver receiver;
  OscSink plain({"127.0.0.1", receiver.port()}, tables, "");
  ASSERT_TRUE(plain.send(pose_bytes(PosePacket{})));
  EXPECT_EQ(decode(receiver.receive(2000)).path, "/pose");
  OscSink deep({"127.0.0.1", receiver.port()}, tables, "/stage/left");
  ASSERT_TRUE(deep.send(pose_bytes(PosePacket{})));
  EXPECT_EQ(decode(receiver.receive(2000)).path, "/stage/left/pose");
  for (const char* bad : {"kata", "/kata/", "/ka ta", "/ka*", "/k{a}", "/k#"}) {
    EXPECT_NE(address_prefix_problem(bad), "") << bad;
    EXPECT_THROW(OscSink({"127.0.0.1", receiver.port()}, tables, bad), std::invalid_argument) << bad;
  }
}

TEST(OscSinkAllocation, TheCounterSeesADeliberateNewAndMalloc) { test::expect_deliberate_allocations_counted(); }

TEST(OscSinkAllocation, SendingAllocatesNothing) {
  const Tables tables = test::step_tables({.motions = 3, .primitives = 4});
  Receiver receiver;
  OscSink sink({"127.0.0.1", receiver.port()}, tables);
  std::array<std::uint8_t, kPosePacketBytes> poses[3];
  for (std::uint16_t m = 0; m < 3; ++m) {
    PosePacket p;
    p.motion = m;
    p.primitive = static_cast<std::uint16_t>(m + 1);
    poses[m] = pose_bytes(p);
  }
  std::array<std::uint8_t, kMoveEventPacketBytes> event{};
  encode_move_event_packet(make_move_event_packet(MoveEvent{2, 3, 0, 10, 1.0f, 0.5f}, 1, 1, 20), event);
  AllocationCountScope scope;
  for (int i = 0; i < 100; ++i) {
    sink.send(poses[i % 3]);
    sink.send(event);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(sink.counters().packets, 200u);
}

}  // namespace
}  // namespace kata::osc
