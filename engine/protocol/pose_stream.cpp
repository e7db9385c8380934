#include "engine/protocol/pose_stream.hpp"

#include <numeric>

namespace kata {

std::uint64_t PoseStreamCounters::rejected_total() const {
  return std::accumulate(rejected.begin(), rejected.end(), std::uint64_t{0});
}

PoseDecodeError PoseStreamDecoder::decode_datagram(std::span<const std::uint8_t> datagram, PosePacket& out) noexcept {
  const PoseDecodeError error = decode_pose_packet(datagram, out);
  if (error != PoseDecodeError::kNone) {
    ++counters_.rejected[static_cast<std::size_t>(error)];
    return error;
  }
  ++counters_.packets;
  track_sequence(out.sequence);
  return error;
}

void PoseStreamDecoder::track_sequence(std::uint32_t sequence) noexcept {
  if (seen_any_) {
    // Modular difference, so the wrap from 2^32 - 1 to 0 is no gap.
    const std::uint32_t step = sequence - last_sequence_;
    if (step == 0 || step > 0x80000000u) {
      ++counters_.out_of_order;
      return;  // keep the newest sequence seen as the reference
    }
    counters_.missing += step - 1;
  }
  seen_any_ = true;
  last_sequence_ = sequence;
}

}  // namespace kata
