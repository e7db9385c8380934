// libFuzzer target of the move-event packet decoder and of the pose stream decoder fed
// both packet kinds (datagrams and the COBS-framed serial stream): no input may crash,
// trip a sanitizer or hang. A mutated packet almost never keeps its CRC, so each 56-byte
// input is also decoded with its magic and CRC made right, which reaches the reserved
// and field-range checks; every event that decodes must re-encode to the same bytes and
// have its fields in range; the decoder's counters must add up to what it yielded.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string_view>

#include "engine/protocol/crc32.hpp"
#include "engine/protocol/little_endian.hpp"
#include "engine/protocol/move_event_packet.hpp"
#include "engine/protocol/pose_stream.hpp"
#include "tests/fuzz/fuzz_target.hpp"

namespace {

void decode_and_check(std::span<const std::uint8_t> bytes) {
  kata::MoveEventPacket event;
  if (kata::decode_move_event_packet(bytes, event) != kata::MoveEventDecodeError::kNone) return;
  const bool in_range = event.motion != kata::kNoMotion && event.primitive != kata::kNoMotion &&
                        event.end_capture_ns >= event.start_capture_ns && std::isfinite(event.peak_speed_mm_s) &&
                        event.peak_speed_mm_s >= 0.0f && event.quality >= 0.0f && event.quality <= 1.0f;
  if (!in_range) std::abort();
  std::array<std::uint8_t, kata::kMoveEventPacketBytes> again{};
  kata::encode_move_event_packet(event, again);
  if (!std::equal(again.begin(), again.end(), bytes.begin())) std::abort();
  // What make_move_event_packet builds from the decoded event is the same packet.
  const kata::MoveEventPacket remade = kata::make_move_event_packet(
      kata::to_move_event(event), event.sequence, event.pose_sequence, static_cast<std::int64_t>(event.send_time_ns));
  if (event.send_time_ns <= static_cast<std::uint64_t>(INT64_MAX) &&
      event.end_capture_ns <= static_cast<std::uint64_t>(INT64_MAX) && !(remade == event)) {
    std::abort();
  }
}

void stream_and_check(std::span<const std::uint8_t> bytes) {
  kata::PoseStreamDecoder decoder;
  kata::PosePacket pose;
  kata::MoveEventPacket event;
  const kata::StreamPacketKind kind = decoder.decode_datagram(bytes, pose, event);
  std::uint64_t poses = kind == kata::StreamPacketKind::kPose ? 1 : 0;
  std::uint64_t events = kind == kata::StreamPacketKind::kMoveEvent ? 1 : 0;
  // Chunk sizes from the input's last byte, so splits vary with the input.
  const std::size_t chunk = bytes.empty() ? 1 : 1 + bytes.back() % 57;
  for (std::size_t at = 0; at < bytes.size(); at += chunk) {
    decoder.feed_stream(
        bytes.subspan(at, std::min(chunk, bytes.size() - at)), [&](const kata::PosePacket&) { ++poses; },
        [&](const kata::MoveEventPacket& e) {
          if (e.quality < 0.0f || e.quality > 1.0f) std::abort();
          ++events;
        });
  }
  const kata::PoseStreamCounters& c = decoder.counters();
  if (c.packets != poses || c.events != events) std::abort();
  if (c.rejected[0] != 0 || c.rejected_events[0] != 0) std::abort();
  // The pose-only calls on the same bytes: an event is never a rejected pose packet.
  kata::PoseStreamDecoder pose_only;
  kata::PosePacket p;
  const kata::PoseDecodeError error = pose_only.decode_datagram(bytes, p);
  if (kata::has_move_event_magic(bytes) &&
      (error != kata::PoseDecodeError::kBadMagic || pose_only.counters().rejected_total() != 0)) {
    std::abort();
  }
  std::uint64_t yielded = 0;
  pose_only.feed_stream(bytes, [&](const kata::PosePacket&) { ++yielded; });
  if (pose_only.counters().packets != yielded + (error == kata::PoseDecodeError::kNone ? 1 : 0)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return kata::fuzz::run_parser(data, size, [](std::string_view text) {
    const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    decode_and_check(bytes);
    stream_and_check(bytes);
    if (bytes.size() == kata::kMoveEventPacketBytes) {
      std::array<std::uint8_t, kata::kMoveEventPacketBytes> sealed{};
      std::copy(bytes.begin(), bytes.end(), sealed.begin());
      std::copy(std::begin(kata::kMoveEventMagic), std::end(kata::kMoveEventMagic), sealed.begin());
      sealed[4] = kata::kMoveEventPacketVersion;
      kata::wire::put_u32(sealed.data() + kata::kMoveEventPacketCrcOffset,
                          kata::wire::crc32_of(sealed.data(), kata::kMoveEventPacketCrcOffset));
      decode_and_check(sealed);
      stream_and_check(sealed);
    }
  });
}
