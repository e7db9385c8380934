#pragma once
// Little-endian field access for the wire formats (docs/protocol.md). Explicit byte
// shifts, so the layout does not depend on the host's byte order or on struct padding.
// The caller guarantees the bounds (the codecs check lengths once, up front); nothing
// here throws or allocates, so the frame path can use it. (engine/io/byte_cursor is the
// bounds-checked reader for files; it throws, which the frame path must not.)
#include <bit>
#include <cstddef>
#include <cstdint>
#include <type_traits>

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

// put/get by type, for the field sequences below.
template <class T>
void put(std::uint8_t* at, T v) noexcept {
  if constexpr (std::is_same_v<T, std::uint8_t>) {
    at[0] = v;
  } else if constexpr (std::is_same_v<T, std::uint16_t>) {
    put_u16(at, v);
  } else if constexpr (std::is_same_v<T, std::uint32_t>) {
    put_u32(at, v);
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    put_u64(at, v);
  } else {
    static_assert(std::is_same_v<T, float>, "a wire field is u8, u16, u32, u64 or f32");
    put_f32(at, v);
  }
}
template <class T>
T get(const std::uint8_t* at) noexcept {
  if constexpr (std::is_same_v<T, std::uint8_t>) {
    return at[0];
  } else if constexpr (std::is_same_v<T, std::uint16_t>) {
    return get_u16(at);
  } else if constexpr (std::is_same_v<T, std::uint32_t>) {
    return get_u32(at);
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    return get_u64(at);
  } else {
    static_assert(std::is_same_v<T, float>, "a wire field is u8, u16, u32, u64 or f32");
    return get_f32(at);
  }
}

template <class Member>
struct MemberOf;
template <class Packet, class T>
struct MemberOf<T Packet::*> {
  using type = T;
};

// Members of a packet struct laid out one after the other from byte `Begin`, each as
// wide as its type: the one description of a fixed layout that both the encoder and
// the decoder use, so the two cannot disagree on an offset. kEnd is the byte after the
// last field (a codec static_asserts it against its CRC offset).
template <std::size_t Begin, auto... Members>
struct FieldSequence {
  static constexpr std::size_t kEnd = Begin + (sizeof(typename MemberOf<decltype(Members)>::type) + ...);

  template <class Packet>
  static void put_all(std::uint8_t* at, const Packet& packet) noexcept {
    std::size_t offset = Begin;
    ((put(at + offset, packet.*Members), offset += sizeof(packet.*Members)), ...);
  }
  template <class Packet>
  static void get_all(const std::uint8_t* at, Packet& packet) noexcept {
    std::size_t offset = Begin;
    ((packet.*Members = get<typename MemberOf<decltype(Members)>::type>(at + offset),
      offset += sizeof(packet.*Members)),
     ...);
  }
};

}  // namespace kata::wire
