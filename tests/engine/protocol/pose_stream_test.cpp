#include "engine/protocol/pose_stream.hpp"

#include <array>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "engine/protocol/cobs.hpp"

namespace kata {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes packet_bytes(std::uint32_t sequence) {
  PosePacket p;
  p.sequence = sequence;
  p.flags = kPoseValid;
  p.actor_frame = sequence * 3;
  Bytes out(kPosePacketBytes);
  encode_pose_packet(p, std::span<std::uint8_t, kPosePacketBytes>(out.data(), kPosePacketBytes));
  return out;
}

Bytes framed(const Bytes& packet) {
  Bytes out(cobs_max_encoded_size(packet.size()) + 1);
  const std::size_t n = cobs_encode(packet, out);
  out[n] = kCobsDelimiter;
  out.resize(n + 1);
  return out;
}

TEST(PoseStreamDecoder, CountsDatagramsByKindAndSequenceGaps) {
  PoseStreamDecoder decoder;
  PosePacket p;
  EXPECT_EQ(decoder.decode_datagram(packet_bytes(10), p), PoseDecodeError::kNone);
  EXPECT_EQ(p.actor_frame, 30u);
  EXPECT_EQ(decoder.decode_datagram(packet_bytes(11), p), PoseDecodeError::kNone);
  EXPECT_EQ(decoder.decode_datagram(packet_bytes(14), p), PoseDecodeError::kNone);  // 12, 13 lost
  EXPECT_EQ(decoder.decode_datagram(packet_bytes(13), p), PoseDecodeError::kNone);  // late
  Bytes bad = packet_bytes(15);
  bad[20] ^= 1;
  EXPECT_EQ(decoder.decode_datagram(bad, p), PoseDecodeError::kBadCrc);
  EXPECT_EQ(decoder.decode_datagram(std::span(bad).first(10), p), PoseDecodeError::kShort);
  bad = packet_bytes(15);
  bad[1] = 'X';
  EXPECT_EQ(decoder.decode_datagram(bad, p), PoseDecodeError::kBadMagic);
  EXPECT_EQ(decoder.decode_datagram(packet_bytes(15), p), PoseDecodeError::kNone);

  const PoseStreamCounters& c = decoder.counters();
  EXPECT_EQ(c.packets, 5u);
  EXPECT_EQ(c.missing, 2u);
  EXPECT_EQ(c.out_of_order, 1u);
  EXPECT_EQ(c.rejected_of(PoseDecodeError::kBadCrc), 1u);
  EXPECT_EQ(c.rejected_of(PoseDecodeError::kShort), 1u);
  EXPECT_EQ(c.rejected_of(PoseDecodeError::kBadMagic), 1u);
  EXPECT_EQ(c.rejected_total(), 3u);
}

TEST(PoseStreamDecoder, SequenceWrapIsNoGap) {
  PoseStreamDecoder decoder;
  PosePacket p;
  decoder.decode_datagram(packet_bytes(0xFFFFFFFEu), p);
  decoder.decode_datagram(packet_bytes(0xFFFFFFFFu), p);
  decoder.decode_datagram(packet_bytes(0), p);
  decoder.decode_datagram(packet_bytes(1), p);
  EXPECT_EQ(decoder.counters().missing, 0u);
  EXPECT_EQ(decoder.counters().out_of_order, 0u);
}

TEST(PoseStreamDecoder, DecodesASerialStreamWithNoiseAndCorruptPackets) {
  Bytes stream = {0x33, 0x44, 0x00};  // line noise before the first frame
  for (std::uint32_t s = 0; s < 100; ++s) {
    Bytes f = framed(packet_bytes(s));
    if (s == 40) f[10] ^= 0x01;  // a flipped bit: the CRC catches it
    if (s == 70) f.resize(20);   // a torn frame; the next delimiter resyncs
    if (s == 70) f.push_back(0x00);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  PoseStreamDecoder decoder;
  std::vector<std::uint32_t> seen;
  for (std::size_t at = 0; at < stream.size(); at += 13) {
    const auto chunk = std::span(stream).subspan(at, std::min<std::size_t>(13, stream.size() - at));
    decoder.feed_stream(chunk, [&](const PosePacket& p) { seen.push_back(p.sequence); });
  }
  EXPECT_EQ(seen.size(), 98u);
  EXPECT_EQ(decoder.counters().packets, 98u);
  EXPECT_EQ(decoder.counters().missing, 2u);
  EXPECT_EQ(decoder.counters().rejected_of(PoseDecodeError::kBadCrc), 1u);
  // The torn frame and the leading noise are not COBS or not 48 bytes: either way, counted.
  EXPECT_EQ(decoder.counters().framing_errors + decoder.counters().rejected_of(PoseDecodeError::kShort), 2u);
}

}  // namespace
}  // namespace kata
