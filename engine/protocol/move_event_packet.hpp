#pragma once
// The move-event packet: 56 bytes, little-endian, sent on the pose link right after the
// pose packet of the period in which a move completed (a primitive or a whole motion,
// engine/runtime/move_detector.hpp). Over UDP one per datagram, over serial one COBS
// frame, like the pose packet; its own magic "KMOV", version, sequence and CRC-32.
// Layout in docs/protocol.md ("Move-event packet"):
//   0 "KMOV" | 4 version u8 = 1 | 5 reserved u8 = 0 | 6 motion u16 | 8 primitive u16
//   (0xFFFE whole motion) | 10 reserved u16 = 0 | 12 event sequence u32 | 16 pose
//   sequence u32 | 20 peak speed f32 mm/s | 24 start capture ns u64 | 32 end capture ns
//   u64 | 40 send time ns u64 | 48 quality f32 | 52 CRC-32 of bytes 0..51
// Encoding and decoding never allocate, throw or lock: both run on the frame path.
#include <cstddef>
#include <cstdint>
#include <span>

#include "engine/runtime/move_event.hpp"

namespace kata {

inline constexpr std::size_t kMoveEventPacketBytes = 56;
inline constexpr std::uint8_t kMoveEventPacketVersion = 1;
inline constexpr std::size_t kMoveEventPacketCrcOffset = 52;
// The first four bytes, "KMOV"; receivers dispatch on them (the pose packet's are "KATA").
inline constexpr std::uint8_t kMoveEventMagic[4] = {'K', 'M', 'O', 'V'};

struct MoveEventPacket {
  std::uint16_t motion = 0;            // index into the tables' motions
  std::uint16_t primitive = 0;         // index into its primitives, or kWholeMotion
  std::uint32_t sequence = 0;          // +1 per event packet produced (its own count, not the pose's)
  std::uint32_t pose_sequence = 0;     // the sequence of the pose packet this event follows
  float peak_speed_mm_s = 0.0f;        // mm/s, finite, >= 0
  std::uint64_t start_capture_ns = 0;  // engine monotonic ns, <= end
  std::uint64_t end_capture_ns = 0;
  std::uint64_t send_time_ns = 0;  // engine monotonic ns when the packet was sent
  float quality = 0.0f;            // 0..1

  friend bool operator==(const MoveEventPacket&, const MoveEventPacket&) = default;
};

// The packet for one event. Negative times (never produced by a monotonic clock) are
// sent as 0; a peak speed that is not finite or negative as 0; the quality clamped to
// [0, 1] (NaN as 0), so whatever the producer did the packet decodes.
MoveEventPacket make_move_event_packet(const MoveEvent& event, std::uint32_t sequence, std::uint32_t pose_sequence,
                                       std::int64_t send_time_ns) noexcept;

// The event a valid packet carries (times as signed ns).
MoveEvent to_move_event(const MoveEventPacket& packet) noexcept;

// Writes the 56 bytes of `packet`, CRC included.
void encode_move_event_packet(const MoveEventPacket& packet,
                              std::span<std::uint8_t, kMoveEventPacketBytes> out) noexcept;

// What is wrong with a buffer that is not a move-event packet; checked in this order.
enum class MoveEventDecodeError : std::uint8_t {
  kNone = 0,
  kShort,            // fewer than 56 bytes
  kLong,             // more than 56 bytes (a datagram or frame carries exactly one packet)
  kBadMagic,         // bytes 0..3 are not "KMOV"
  kBadVersion,       // byte 4 is not 1
  kBadCrc,           // bytes 52..55 are not the CRC-32 of bytes 0..51
  kReservedNotZero,  // CRC right but byte 5 or bytes 10..11 not zero (another revision)
  kBadField,         // CRC right but a field out of its range: motion 0xFFFF, primitive
                     // 0xFFFF, end before start, peak speed negative or not finite,
                     // quality outside [0, 1] or NaN
};
inline constexpr std::size_t kMoveEventDecodeErrorKinds = 8;

// A short constant description, for logs.
const char* describe(MoveEventDecodeError error) noexcept;

// Decodes `bytes` into `out`; `out` is written only when the result is kNone.
MoveEventDecodeError decode_move_event_packet(std::span<const std::uint8_t> bytes, MoveEventPacket& out) noexcept;

// True when bytes begin with "KMOV" (at least 4 bytes): the stream decoder's dispatch.
bool has_move_event_magic(std::span<const std::uint8_t> bytes) noexcept;

}  // namespace kata
