#pragma once
// The pose packet: 48 bytes, little-endian, one per control period, sent to the display
// over UDP (one per datagram) or serial (COBS-framed). Layout in docs/protocol.md:
//   0 "KATA" | 4 version u8 = 1 | 5 flags u8 (PoseFlag) | 6 motion u16 | 8 primitive u16
//   10 reserved u16 = 0 | 12 sequence u32 | 16 capture time ns u64 | 24 send time ns u64
//   32 actor frame u32 | 36 estimate f32 | 40 score f32 | 44 CRC-32 of bytes 0..43
// Encoding and decoding never allocate, throw or lock: both run on the frame path.
#include <cstddef>
#include <cstdint>
#include <span>

#include "engine/runtime/pose_output.hpp"

namespace kata {

inline constexpr std::size_t kPosePacketBytes = 48;
inline constexpr std::uint8_t kPosePacketVersion = 1;
inline constexpr std::size_t kPosePacketCrcOffset = 44;

struct PosePacket {
  std::uint8_t flags = kPoseNoInput;  // PoseFlag bits
  std::uint16_t motion = kNoMotion;
  std::uint16_t primitive = kNoMotion;
  std::uint32_t sequence = 0;         // +1 per packet sent
  std::uint64_t capture_time_ns = 0;  // engine monotonic ns at arrival of the input frame
  std::uint64_t send_time_ns = 0;     // engine monotonic ns when the packet was sent
  std::uint32_t actor_frame = 0;
  float estimate = 0.0f;  // mm
  float score = 0.0f;

  friend bool operator==(const PosePacket&, const PosePacket&) = default;
};

// The packet for one frame step's output. A negative capture time (never produced by a
// monotonic clock) is sent as 0.
PosePacket make_pose_packet(const PoseOutput& pose, std::uint32_t sequence, std::int64_t send_time_ns) noexcept;

// Writes the 48 bytes of `packet`, CRC included.
void encode_pose_packet(const PosePacket& packet, std::span<std::uint8_t, kPosePacketBytes> out) noexcept;

// What is wrong with a buffer that is not a pose packet; checked in this order.
enum class PoseDecodeError : std::uint8_t {
  kNone = 0,
  kShort,            // fewer than 48 bytes
  kLong,             // more than 48 bytes (a datagram or frame carries exactly one packet)
  kBadMagic,         // bytes 0..3 are not "KATA"
  kBadVersion,       // byte 4 is not 1
  kBadCrc,           // bytes 44..47 are not the CRC-32 of bytes 0..43
  kReservedNotZero,  // CRC right but bytes 10..11 not zero (a different protocol revision)
};
inline constexpr std::size_t kPoseDecodeErrorKinds = 7;

// A short constant description ("short packet", "bad CRC", ...), for logs.
const char* describe(PoseDecodeError error) noexcept;

// Decodes `bytes` into `out`; `out` is written only when the result is kNone.
PoseDecodeError decode_pose_packet(std::span<const std::uint8_t> bytes, PosePacket& out) noexcept;

}  // namespace kata
