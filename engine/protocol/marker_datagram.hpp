#pragma once
// The marker datagram "KMRK": one frame of markers per UDP datagram, for live systems
// that forward their markers over the network. Little-endian; docs/protocol.md:
//   0 "KMRK" | 4 version u8 = 1 | 5 flags u8 | 6 marker count M u16 | 8 sequence u32
//   12 capture time ns u64 (sender's clock) | 20 M x (x, y, z) f32 mm, NaN = occluded
//   20 + 12 M: CRC-32 of bytes 0 .. 20 + 12 M - 1
// KMRK carries no labels: the receiver knows the layout. Never allocates or throws.
#include <cstddef>
#include <cstdint>
#include <span>

#include "engine/core/frame.hpp"

namespace kata {

inline constexpr std::uint8_t kMarkerDatagramVersion = 1;
inline constexpr std::size_t kMarkerDatagramHeaderBytes = 20;

// Bytes of a datagram of `markers` markers, CRC included.
constexpr std::size_t marker_datagram_bytes(std::size_t markers) {
  return kMarkerDatagramHeaderBytes + 12 * markers + 4;
}
// The largest datagram kata accepts (kMaxMarkers markers): 792 bytes.
inline constexpr std::size_t kMarkerDatagramMaxBytes = marker_datagram_bytes(kMaxMarkers);

// What is wrong with a buffer that is not a marker datagram; checked in this order.
enum class MarkerDecodeError : std::uint8_t {
  kNone = 0,
  kShort,       // shorter than a datagram of zero markers (24 bytes)
  kBadMagic,    // bytes 0..3 are not "KMRK"
  kBadVersion,  // byte 4 is not 1
  kBadCount,    // M > kMaxMarkers, or the length is not 24 + 12 M
  kBadCrc,      // the last 4 bytes are not the CRC-32 of the rest
};
inline constexpr std::size_t kMarkerDecodeErrorKinds = 6;

const char* describe(MarkerDecodeError error) noexcept;

// What a valid datagram said besides its markers.
struct MarkerDatagramInfo {
  std::uint8_t flags = 0;
  std::uint32_t sequence = 0;
  std::uint64_t sender_capture_time_ns = 0;
  std::uint16_t occluded = 0;     // markers sent as NaN (the format's "occluded")
  std::uint16_t implausible = 0;  // markers with an infinite or out-of-range coordinate (corrupt)
};

// Decodes `bytes` into `frame` (marker_count, position_mm, valid; a NaN, infinite or
// implausible coordinate makes its marker invalid) and `info`. frame.sequence and
// frame.capture_time_ns are set from the datagram; a receiver replaces the capture time
// with its own clock's. `frame` and `info` are written only when the result is kNone.
MarkerDecodeError decode_marker_datagram(std::span<const std::uint8_t> bytes, Frame& frame,
                                         MarkerDatagramInfo& info) noexcept;

// Writes the datagram of frame's first marker_count markers (invalid ones as NaN) and
// returns its size, or 0 when `out` is too small or marker_count > kMaxMarkers.
std::size_t encode_marker_datagram(const Frame& frame, std::uint8_t flags, std::uint32_t sequence,
                                   std::uint64_t capture_time_ns, std::span<std::uint8_t> out) noexcept;

}  // namespace kata
