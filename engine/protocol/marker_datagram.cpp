#include "engine/protocol/marker_datagram.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/protocol/crc32.hpp"
#include "engine/protocol/little_endian.hpp"

namespace kata {
namespace {

constexpr std::uint8_t kMagic[4] = {'K', 'M', 'R', 'K'};

}  // namespace

const char* describe(MarkerDecodeError error) noexcept {
  switch (error) {
    case MarkerDecodeError::kNone: return "valid datagram";
    case MarkerDecodeError::kShort: return "short datagram (fewer than 24 bytes)";
    case MarkerDecodeError::kBadMagic: return "bad magic (not KMRK)";
    case MarkerDecodeError::kBadVersion: return "unsupported version (not 1)";
    case MarkerDecodeError::kBadCount: return "marker count over 64 or not matching the datagram length";
    case MarkerDecodeError::kBadCrc: return "bad CRC-32";
  }
  return "unknown error";
}

MarkerDecodeError decode_marker_datagram(std::span<const std::uint8_t> bytes, Frame& frame,
                                         MarkerDatagramInfo& info) noexcept {
  if (bytes.size() < marker_datagram_bytes(0)) return MarkerDecodeError::kShort;
  const std::uint8_t* p = bytes.data();
  if (!std::equal(std::begin(kMagic), std::end(kMagic), p)) return MarkerDecodeError::kBadMagic;
  if (p[4] != kMarkerDatagramVersion) return MarkerDecodeError::kBadVersion;
  const std::size_t count = wire::get_u16(p + 6);
  if (count > kMaxMarkers || bytes.size() != marker_datagram_bytes(count)) return MarkerDecodeError::kBadCount;
  const std::size_t crc_at = bytes.size() - 4;
  if (wire::get_u32(p + crc_at) != wire::crc32_of(p, crc_at)) return MarkerDecodeError::kBadCrc;

  info.flags = p[5];
  info.sequence = wire::get_u32(p + 8);
  info.sender_capture_time_ns = wire::get_u64(p + 12);
  info.occluded = 0;
  info.implausible = 0;
  frame.marker_count = static_cast<std::uint16_t>(count);
  frame.sequence = info.sequence;
  frame.capture_time_ns = static_cast<std::int64_t>(info.sender_capture_time_ns & 0x7FFFFFFFFFFFFFFFull);
  frame.valid.reset();
  const std::uint8_t* xyz = p + kMarkerDatagramHeaderBytes;
  for (std::size_t i = 0; i < count; ++i, xyz += 12) {
    const Vec3f position(wire::get_f32(xyz), wire::get_f32(xyz + 4), wire::get_f32(xyz + 8));
    if (position.array().isNaN().any()) {
      ++info.occluded;
      frame.position_mm[i] = Vec3f::Zero();
      continue;
    }
    frame.set_marker(i, position);
    if (!frame.valid[i]) ++info.implausible;
  }
  for (std::size_t i = count; i < kMaxMarkers; ++i) frame.position_mm[i] = Vec3f::Zero();
  return MarkerDecodeError::kNone;
}

std::size_t encode_marker_datagram(const Frame& frame, std::uint8_t flags, std::uint32_t sequence,
                                   std::uint64_t capture_time_ns, std::span<std::uint8_t> out) noexcept {
  const std::size_t count = frame.marker_count;
  if (count > kMaxMarkers) return 0;
  const std::size_t size = marker_datagram_bytes(count);
  if (out.size() < size) return 0;
  std::uint8_t* p = out.data();
  std::copy(std::begin(kMagic), std::end(kMagic), p);
  p[4] = kMarkerDatagramVersion;
  p[5] = flags;
  wire::put_u16(p + 6, static_cast<std::uint16_t>(count));
  wire::put_u32(p + 8, sequence);
  wire::put_u64(p + 12, capture_time_ns);
  std::uint8_t* xyz = p + kMarkerDatagramHeaderBytes;
  constexpr float kOccluded = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < count; ++i, xyz += 12) {
    for (int axis = 0; axis < 3; ++axis) {
      wire::put_f32(xyz + 4 * axis, frame.valid[i] ? frame.position_mm[i][axis] : kOccluded);
    }
  }
  wire::put_u32(p + size - 4, wire::crc32_of(p, size - 4));
  return size;
}

}  // namespace kata
