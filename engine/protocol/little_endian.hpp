#pragma once
// Little-endian field access for the wire formats (docs/protocol.md). Explicit byte
// shifts, so the layout does not depend on the host's byte order or on struct padding.
// The caller guarantees the bounds (the codecs check lengths once, up front); nothing
// here throws or allocates, so the frame path can use it. (engine/io/byte_cursor is the
// bounds-checked reader for files; it throws, which the frame path must not.)
#include <bit>
#include <cstdint>

namespace kata::wire {

inline void put_u16(std::uint8_t* at, std::uint16_t v) noexcept {
  at[0] = static_cast<std::uint8_t>(v);
  at[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put_u32(std::uint8_t* at, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) at[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline void put_u64(std::uint8_t* at, std::uint64_t v) noexcept {
  for (int i = 0; i < 8; ++i) at[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline void put_f32(std::uint8_t* at, float v) noexcept { put_u32(at, std::bit_cast<std::uint32_t>(v)); }

inline std::uint16_t get_u16(const std::uint8_t* at) noexcept {
  return static_cast<std::uint16_t>(at[0] | (at[1] << 8));
}
inline std::uint32_t get_u32(const std::uint8_t* at) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(at[i]) << (8 * i);
  return v;
}
inline std::uint64_t get_u64(const std::uint8_t* at) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(at[i]) << (8 * i);
  return v;
}
inline float get_f32(const std::uint8_t* at) noexcept { return std::bit_cast<float>(get_u32(at)); }

}  // namespace kata::wire
