#include "engine/protocol/pose_packet.hpp"

#include <algorithm>

#include "engine/protocol/crc32.hpp"
#include "engine/protocol/little_endian.hpp"

namespace kata {
namespace {

constexpr std::uint8_t kMagic[4] = {'K', 'A', 'T', 'A'};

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
  std::copy(std::begin(kMagic), std::end(kMagic), p);
  p[4] = kPosePacketVersion;
  p[5] = packet.flags;
  wire::put_u16(p + 6, packet.motion);
  wire::put_u16(p + 8, packet.primitive);
  wire::put_u16(p + 10, 0);
  wire::put_u32(p + 12, packet.sequence);
  wire::put_u64(p + 16, packet.capture_time_ns);
  wire::put_u64(p + 24, packet.send_time_ns);
  wire::put_u32(p + 32, packet.actor_frame);
  wire::put_f32(p + 36, packet.estimate);
  wire::put_f32(p + 40, packet.score);
  wire::put_u32(p + kPosePacketCrcOffset, wire::crc32_of(p, kPosePacketCrcOffset));
}

const char* describe(PoseDecodeError error) noexcept {
  switch (error) {
    case PoseDecodeError::kNone: return "valid packet";
    case PoseDecodeError::kShort: return "short packet (fewer than 48 bytes)";
    case PoseDecodeError::kLong: return "long packet (more than 48 bytes)";
    case PoseDecodeError::kBadMagic: return "bad magic (not KATA)";
    case PoseDecodeError::kBadVersion: return "unsupported version (not 1)";
    case PoseDecodeError::kBadCrc: return "bad CRC-32";
    case PoseDecodeError::kReservedNotZero: return "reserved field not zero";
  }
  return "unknown error";
}

PoseDecodeError decode_pose_packet(std::span<const std::uint8_t> bytes, PosePacket& out) noexcept {
  if (bytes.size() < kPosePacketBytes) return PoseDecodeError::kShort;
  if (bytes.size() > kPosePacketBytes) return PoseDecodeError::kLong;
  const std::uint8_t* p = bytes.data();
  if (!std::equal(std::begin(kMagic), std::end(kMagic), p)) return PoseDecodeError::kBadMagic;
  if (p[4] != kPosePacketVersion) return PoseDecodeError::kBadVersion;
  if (wire::get_u32(p + kPosePacketCrcOffset) != wire::crc32_of(p, kPosePacketCrcOffset)) {
    return PoseDecodeError::kBadCrc;
  }
  if (wire::get_u16(p + 10) != 0) return PoseDecodeError::kReservedNotZero;
  out.flags = p[5];
  out.motion = wire::get_u16(p + 6);
  out.primitive = wire::get_u16(p + 8);
  out.sequence = wire::get_u32(p + 12);
  out.capture_time_ns = wire::get_u64(p + 16);
  out.send_time_ns = wire::get_u64(p + 24);
  out.actor_frame = wire::get_u32(p + 32);
  out.estimate = wire::get_f32(p + 36);
  out.score = wire::get_f32(p + 40);
  return PoseDecodeError::kNone;
}

}  // namespace kata
