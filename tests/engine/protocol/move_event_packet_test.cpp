#include "engine/protocol/move_event_packet.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/protocol/crc32.hpp"
#include "engine/protocol/little_endian.hpp"
#include "engine/protocol/pose_packet.hpp"

namespace kata {
namespace {

// The packet of docs/protocol.md's example; its bytes were computed independently
// (Python struct.pack('<4sBBHHHIIfQQQf') and zlib.crc32).
MoveEventPacket known_event() {
  MoveEventPacket p;
  p.motion = 0x0102;
  p.primitive = 0x0304;
  p.sequence = 0x0A0B0C0D;
  p.pose_sequence = 0x11121314;
  p.peak_speed_mm_s = 2500.0f;
  p.start_capture_ns = 0x1122334455667788ull;
  p.end_capture_ns = 0x1122334455667799ull;
  p.send_time_ns = 0x0102030405060708ull;
  p.quality = 0.75f;
  return p;
}

constexpr std::array<std::uint8_t, 56> kKnownBytes = {
    0x4B, 0x4D, 0x4F, 0x56, 0x01, 0x00, 0x02, 0x01, 0x04, 0x03, 0x00, 0x00, 0x0D, 0x0C, 0x0B, 0x0A, 0x14, 0x13, 0x12,
    0x11, 0x00, 0x40, 0x1C, 0x45, 0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11, 0x99, 0x77, 0x66, 0x55, 0x44, 0x33,
    0x22, 0x11, 0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01, 0x00, 0x00, 0x40, 0x3F, 0xAF, 0x40, 0x0F, 0x99};

using Bytes = std::array<std::uint8_t, kMoveEventPacketBytes>;

Bytes encoded(const MoveEventPacket& p) {
  Bytes bytes{};
  encode_move_event_packet(p, bytes);
  return bytes;
}

// A byte changed and the CRC made right again: the checks after the CRC are reached.
Bytes resealed(Bytes bytes) {
  wire::put_u32(bytes.data() + kMoveEventPacketCrcOffset, wire::crc32_of(bytes.data(), kMoveEventPacketCrcOffset));
  return bytes;
}

TEST(MoveEventPacket, EncodesTheGoldenBytes) { EXPECT_EQ(encoded(known_event()), kKnownBytes); }

TEST(MoveEventPacket, DecodesTheGoldenBytes) {
  MoveEventPacket decoded;
  ASSERT_EQ(decode_move_event_packet(kKnownBytes, decoded), MoveEventDecodeError::kNone);
  EXPECT_EQ(decoded, known_event());
}

// docs/protocol.md's example block is the same bytes (the document and the code agree).
TEST(MoveEventPacket, TheExampleInTheProtocolDocumentIsTheGoldenBytes) {
  std::ifstream in(std::string(KATA_DOCS_DIR) + "/protocol.md");
  ASSERT_TRUE(in) << "cannot read " << KATA_DOCS_DIR << "/protocol.md";
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const std::size_t section = doc.find("## Move-event packet");
  ASSERT_NE(section, std::string::npos);
  const std::size_t open = doc.find("```\n", section);
  ASSERT_NE(open, std::string::npos);
  const std::size_t close = doc.find("```", open + 4);
  ASSERT_NE(close, std::string::npos);
  std::istringstream hex(doc.substr(open + 4, close - open - 4));
  std::vector<std::uint8_t> bytes;
  std::string token;
  while (hex >> token) bytes.push_back(static_cast<std::uint8_t>(std::stoul(token, nullptr, 16)));
  EXPECT_EQ(bytes, std::vector<std::uint8_t>(kKnownBytes.begin(), kKnownBytes.end()));
}

TEST(MoveEventPacket, RoundTripsExtremeValues) {
  MoveEventPacket p;
  p.motion = 0xFFFE;
  p.primitive = kWholeMotion;
  p.sequence = 0xFFFFFFFFu;
  p.pose_sequence = 0;
  p.peak_speed_mm_s = 3.4e38f;
  p.start_capture_ns = 0;
  p.end_capture_ns = 0xFFFFFFFFFFFFFFFFull;
  p.send_time_ns = 0xFFFFFFFFFFFFFFFFull;
  p.quality = 1.0f;
  MoveEventPacket decoded;
  ASSERT_EQ(decode_move_event_packet(encoded(p), decoded), MoveEventDecodeError::kNone);
  EXPECT_EQ(decoded, p);
}

TEST(MoveEventPacket, MakeCopiesTheEventAndKeepsEveryFieldInRange) {
  MoveEvent e;
  e.motion = 2;
  e.primitive = 1;
  e.start_capture_ns = 5'000'000'000;
  e.end_capture_ns = 5'400'000'000;
  e.peak_speed_mm_s = 4200.0f;
  e.quality = 0.5f;
  MoveEventPacket p = make_move_event_packet(e, 9, 77, 5'410'000'000);
  EXPECT_EQ(p.motion, 2);
  EXPECT_EQ(p.primitive, 1);
  EXPECT_EQ(p.sequence, 9u);
  EXPECT_EQ(p.pose_sequence, 77u);
  EXPECT_EQ(p.start_capture_ns, 5'000'000'000u);
  EXPECT_EQ(p.end_capture_ns, 5'400'000'000u);
  EXPECT_EQ(p.send_time_ns, 5'410'000'000u);
  EXPECT_EQ(p.peak_speed_mm_s, 4200.0f);
  EXPECT_EQ(p.quality, 0.5f);
  EXPECT_EQ(to_move_event(p), e);

  // Whatever the producer did, the packet decodes.
  e.start_capture_ns = -5;
  e.end_capture_ns = -10;
  e.peak_speed_mm_s = std::numeric_limits<float>::quiet_NaN();
  e.quality = std::numeric_limits<float>::quiet_NaN();
  p = make_move_event_packet(e, 0, 0, -1);
  EXPECT_EQ(p.start_capture_ns, 0u);
  EXPECT_EQ(p.end_capture_ns, 0u);
  EXPECT_EQ(p.send_time_ns, 0u);
  EXPECT_EQ(p.peak_speed_mm_s, 0.0f);
  EXPECT_EQ(p.quality, 0.0f);
  e.quality = 7.0f;
  e.peak_speed_mm_s = -3.0f;
  e.start_capture_ns = 10;
  e.end_capture_ns = 5;  // before the start: sent as the start
  p = make_move_event_packet(e, 0, 0, 0);
  EXPECT_EQ(p.quality, 1.0f);
  EXPECT_EQ(p.peak_speed_mm_s, 0.0f);
  EXPECT_EQ(p.end_capture_ns, 10u);
  MoveEventPacket decoded;
  EXPECT_EQ(decode_move_event_packet(encoded(p), decoded), MoveEventDecodeError::kNone);
}

TEST(MoveEventPacket, EveryRejectionInItsOrderAndTheOutputUntouched) {
  const Bytes good = kKnownBytes;
  const MoveEventPacket sentinel = [] {
    MoveEventPacket s;
    s.sequence = 4242;
    return s;
  }();
  MoveEventPacket out = sentinel;
  const auto result = [&](std::span<const std::uint8_t> bytes) {
    out = sentinel;
    const MoveEventDecodeError e = decode_move_event_packet(bytes, out);
    if (e != MoveEventDecodeError::kNone) {
      EXPECT_EQ(out, sentinel) << describe(e);
    }
    return e;
  };
  EXPECT_EQ(result(std::span(good).first(55)), MoveEventDecodeError::kShort);
  EXPECT_EQ(result({}), MoveEventDecodeError::kShort);
  std::vector<std::uint8_t> longer(good.begin(), good.end());
  longer.push_back(0);
  EXPECT_EQ(result(longer), MoveEventDecodeError::kLong);
  // A pose packet is short for an event; an event is long for a pose packet.
  std::array<std::uint8_t, kPosePacketBytes> pose{};
  encode_pose_packet(PosePacket{}, pose);
  EXPECT_EQ(result(pose), MoveEventDecodeError::kShort);
  PosePacket as_pose;
  EXPECT_EQ(decode_pose_packet(good, as_pose), PoseDecodeError::kLong);

  Bytes b = good;
  b[3] = 'X';
  EXPECT_EQ(result(b), MoveEventDecodeError::kBadMagic);
  b = good;
  b[4] = 2;
  EXPECT_EQ(result(b), MoveEventDecodeError::kBadVersion);
  for (std::size_t i = 0; i < kMoveEventPacketBytes; ++i) {
    if (i < 5) continue;  // magic and version fail first
    b = good;
    b[i] ^= 0x20;
    EXPECT_EQ(result(b), MoveEventDecodeError::kBadCrc) << "byte " << i;
  }
  b = good;
  b[5] = 1;
  EXPECT_EQ(result(resealed(b)), MoveEventDecodeError::kReservedNotZero);
  b = good;
  b[11] = 1;
  EXPECT_EQ(result(resealed(b)), MoveEventDecodeError::kReservedNotZero);

  const auto with = [&](auto change) {
    MoveEventPacket p = known_event();
    change(p);
    return result(encoded(p));
  };
  EXPECT_EQ(with([](MoveEventPacket& p) { p.motion = kNoMotion; }), MoveEventDecodeError::kBadField);
  EXPECT_EQ(with([](MoveEventPacket& p) { p.primitive = kNoMotion; }), MoveEventDecodeError::kBadField);
  EXPECT_EQ(with([](MoveEventPacket& p) { p.end_capture_ns = p.start_capture_ns - 1; }),
            MoveEventDecodeError::kBadField);
  EXPECT_EQ(with([](MoveEventPacket& p) { p.peak_speed_mm_s = -1.0f; }), MoveEventDecodeError::kBadField);
  EXPECT_EQ(with([](MoveEventPacket& p) { p.peak_speed_mm_s = std::numeric_limits<float>::infinity(); }),
            MoveEventDecodeError::kBadField);
  EXPECT_EQ(with([](MoveEventPacket& p) { p.quality = 1.0001f; }), MoveEventDecodeError::kBadField);
  EXPECT_EQ(with([](MoveEventPacket& p) { p.quality = -0.0001f; }), MoveEventDecodeError::kBadField);
  EXPECT_EQ(with([](MoveEventPacket& p) { p.quality = std::numeric_limits<float>::quiet_NaN(); }),
            MoveEventDecodeError::kBadField);
  EXPECT_EQ(with([](MoveEventPacket& p) { p.primitive = kWholeMotion; }), MoveEventDecodeError::kNone);
}

TEST(MoveEventPacket, DescribesEveryError) {
  for (std::size_t k = 0; k < kMoveEventDecodeErrorKinds; ++k) {
    const std::string text = describe(static_cast<MoveEventDecodeError>(k));
    EXPECT_FALSE(text.empty());
    EXPECT_NE(text, "unknown error") << k;
  }
}

}  // namespace
}  // namespace kata
