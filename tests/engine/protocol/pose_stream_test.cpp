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

Bytes event_bytes(std::uint32_t sequence, std::uint32_t pose_sequence) {
  MoveEventPacket e;
  e.motion = 1;
  e.primitive = static_cast<std::uint16_t>(sequence % 3);
  e.sequence = sequence;
  e.pose_sequence = pose_sequence;
  e.start_capture_ns = 1000;
  e.end_capture_ns = 2000;
  e.quality = 0.5f;
  Bytes out(kMoveEventPacketBytes);
  encode_move_event_packet(e, std::span<std::uint8_t, kMoveEventPacketBytes>(out.data(), kMoveEventPacketBytes));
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

TEST(PoseStreamDecoder, DatagramsOfBothKindsAreYieldedAndCountedApart) {
  PoseStreamDecoder decoder;
  PosePacket pose;
  MoveEventPacket event;
  EXPECT_EQ(decoder.decode_datagram(packet_bytes(0), pose, event), StreamPacketKind::kPose);
  EXPECT_EQ(pose.sequence, 0u);
  EXPECT_EQ(decoder.decode_datagram(event_bytes(0, 0), pose, event), StreamPacketKind::kMoveEvent);
  EXPECT_EQ(event.pose_sequence, 0u);
  EXPECT_EQ(pose.sequence, 0u);  // the other output untouched
  EXPECT_EQ(decoder.decode_datagram(packet_bytes(1), pose, event), StreamPacketKind::kPose);
  // Pose packet 2 and event 1 lost: one gap of each kind, counted apart.
  EXPECT_EQ(decoder.decode_datagram(packet_bytes(3), pose, event), StreamPacketKind::kPose);
  EXPECT_EQ(decoder.decode_datagram(event_bytes(2, 3), pose, event), StreamPacketKind::kMoveEvent);
  EXPECT_EQ(decoder.decode_datagram(event_bytes(1, 2), pose, event), StreamPacketKind::kMoveEvent);  // late
  Bytes bad = event_bytes(3, 4);
  bad[30] ^= 4;
  EXPECT_EQ(decoder.decode_datagram(bad, pose, event), StreamPacketKind::kRejected);
  EXPECT_EQ(decoder.decode_datagram(std::span(bad).first(50), pose, event), StreamPacketKind::kRejected);
  bad = packet_bytes(4);
  bad[2] ^= 1;  // neither magic: counted as a pose packet's
  EXPECT_EQ(decoder.decode_datagram(bad, pose, event), StreamPacketKind::kRejected);

  const PoseStreamCounters& c = decoder.counters();
  EXPECT_EQ(c.packets, 3u);
  EXPECT_EQ(c.missing, 1u);
  EXPECT_EQ(c.out_of_order, 0u);
  EXPECT_EQ(c.events, 3u);
  EXPECT_EQ(c.missing_events, 1u);
  EXPECT_EQ(c.out_of_order_events, 1u);
  EXPECT_EQ(c.rejected_event_of(MoveEventDecodeError::kBadCrc), 1u);
  EXPECT_EQ(c.rejected_event_of(MoveEventDecodeError::kShort), 1u);
  EXPECT_EQ(c.rejected_events_total(), 2u);
  EXPECT_EQ(c.rejected_of(PoseDecodeError::kBadMagic), 1u);
  EXPECT_EQ(c.rejected_total(), 1u);
}

// The pose-only calls of receivers that predate events keep working: an event is
// counted as an event, never as a rejected pose packet, and is not yielded.
TEST(PoseStreamDecoder, ThePoseOnlyCallsCountEventsWithoutRejectingThem) {
  PoseStreamDecoder decoder;
  PosePacket pose;
  pose.sequence = 99;
  EXPECT_EQ(decoder.decode_datagram(event_bytes(0, 0), pose), PoseDecodeError::kBadMagic);
  EXPECT_EQ(pose.sequence, 99u);
  EXPECT_EQ(decoder.decode_datagram(packet_bytes(0), pose), PoseDecodeError::kNone);
  Bytes bad = packet_bytes(1);
  bad[40] ^= 1;
  EXPECT_EQ(decoder.decode_datagram(bad, pose), PoseDecodeError::kBadCrc);
  EXPECT_EQ(decoder.decode_datagram(std::span(bad).first(47), pose), PoseDecodeError::kShort);

  Bytes stream;
  for (std::uint32_t s = 1; s < 11; ++s) {
    const Bytes p = framed(packet_bytes(s));
    stream.insert(stream.end(), p.begin(), p.end());
    if (s % 2 == 0) {
      const Bytes e = framed(event_bytes(s / 2, s));
      stream.insert(stream.end(), e.begin(), e.end());
    }
  }
  std::size_t yielded = 0;
  decoder.feed_stream(stream, [&](const PosePacket&) { ++yielded; });
  EXPECT_EQ(yielded, 10u);
  const PoseStreamCounters& c = decoder.counters();
  EXPECT_EQ(c.packets, 11u);
  EXPECT_EQ(c.missing, 0u);
  EXPECT_EQ(c.events, 6u);
  EXPECT_EQ(c.missing_events, 0u);
  EXPECT_EQ(c.rejected_total(), 2u);  // the two bad pose datagrams only
  EXPECT_EQ(c.rejected_events_total(), 0u);
}

TEST(PoseStreamDecoder, ASerialStreamOfBothKindsWithNoiseYieldsEachInOrder) {
  Bytes stream = {0x01, 0x02, 0x00};  // noise
  for (std::uint32_t s = 0; s < 60; ++s) {
    Bytes p = framed(packet_bytes(s));
    stream.insert(stream.end(), p.begin(), p.end());
    if (s % 3 == 2) {
      Bytes e = framed(event_bytes(s / 3, s));
      if (s == 29) e[12] ^= 0x10;  // a corrupt event: its CRC catches it, the stream goes on
      stream.insert(stream.end(), e.begin(), e.end());
    }
  }
  PoseStreamDecoder decoder;
  std::vector<std::uint32_t> poses, events, after_pose;
  std::uint32_t last_pose = 0;
  for (std::size_t at = 0; at < stream.size(); at += 7) {
    const auto chunk = std::span(stream).subspan(at, std::min<std::size_t>(7, stream.size() - at));
    decoder.feed_stream(
        chunk,
        [&](const PosePacket& p) {
          poses.push_back(p.sequence);
          last_pose = p.sequence;
        },
        [&](const MoveEventPacket& e) {
          events.push_back(e.sequence);
          after_pose.push_back(e.pose_sequence == last_pose ? 1u : 0u);
        });
  }
  EXPECT_EQ(poses.size(), 60u);
  ASSERT_EQ(events.size(), 19u);
  for (std::uint32_t f : after_pose) EXPECT_EQ(f, 1u);  // each right after its pose packet
  const PoseStreamCounters& c = decoder.counters();
  EXPECT_EQ(c.events, 19u);
  EXPECT_EQ(c.missing_events, 1u);  // the corrupt one
  EXPECT_EQ(c.rejected_event_of(MoveEventDecodeError::kBadCrc), 1u);
  EXPECT_EQ(c.missing, 0u);
  EXPECT_EQ(c.rejected_total() + c.framing_errors, 1u);  // the leading noise
}

}  // namespace
}  // namespace kata
