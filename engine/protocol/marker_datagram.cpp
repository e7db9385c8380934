#include "engine/protocol/marker_datagram.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/protocol/wire_format.hpp"

namespace kata {
namespace {

constexpr wire::Opening kOpening{{'K', 'M', 'R', 'K'}, kMarkerDatagramVersion};
constexpr std::array<const char*, kMarkerDecodeErrorKinds> kErrorTexts = {
    "valid datagram",
    "short datagram (fewer than 24 bytes)",
    "bad magic (not KMRK)",
    "unsupported version (not 1)",
    "marker count over 64 or not matching the datagram length",
    "bad CRC-32",
};

}  // namespace

const char* describe(MarkerDecodeError error) noexcept { return wire::describe_error(kErrorTexts, error); }

MarkerDecodeError decode_marker_datagram(std::span<const std::uint8_t> bytes, Frame& frame,
                                         MarkerDatagramInfo& info) noexcept {
  const auto opening = wire::check_opening<MarkerDecodeError>(bytes, kOpening, marker_datagram_bytes(0));
  if (opening != MarkerDecodeError::kNone) return opening;
  const std::uint8_t* p = bytes.data();
  const std::size_t count = wire::get_u16(p + 6);
  if (count > kMaxMarkers || bytes.size() != marker_datagram_bytes(count)) return MarkerDecodeError::kBadCount;
  const std::size_t crc_at = bytes.size() - 4;
  if (!wire::crc_matches(p, crc_at)) return MarkerDecodeError::kBadCrc;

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
  wire::put_opening(p, kOpening);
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
  wire::seal_crc(p, size - 4);
  return size;
}

}  // namespace kata
