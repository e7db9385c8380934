// The codecs run on the frame path: encoding, decoding and stream reading must not
// touch the heap.
#include <array>
#include <cstdint>

#include <memory>

#include <gtest/gtest.h>

#include "engine/protocol/cobs.hpp"
#include "engine/protocol/marker_datagram.hpp"
#include "engine/protocol/move_event_packet.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "engine/protocol/pose_stream.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata {
namespace {

TEST(ProtocolNoAllocation, TheCounterSeesADeliberateNewAndMalloc) { test::expect_deliberate_allocations_counted(); }

TEST(ProtocolNoAllocation, EncodeDecodeAndStreamReadingNeverAllocate) {
  // Everything the calls below use is made before counting starts.
  PosePacket packet;
  std::array<std::uint8_t, kPosePacketBytes> bytes{};
  std::array<std::uint8_t, 64> framed{};
  Frame frame;
  frame.marker_count = 30;
  for (std::size_t i = 0; i < 30; ++i) frame.set_marker(i, Vec3f(1.0f * i, 2.0f, 3.0f));
  std::array<std::uint8_t, kMarkerDatagramMaxBytes> datagram{};
  MarkerDatagramInfo info;
  Frame decoded;
  auto decoder = std::make_unique<PoseStreamDecoder>();
  std::uint64_t yielded = 0;
  std::uint64_t events = 0;
  std::array<std::uint8_t, kMoveEventPacketBytes> event_bytes{};
  std::array<std::uint8_t, 64> event_framed{};
  MoveEvent event;
  event.motion = 0;
  event.primitive = 1;

  const AllocationCountScope counting;
  for (std::uint32_t s = 0; s < 1000; ++s) {
    packet.sequence = s;
    encode_pose_packet(packet, bytes);
    PosePacket out;
    if (decode_pose_packet(bytes, out) != PoseDecodeError::kNone) ADD_FAILURE();
    const std::size_t n = cobs_encode(bytes, framed);
    framed[n] = kCobsDelimiter;
    decoder->feed_stream(std::span(framed).first(n + 1), [&](const PosePacket&) { ++yielded; });
    // A move event after it, on the same stream.
    encode_move_event_packet(make_move_event_packet(event, s, s, s), event_bytes);
    MoveEventPacket event_out;
    if (decode_move_event_packet(event_bytes, event_out) != MoveEventDecodeError::kNone) ADD_FAILURE();
    const std::size_t m = cobs_encode(event_bytes, event_framed);
    event_framed[m] = kCobsDelimiter;
    decoder->feed_stream(
        std::span(event_framed).first(m + 1), [&](const PosePacket&) { ++yielded; },
        [&](const MoveEventPacket&) { ++events; });
    const std::size_t size = encode_marker_datagram(frame, 0, s, s, datagram);
    if (decode_marker_datagram(std::span(datagram).first(size), decoded, info) != MarkerDecodeError::kNone) {
      ADD_FAILURE();
    }
  }
  const std::uint64_t allocations = counting.allocations();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(yielded, 1000u);
  EXPECT_EQ(events, 1000u);
  EXPECT_EQ(decoder->counters().missing_events, 0u);
  EXPECT_EQ(decoder->counters().missing, 0u);
}

}  // namespace
}  // namespace kata
