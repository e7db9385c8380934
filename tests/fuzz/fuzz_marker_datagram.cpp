// libFuzzer target of the KMRK marker datagram decoder: no input may crash, trip a
// sanitizer or hang. Each input is also decoded with its trailing CRC made right, which
// sends mutations into the count and coordinate handling; a datagram that decodes must
// survive encode -> decode with the same markers and validity.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string_view>
#include <vector>

#include "engine/protocol/crc32.hpp"
#include "engine/protocol/little_endian.hpp"
#include "engine/protocol/marker_datagram.hpp"
#include "tests/fuzz/fuzz_target.hpp"

namespace {

void decode_and_check(std::span<const std::uint8_t> bytes) {
  kata::Frame frame;
  kata::MarkerDatagramInfo info;
  if (kata::decode_marker_datagram(bytes, frame, info) != kata::MarkerDecodeError::kNone) return;
  if (frame.marker_count > kata::kMaxMarkers) std::abort();
  std::array<std::uint8_t, kata::kMarkerDatagramMaxBytes> again{};
  const std::size_t size =
      kata::encode_marker_datagram(frame, info.flags, info.sequence, info.sender_capture_time_ns, again);
  if (size != bytes.size()) std::abort();
  kata::Frame back;
  kata::MarkerDatagramInfo back_info;
  if (kata::decode_marker_datagram(std::span(again).first(size), back, back_info) != kata::MarkerDecodeError::kNone) {
    std::abort();
  }
  if (back.valid != frame.valid || back.marker_count != frame.marker_count) std::abort();
  for (std::size_t i = 0; i < frame.marker_count; ++i) {
    if (frame.valid[i] && back.position_mm[i] != frame.position_mm[i]) std::abort();
    if (!kata::is_plausible_position(frame.position_mm[i])) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return kata::fuzz::run_parser(data, size, [](std::string_view text) {
    const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    decode_and_check(bytes);
    if (bytes.size() < 4 || bytes.size() > kata::kMarkerDatagramMaxBytes + 64) return;
    std::vector<std::uint8_t> sealed(bytes.begin(), bytes.end());
    kata::wire::put_u32(sealed.data() + sealed.size() - 4, kata::wire::crc32_of(sealed.data(), sealed.size() - 4));
    decode_and_check(sealed);
  });
}
