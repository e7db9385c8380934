#include "engine/protocol/move_event_packet.hpp"

#include <algorithm>
#include <cmath>

#include "engine/protocol/crc32.hpp"
#include "engine/protocol/little_endian.hpp"

namespace kata {
namespace {

std::uint64_t non_negative(std::int64_t ns) noexcept { return ns < 0 ? 0 : static_cast<std::uint64_t>(ns); }

}  // namespace

MoveEventPacket make_move_event_packet(const MoveEvent& event, std::uint32_t sequence, std::uint32_t pose_sequence,
                                       std::int64_t send_time_ns) noexcept {
  MoveEventPacket packet;
  packet.motion = event.motion;
  packet.primitive = event.primitive;
  packet.sequence = sequence;
  packet.pose_sequence = pose_sequence;
  packet.peak_speed_mm_s =
      std::isfinite(event.peak_speed_mm_s) && event.peak_speed_mm_s > 0.0f ? event.peak_speed_mm_s : 0.0f;
  packet.start_capture_ns = non_negative(event.start_capture_ns);
  packet.end_capture_ns = std::max(packet.start_capture_ns, non_negative(event.end_capture_ns));
  packet.send_time_ns = non_negative(send_time_ns);
  // !(q > 0) also catches NaN.
  packet.quality = !(event.quality > 0.0f) ? 0.0f : std::min(event.quality, 1.0f);
  return packet;
}

MoveEvent to_move_event(const MoveEventPacket& packet) noexcept {
  MoveEvent event;
  event.motion = packet.motion;
  event.primitive = packet.primitive;
  event.start_capture_ns = static_cast<std::int64_t>(packet.start_capture_ns);
  event.end_capture_ns = static_cast<std::int64_t>(packet.end_capture_ns);
  event.peak_speed_mm_s = packet.peak_speed_mm_s;
  event.quality = packet.quality;
  return event;
}

void encode_move_event_packet(const MoveEventPacket& packet,
                              std::span<std::uint8_t, kMoveEventPacketBytes> out) noexcept {
  std::uint8_t* p = out.data();
  std::copy(std::begin(kMoveEventMagic), std::end(kMoveEventMagic), p);
  p[4] = kMoveEventPacketVersion;
  p[5] = 0;
  wire::put_u16(p + 6, packet.motion);
  wire::put_u16(p + 8, packet.primitive);
  wire::put_u16(p + 10, 0);
  wire::put_u32(p + 12, packet.sequence);
  wire::put_u32(p + 16, packet.pose_sequence);
  wire::put_f32(p + 20, packet.peak_speed_mm_s);
  wire::put_u64(p + 24, packet.start_capture_ns);
  wire::put_u64(p + 32, packet.end_capture_ns);
  wire::put_u64(p + 40, packet.send_time_ns);
  wire::put_f32(p + 48, packet.quality);
  wire::put_u32(p + kMoveEventPacketCrcOffset, wire::crc32_of(p, kMoveEventPacketCrcOffset));
}

const char* describe(MoveEventDecodeError error) noexcept {
  switch (error) {
    case MoveEventDecodeError::kNone: return "valid move event";
    case MoveEventDecodeError::kShort: return "short move event (fewer than 56 bytes)";
    case MoveEventDecodeError::kLong: return "long move event (more than 56 bytes)";
    case MoveEventDecodeError::kBadMagic: return "bad magic (not KMOV)";
    case MoveEventDecodeError::kBadVersion: return "unsupported move event version (not 1)";
    case MoveEventDecodeError::kBadCrc: return "bad CRC-32 of a move event";
    case MoveEventDecodeError::kReservedNotZero: return "move event reserved field not zero";
    case MoveEventDecodeError::kBadField: return "move event field out of range";
  }
  return "unknown error";
}

bool has_move_event_magic(std::span<const std::uint8_t> bytes) noexcept {
  return bytes.size() >= 4 && std::equal(std::begin(kMoveEventMagic), std::end(kMoveEventMagic), bytes.begin());
}

MoveEventDecodeError decode_move_event_packet(std::span<const std::uint8_t> bytes, MoveEventPacket& out) noexcept {
  if (bytes.size() < kMoveEventPacketBytes) return MoveEventDecodeError::kShort;
  if (bytes.size() > kMoveEventPacketBytes) return MoveEventDecodeError::kLong;
  const std::uint8_t* p = bytes.data();
  if (!has_move_event_magic(bytes)) return MoveEventDecodeError::kBadMagic;
  if (p[4] != kMoveEventPacketVersion) return MoveEventDecodeError::kBadVersion;
  if (wire::get_u32(p + kMoveEventPacketCrcOffset) != wire::crc32_of(p, kMoveEventPacketCrcOffset)) {
    return MoveEventDecodeError::kBadCrc;
  }
  if (p[5] != 0 || wire::get_u16(p + 10) != 0) return MoveEventDecodeError::kReservedNotZero;
  MoveEventPacket packet;
  packet.motion = wire::get_u16(p + 6);
  packet.primitive = wire::get_u16(p + 8);
  packet.sequence = wire::get_u32(p + 12);
  packet.pose_sequence = wire::get_u32(p + 16);
  packet.peak_speed_mm_s = wire::get_f32(p + 20);
  packet.start_capture_ns = wire::get_u64(p + 24);
  packet.end_capture_ns = wire::get_u64(p + 32);
  packet.send_time_ns = wire::get_u64(p + 40);
  packet.quality = wire::get_f32(p + 48);
  // `!(x >= 0)` and `!(q <= 1)` are true for NaN too.
  const bool fields_ok = packet.motion != kNoMotion && packet.primitive != kNoMotion &&
                         packet.end_capture_ns >= packet.start_capture_ns &&
                         std::isfinite(packet.peak_speed_mm_s) && packet.peak_speed_mm_s >= 0.0f &&
                         packet.quality >= 0.0f && packet.quality <= 1.0f;
  if (!fields_ok) return MoveEventDecodeError::kBadField;
  out = packet;
  return MoveEventDecodeError::kNone;
}

}  // namespace kata
