// libFuzzer target: the ReActor packet decoder (hal/reactor/reactor_codec). It never
// throws, so the target checks what it promises instead: every push is bounded by the
// capacity, decoded frames have a legal marker count and only plausible valid
// positions, the extended sequence strictly increases, and the input is fed in
// chunks whose sizes come from the input itself (so that split points are fuzzed too).
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "hal/reactor/reactor_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace kata::reactor;
  static ReactorDecoder decoder(2 * kMaxPacketBytes);  // the smallest buffer allowed
  decoder.reset();
  const DecoderCounters before = decoder.counters();
  DecodedPacket packet;
  bool have_previous = false;
  std::uint64_t previous = 0;
  std::size_t at = 0;
  while (at < size) {
    const std::size_t chunk = std::min<std::size_t>(size - at, 1 + data[at] * 4u);
    const std::size_t taken = decoder.push(data + at, chunk);
    if (taken > chunk || decoder.buffered() > decoder.capacity()) std::abort();
    at += taken;
    while (decoder.next(packet)) {
      if (packet.frame.marker_count > kata::kMaxMarkers) std::abort();
      for (std::size_t i = 0; i < packet.frame.marker_count; ++i) {
        if (packet.frame.valid[i] && !kata::is_plausible_position(packet.frame.position_mm[i])) std::abort();
      }
      if (have_previous && packet.frame.sequence <= previous) std::abort();
      have_previous = true;
      previous = packet.frame.sequence;
    }
    if (taken == 0) break;  // a full buffer that next() could not drain would be a bug
  }
  if (at < size) std::abort();
  if (decoder.counters().packets - before.packets > size / packet_bytes(0)) std::abort();
  return 0;
}
