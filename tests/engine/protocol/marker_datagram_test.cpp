#include "engine/protocol/marker_datagram.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "engine/protocol/crc32.hpp"
#include "engine/protocol/little_endian.hpp"

namespace kata {
namespace {

// Two markers, (1, -2.5, 3000) mm and an occluded one (NaN), sequence 7, capture time
// 1000 ns; bytes computed independently (Python struct + zlib.crc32).
constexpr std::array<std::uint8_t, 48> kKnownBytes = {
    0x4B, 0x4D, 0x52, 0x4B, 0x01, 0x00, 0x02, 0x00, 0x07, 0x00, 0x00, 0x00, 0xE8, 0x03, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x20, 0xC0, 0x00, 0x80, 0x3B, 0x45,
    0x00, 0x00, 0xC0, 0x7F, 0x00, 0x00, 0xC0, 0x7F, 0x00, 0x00, 0xC0, 0x7F, 0x8A, 0x6C, 0xDA, 0x6A};

// Rewrites the CRC after a test changed the body on purpose.
void reseal(std::vector<std::uint8_t>& bytes) {
  wire::put_u32(bytes.data() + bytes.size() - 4, wire::crc32_of(bytes.data(), bytes.size() - 4));
}

std::vector<std::uint8_t> known() { return {kKnownBytes.begin(), kKnownBytes.end()}; }

TEST(MarkerDatagram, SizesFollowTheLayout) {
  EXPECT_EQ(marker_datagram_bytes(0), 24u);
  EXPECT_EQ(marker_datagram_bytes(30), 20u + 360u + 4u);
  EXPECT_EQ(kMarkerDatagramMaxBytes, 792u);
}

TEST(MarkerDatagram, DecodesTheGoldenBytes) {
  Frame frame;
  MarkerDatagramInfo info;
  ASSERT_EQ(decode_marker_datagram(kKnownBytes, frame, info), MarkerDecodeError::kNone);
  EXPECT_EQ(frame.marker_count, 2);
  EXPECT_EQ(frame.sequence, 7u);
  EXPECT_EQ(frame.capture_time_ns, 1000);
  EXPECT_EQ(info.sequence, 7u);
  EXPECT_EQ(info.sender_capture_time_ns, 1000u);
  EXPECT_TRUE(frame.valid[0]);
  EXPECT_EQ(frame.position_mm[0], Vec3f(1.0f, -2.5f, 3000.0f));
  EXPECT_FALSE(frame.valid[1]);
  EXPECT_EQ(info.occluded, 1);
  EXPECT_EQ(info.implausible, 0);
}

TEST(MarkerDatagram, EncodesTheGoldenBytes) {
  Frame frame;
  frame.marker_count = 2;
  frame.set_marker(0, Vec3f(1.0f, -2.5f, 3000.0f));
  frame.valid[1] = false;
  std::array<std::uint8_t, kMarkerDatagramMaxBytes> out{};
  ASSERT_EQ(encode_marker_datagram(frame, 0, 7, 1000, out), 48u);
  EXPECT_TRUE(std::equal(kKnownBytes.begin(), kKnownBytes.end(), out.begin()));
}

TEST(MarkerDatagram, RoundTripsAFullFrame) {
  Frame frame;
  frame.marker_count = static_cast<std::uint16_t>(kMaxMarkers);
  for (std::size_t i = 0; i < kMaxMarkers; ++i) {
    frame.set_marker(i, Vec3f(0.5f * i, -1000.25f + i, 1e4f / (1 + i)));
  }
  frame.valid[5] = false;
  std::array<std::uint8_t, kMarkerDatagramMaxBytes> out{};
  const std::size_t size = encode_marker_datagram(frame, 0x80, 0xFFFFFFFFu, 123456789012345ull, out);
  ASSERT_EQ(size, kMarkerDatagramMaxBytes);
  Frame decoded;
  MarkerDatagramInfo info;
  ASSERT_EQ(decode_marker_datagram(std::span(out).first(size), decoded, info), MarkerDecodeError::kNone);
  EXPECT_EQ(info.flags, 0x80);
  EXPECT_EQ(decoded.sequence, 0xFFFFFFFFu);
  EXPECT_EQ(decoded.capture_time_ns, 123456789012345);
  EXPECT_EQ(decoded.marker_count, kMaxMarkers);
  EXPECT_EQ(decoded.valid, frame.valid);
  for (std::size_t i = 0; i < kMaxMarkers; ++i) {
    if (frame.valid[i]) {
      EXPECT_EQ(decoded.position_mm[i], frame.position_mm[i]) << i;
    }
  }
}

TEST(MarkerDatagram, EncodeRefusesASmallBuffer) {
  Frame frame;
  frame.marker_count = 3;
  std::array<std::uint8_t, 59> small{};
  EXPECT_EQ(encode_marker_datagram(frame, 0, 0, 0, small), 0u);
  frame.marker_count = kMaxMarkers + 1;
  std::array<std::uint8_t, 2000> big{};
  EXPECT_EQ(encode_marker_datagram(frame, 0, 0, 0, big), 0u);
}

TEST(MarkerDatagram, RejectsEachKindOfMalformedDatagram) {
  Frame frame;
  frame.marker_count = 9;
  MarkerDatagramInfo info;
  auto bytes = known();
  EXPECT_EQ(decode_marker_datagram(std::span(bytes).first(23), frame, info), MarkerDecodeError::kShort);
  EXPECT_EQ(decode_marker_datagram({}, frame, info), MarkerDecodeError::kShort);

  bytes = known();
  bytes[3] = 'X';
  EXPECT_EQ(decode_marker_datagram(bytes, frame, info), MarkerDecodeError::kBadMagic);

  bytes = known();
  bytes[4] = 0;
  EXPECT_EQ(decode_marker_datagram(bytes, frame, info), MarkerDecodeError::kBadVersion);

  bytes = known();
  bytes[47] ^= 1;
  EXPECT_EQ(decode_marker_datagram(bytes, frame, info), MarkerDecodeError::kBadCrc);
  bytes = known();
  bytes[25] ^= 0x40;  // a coordinate changed in transit
  EXPECT_EQ(decode_marker_datagram(bytes, frame, info), MarkerDecodeError::kBadCrc);

  // Absurd counts, even under a valid CRC: more than 64 markers, or a count that does not
  // match the length (the datagram was cut or padded).
  bytes = known();
  wire::put_u16(bytes.data() + 6, 65);
  reseal(bytes);
  EXPECT_EQ(decode_marker_datagram(bytes, frame, info), MarkerDecodeError::kBadCount);
  bytes = known();
  wire::put_u16(bytes.data() + 6, 0xFFFF);
  reseal(bytes);
  EXPECT_EQ(decode_marker_datagram(bytes, frame, info), MarkerDecodeError::kBadCount);
  bytes = known();
  wire::put_u16(bytes.data() + 6, 3);
  reseal(bytes);
  EXPECT_EQ(decode_marker_datagram(bytes, frame, info), MarkerDecodeError::kBadCount);
  bytes = known();
  bytes.insert(bytes.end() - 4, {0, 0, 0, 0});
  reseal(bytes);
  EXPECT_EQ(decode_marker_datagram(bytes, frame, info), MarkerDecodeError::kBadCount);

  EXPECT_EQ(frame.marker_count, 9) << "a rejected datagram must not touch the frame";
}

TEST(MarkerDatagram, InfiniteAndFarCoordinatesMakeTheMarkerInvalid) {
  auto bytes = known();
  wire::put_f32(bytes.data() + 20 + 4, std::numeric_limits<float>::infinity());
  reseal(bytes);
  Frame frame;
  MarkerDatagramInfo info;
  ASSERT_EQ(decode_marker_datagram(bytes, frame, info), MarkerDecodeError::kNone);
  EXPECT_FALSE(frame.valid[0]);
  EXPECT_EQ(info.implausible, 1);
  EXPECT_EQ(info.occluded, 1);

  wire::put_f32(bytes.data() + 20 + 4, -1.0e6f);  // 1 km: not in a capture volume
  reseal(bytes);
  ASSERT_EQ(decode_marker_datagram(bytes, frame, info), MarkerDecodeError::kNone);
  EXPECT_FALSE(frame.valid[0]);
  EXPECT_EQ(info.implausible, 1);

  // A single NaN component is an occlusion too.
  bytes = known();
  wire::put_f32(bytes.data() + 20 + 8, std::numeric_limits<float>::quiet_NaN());
  reseal(bytes);
  ASSERT_EQ(decode_marker_datagram(bytes, frame, info), MarkerDecodeError::kNone);
  EXPECT_FALSE(frame.valid[0]);
  EXPECT_EQ(info.occluded, 2);
}

TEST(MarkerDatagram, ZeroMarkersIsValid) {
  Frame frame;
  std::array<std::uint8_t, 24> out{};
  ASSERT_EQ(encode_marker_datagram(frame, 0, 1, 2, out), 24u);
  MarkerDatagramInfo info;
  frame.marker_count = 5;
  ASSERT_EQ(decode_marker_datagram(out, frame, info), MarkerDecodeError::kNone);
  EXPECT_EQ(frame.marker_count, 0);
}

}  // namespace
}  // namespace kata
