#include "engine/protocol/move_event_packet.hpp"

#include <algorithm>
#include <cmath>

#include "engine/protocol/wire_format.hpp"

namespace kata {
namespace {

constexpr wire::Opening kOpening{{kMoveEventMagic[0], kMoveEventMagic[1], kMoveEventMagic[2], kMoveEventMagic[3]},
                                 kMoveEventPacketVersion};
constexpr std::array<const char*, kMoveEventDecodeErrorKinds> kErrorTexts = {
    "valid move event",
    "short move event (fewer than 56 bytes)",
    "long move event (more than 56 bytes)",
    "bad magic (not KMOV)",
    "unsupported move event version (not 1)",
    "bad CRC-32 of a move event",
    "move event reserved field not zero",
    "move event field out of range",
};

// After the link head: bytes 16..51, then the CRC.
using MoveEventBody =
    wire::FieldSequence<wire::kLinkHeadBytes, &MoveEventPacket::pose_sequence, &MoveEventPacket::peak_speed_mm_s,
                        &MoveEventPacket::start_capture_ns, &MoveEventPacket::end_capture_ns,
                        &MoveEventPacket::send_time_ns, &MoveEventPacket::quality>;
static_assert(MoveEventBody::kEnd == kMoveEventPacketCrcOffset);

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
  wire::put_link_head(p, kOpening, {0, packet.motion, packet.primitive, packet.sequence});
  MoveEventBody::put_all(p, packet);
  wire::seal_crc(p, kMoveEventPacketCrcOffset);
}

const char* describe(MoveEventDecodeError error) noexcept { return wire::describe_error(kErrorTexts, error); }

bool has_move_event_magic(std::span<const std::uint8_t> bytes) noexcept {
  return wire::has_magic(bytes, kOpening.magic);
}

MoveEventDecodeError decode_move_event_packet(std::span<const std::uint8_t> bytes, MoveEventPacket& out) noexcept {
  const auto opening = wire::check_fixed_opening<MoveEventDecodeError>(bytes, kOpening, kMoveEventPacketBytes);
  if (opening != MoveEventDecodeError::kNone) return opening;
  const std::uint8_t* p = bytes.data();
  if (!wire::crc_matches(p, kMoveEventPacketCrcOffset)) return MoveEventDecodeError::kBadCrc;
  const wire::LinkHead head = wire::get_link_head(p);
  if (head.flags != 0 || !wire::link_head_reserved_zero(p)) return MoveEventDecodeError::kReservedNotZero;
  MoveEventPacket packet;
  packet.motion = head.motion;
  packet.primitive = head.primitive;
  packet.sequence = head.sequence;
  MoveEventBody::get_all(p, packet);
  // `!(x >= 0)` and `!(q <= 1)` are true for NaN too.
  const bool fields_ok = packet.motion != kNoMotion && packet.primitive != kNoMotion &&
                         packet.end_capture_ns >= packet.start_capture_ns && std::isfinite(packet.peak_speed_mm_s) &&
                         packet.peak_speed_mm_s >= 0.0f && packet.quality >= 0.0f && packet.quality <= 1.0f;
  if (!fields_ok) return MoveEventDecodeError::kBadField;
  out = packet;
  return MoveEventDecodeError::kNone;
}

}  // namespace kata
