#include "engine/protocol/pose_packet.hpp"

#include "engine/protocol/wire_format.hpp"

namespace kata {
namespace {

constexpr wire::Opening kOpening{{'K', 'A', 'T', 'A'}, kPosePacketVersion};
constexpr std::array<const char*, kPoseDecodeErrorKinds> kErrorTexts = {
    "valid packet",
    "short packet (fewer than 48 bytes)",
    "long packet (more than 48 bytes)",
    "bad magic (not KATA)",
    "unsupported version (not 1)",
    "bad CRC-32",
    "reserved field not zero",
};

// After the link head: bytes 16..43, then the CRC.
using PoseBody = wire::FieldSequence<wire::kLinkHeadBytes, &PosePacket::capture_time_ns, &PosePacket::send_time_ns,
                                     &PosePacket::actor_frame, &PosePacket::estimate, &PosePacket::score>;
static_assert(PoseBody::kEnd == kPosePacketCrcOffset);

}  // namespace

PosePacket make_pose_packet(const PoseOutput& pose, std::uint32_t sequence, std::int64_t send_time_ns) noexcept {
  PosePacket packet;
  packet.flags = pose.flags;
  packet.motion = pose.motion;
  packet.primitive = pose.primitive;
  packet.sequence = sequence;
  packet.capture_time_ns = pose.capture_time_ns < 0 ? 0 : static_cast<std::uint64_t>(pose.capture_time_ns);
  packet.send_time_ns = send_time_ns < 0 ? 0 : static_cast<std::uint64_t>(send_time_ns);
  packet.actor_frame = pose.actor_frame;
  packet.estimate = pose.estimate;
  packet.score = pose.score;
  return packet;
}

void encode_pose_packet(const PosePacket& packet, std::span<std::uint8_t, kPosePacketBytes> out) noexcept {
  std::uint8_t* p = out.data();
  wire::put_link_head(p, kOpening, {packet.flags, packet.motion, packet.primitive, packet.sequence});
  PoseBody::put_all(p, packet);
  wire::seal_crc(p, kPosePacketCrcOffset);
}

const char* describe(PoseDecodeError error) noexcept { return wire::describe_error(kErrorTexts, error); }

PoseDecodeError decode_pose_packet(std::span<const std::uint8_t> bytes, PosePacket& out) noexcept {
  const auto opening = wire::check_fixed_opening<PoseDecodeError>(bytes, kOpening, kPosePacketBytes);
  if (opening != PoseDecodeError::kNone) return opening;
  const std::uint8_t* p = bytes.data();
  if (!wire::crc_matches(p, kPosePacketCrcOffset)) return PoseDecodeError::kBadCrc;
  if (!wire::link_head_reserved_zero(p)) return PoseDecodeError::kReservedNotZero;
  const wire::LinkHead head = wire::get_link_head(p);
  out.flags = head.flags;
  out.motion = head.motion;
  out.primitive = head.primitive;
  out.sequence = head.sequence;
  PoseBody::get_all(p, out);
  return PoseDecodeError::kNone;
}

}  // namespace kata
