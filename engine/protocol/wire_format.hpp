#pragma once
// What every kata wire format shares (docs/protocol.md): it opens with four bytes of
// magic and a version byte, most end with the CRC-32 of the bytes before it, and each
// names its errors in an enum whose first values are the same: kNone, kShort, then
// (fixed-size formats) kLong, then kBadMagic and kBadVersion. The four codecs (pose,
// move event, marker datagram, control datagram) write and check that opening here,
// so the order of the checks, and so the error a damaged buffer gets, is one rule.
// Nothing here allocates, throws or locks: the codecs run on the frame path.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "engine/protocol/crc32.hpp"
#include "engine/protocol/little_endian.hpp"

namespace kata::wire {

using Magic = std::array<std::uint8_t, 4>;
inline constexpr std::size_t kVersionOffset = 4;

struct Opening {
  Magic magic;
  std::uint8_t version;
};

inline void put_opening(std::uint8_t* at, const Opening& opening) noexcept {
  std::copy(opening.magic.begin(), opening.magic.end(), at);
  at[kVersionOffset] = opening.version;
}

inline bool has_magic(std::span<const std::uint8_t> bytes, const Magic& magic) noexcept {
  return bytes.size() >= magic.size() && std::equal(magic.begin(), magic.end(), bytes.begin());
}

// The first error of a buffer that must hold at least `min_bytes` and open with
// `opening`, in the formats' order: kShort, kBadMagic, kBadVersion; else kNone.
template <class Error>
Error check_opening(std::span<const std::uint8_t> bytes, const Opening& opening, std::size_t min_bytes) noexcept {
  if (bytes.size() < min_bytes || bytes.size() <= kVersionOffset) return Error::kShort;
  if (!has_magic(bytes, opening.magic)) return Error::kBadMagic;
  if (bytes[kVersionOffset] != opening.version) return Error::kBadVersion;
  return Error::kNone;
}

// The same for a format of exactly `size` bytes: kShort, kLong, kBadMagic, kBadVersion.
template <class Error>
Error check_fixed_opening(std::span<const std::uint8_t> bytes, const Opening& opening, std::size_t size) noexcept {
  if (bytes.size() > size) return Error::kLong;
  return check_opening<Error>(bytes, opening, size);
}

// The first 16 bytes of both packets on the pose link (pose and move event), so that a
// receiver reads what motion and primitive a packet is about before it knows which:
//   0 magic | 4 version u8 | 5 flags u8 (pose) or reserved 0 (move event) | 6 motion u16
//   8 primitive u16 | 10 reserved u16 = 0 | 12 sequence u32
struct LinkHead {
  std::uint8_t flags = 0;
  std::uint16_t motion = 0;
  std::uint16_t primitive = 0;
  std::uint32_t sequence = 0;
};
inline constexpr std::size_t kLinkHeadBytes = 16;

inline void put_link_head(std::uint8_t* at, const Opening& opening, const LinkHead& head) noexcept {
  put_opening(at, opening);
  at[5] = head.flags;
  put_u16(at + 6, head.motion);
  put_u16(at + 8, head.primitive);
  put_u16(at + 10, 0);
  put_u32(at + 12, head.sequence);
}
inline LinkHead get_link_head(const std::uint8_t* at) noexcept {
  return LinkHead{at[5], get_u16(at + 6), get_u16(at + 8), get_u32(at + 12)};
}
inline bool link_head_reserved_zero(const std::uint8_t* at) noexcept { return get_u16(at + 10) == 0; }

// The CRC-32 of bytes [0, crc_at) written at crc_at, and its check.
inline void seal_crc(std::uint8_t* bytes, std::size_t crc_at) noexcept {
  put_u32(bytes + crc_at, crc32_of(bytes, crc_at));
}
inline bool crc_matches(const std::uint8_t* bytes, std::size_t crc_at) noexcept {
  return get_u32(bytes + crc_at) == crc32_of(bytes, crc_at);
}

// A format's error descriptions, one per enum value in order; describe() of each codec
// is a lookup, so a value without a text cannot be added silently (the array's size is
// the enum's count).
template <class Error, std::size_t Kinds>
const char* describe_error(const std::array<const char*, Kinds>& texts, Error error) noexcept {
  const auto index = static_cast<std::size_t>(error);
  return index < Kinds ? texts[index] : "unknown error";
}

}  // namespace kata::wire
