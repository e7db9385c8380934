#include "engine/protocol/pose_packet.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

namespace kata {
namespace {

// The packet of docs/protocol.md's example; its bytes were computed independently
// (Python struct.pack('<4sBBHHHIQQIff') and zlib.crc32).
PosePacket known_packet() {
  PosePacket p;
  p.flags = kPoseValid | kPoseDegraded;
  p.motion = 0x0102;
  p.primitive = 0x0304;
  p.sequence = 0x0A0B0C0D;
  p.capture_time_ns = 0x1122334455667788ull;
  p.send_time_ns = 0x0102030405060708ull;
  p.actor_frame = 0x00ABCDEF;
  p.estimate = 1.5f;
  p.score = -2.0f;
  return p;
}

constexpr std::array<std::uint8_t, 48> kKnownBytes = {
    0x4B, 0x41, 0x54, 0x41, 0x01, 0x05, 0x02, 0x01, 0x04, 0x03, 0x00, 0x00, 0x0D, 0x0C, 0x0B, 0x0A,
    0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11, 0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01,
    0xEF, 0xCD, 0xAB, 0x00, 0x00, 0x00, 0xC0, 0x3F, 0x00, 0x00, 0x00, 0xC0, 0x16, 0x12, 0xBE, 0xE1};

TEST(PosePacket, EncodesTheGoldenBytes) {
  std::array<std::uint8_t, kPosePacketBytes> bytes{};
  encode_pose_packet(known_packet(), bytes);
  EXPECT_EQ(bytes, kKnownBytes);
}

TEST(PosePacket, DecodesTheGoldenBytes) {
  PosePacket decoded;
  ASSERT_EQ(decode_pose_packet(kKnownBytes, decoded), PoseDecodeError::kNone);
  EXPECT_EQ(decoded, known_packet());
}

TEST(PosePacket, RoundTripsExtremeValues) {
  PosePacket p;
  p.flags = 0xFF;
  p.motion = 0xFFFF;
  p.primitive = 0;
  p.sequence = 0xFFFFFFFFu;
  p.capture_time_ns = 0xFFFFFFFFFFFFFFFFull;
  p.send_time_ns = 0;
  p.actor_frame = 0xFFFFFFFFu;
  p.estimate = -0.0f;
  p.score = 3.4e38f;
  std::array<std::uint8_t, kPosePacketBytes> bytes{};
  encode_pose_packet(p, bytes);
  PosePacket decoded;
  ASSERT_EQ(decode_pose_packet(bytes, decoded), PoseDecodeError::kNone);
  EXPECT_EQ(decoded, p);
  EXPECT_TRUE(std::signbit(decoded.estimate));
}

TEST(PosePacket, MakeCopiesThePoseOutput) {
  PoseOutput pose;
  pose.motion = 3;
  pose.primitive = 1;
  pose.actor_frame = 1234;
  pose.estimate = 12.5f;
  pose.score = 0.25f;
  pose.flags = kPoseValid | kPoseSwitched;
  pose.capture_time_ns = 5'000'000'000;
  const PosePacket p = make_pose_packet(pose, 77, 5'010'000'000);
  EXPECT_EQ(p.motion, 3);
  EXPECT_EQ(p.primitive, 1);
  EXPECT_EQ(p.actor_frame, 1234u);
  EXPECT_EQ(p.estimate, 12.5f);
  EXPECT_EQ(p.score, 0.25f);
  EXPECT_EQ(p.flags, kPoseValid | kPoseSwitched);
  EXPECT_EQ(p.sequence, 77u);
  EXPECT_EQ(p.capture_time_ns, 5'000'000'000u);
  EXPECT_EQ(p.send_time_ns, 5'010'000'000u);
  EXPECT_EQ(make_pose_packet(PoseOutput{}, 0, -1).send_time_ns, 0u);
}

TEST(PosePacket, RejectsShortAndLongBuffers) {
  PosePacket out = known_packet();
  out.sequence = 99;
  const PosePacket before = out;
  EXPECT_EQ(decode_pose_packet(std::span(kKnownBytes).first(47), out), PoseDecodeError::kShort);
  EXPECT_EQ(decode_pose_packet({}, out), PoseDecodeError::kShort);
  std::vector<std::uint8_t> longer(kKnownBytes.begin(), kKnownBytes.end());
  longer.push_back(0);
  EXPECT_EQ(decode_pose_packet(longer, out), PoseDecodeError::kLong);
  EXPECT_EQ(out, before) << "a rejected buffer must not touch the output";
}

TEST(PosePacket, RejectsBadMagicVersionCrcAndReserved) {
  PosePacket out;
  auto bytes = kKnownBytes;
  bytes[0] = 'k';
  EXPECT_EQ(decode_pose_packet(bytes, out), PoseDecodeError::kBadMagic);
  bytes = kKnownBytes;
  bytes[4] = 2;
  EXPECT_EQ(decode_pose_packet(bytes, out), PoseDecodeError::kBadVersion);
  for (std::size_t at : {5u, 12u, 30u, 43u, 44u, 47u}) {
    bytes = kKnownBytes;
    bytes[at] ^= 0x10;
    EXPECT_EQ(decode_pose_packet(bytes, out), PoseDecodeError::kBadCrc) << "byte " << at;
  }
  // A changed reserved field without a new CRC is corruption, not a protocol revision.
  bytes = kKnownBytes;
  bytes[10] = 1;
  EXPECT_EQ(decode_pose_packet(bytes, out), PoseDecodeError::kBadCrc);
}

TEST(PosePacket, ReservedNotZeroUnderAValidCrc) {
  // A sender of another protocol revision. Built by hand: the golden bytes with byte 10 = 1 and the CRC recomputed (Python zlib).
  auto bytes = kKnownBytes;
  bytes[10] = 0x01;
  const std::array<std::uint8_t, 4> crc = {0x20, 0x43, 0x3C, 0xC5};
  std::copy(crc.begin(), crc.end(), bytes.begin() + 44);
  PosePacket out;
  EXPECT_EQ(decode_pose_packet(bytes, out), PoseDecodeError::kReservedNotZero);
}

TEST(PosePacket, DescribesEveryError) {
  for (int e = 0; e < static_cast<int>(kPoseDecodeErrorKinds); ++e) {
    EXPECT_STRNE(describe(static_cast<PoseDecodeError>(e)), "unknown error");
  }
}

}  // namespace
}  // namespace kata
