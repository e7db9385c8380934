// libFuzzer target of the pose packet decoder and the pose stream decoder (datagrams and
// the COBS-framed serial stream): no input may crash, trip a sanitizer or hang. A
// mutated packet almost never keeps its CRC, so each 48-byte input is also decoded with
// its CRC made right, which reaches the reserved-field check and the field decoding;
// every packet that decodes must re-encode to the same bytes.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string_view>

#include "engine/protocol/crc32.hpp"
#include "engine/protocol/little_endian.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "engine/protocol/pose_stream.hpp"
#include "tests/fuzz/fuzz_target.hpp"

namespace {

void decode_and_check(std::span<const std::uint8_t> bytes) {
  kata::PosePacket packet;
  if (kata::decode_pose_packet(bytes, packet) != kata::PoseDecodeError::kNone) return;
  std::array<std::uint8_t, kata::kPosePacketBytes> again{};
  kata::encode_pose_packet(packet, again);
  if (!std::equal(again.begin(), again.end(), bytes.begin())) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return kata::fuzz::run_parser(data, size, [](std::string_view text) {
    const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    decode_and_check(bytes);
    kata::PoseStreamDecoder decoder;
    kata::PosePacket packet;
    const bool datagram_ok = decoder.decode_datagram(bytes, packet) == kata::PoseDecodeError::kNone;
    std::uint64_t yielded = 0;
    decoder.feed_stream(bytes, [&](const kata::PosePacket&) { ++yielded; });
    if (decoder.counters().packets != yielded + (datagram_ok ? 1 : 0)) std::abort();
    if (bytes.size() == kata::kPosePacketBytes) {
      std::array<std::uint8_t, kata::kPosePacketBytes> sealed{};
      std::copy(bytes.begin(), bytes.end(), sealed.begin());
      kata::wire::put_u32(sealed.data() + kata::kPosePacketCrcOffset,
                          kata::wire::crc32_of(sealed.data(), kata::kPosePacketCrcOffset));
      decode_and_check(sealed);
    }
  });
}
