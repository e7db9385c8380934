// libFuzzer target of COBS decoding and the streaming frame reader of the serial link:
// no input may crash, trip a sanitizer, hang or overrun the reader's fixed buffers. Every
// frame the reader yields must survive encode -> decode unchanged, and the whole input
// must be decodable (or refused) as one encoding too.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string_view>
#include <vector>

#include "engine/protocol/cobs.hpp"
#include "tests/fuzz/fuzz_target.hpp"

namespace {

void check_round_trip(std::span<const std::uint8_t> frame) {
  std::vector<std::uint8_t> encoded(kata::cobs_max_encoded_size(frame.size()));
  const std::size_t n = kata::cobs_encode(frame, encoded);
  if (n == 0 || std::find(encoded.begin(), encoded.begin() + static_cast<std::ptrdiff_t>(n), 0) !=
                    encoded.begin() + static_cast<std::ptrdiff_t>(n)) {
    std::abort();
  }
  std::vector<std::uint8_t> decoded(frame.size());
  const kata::CobsDecodeResult r = kata::cobs_decode(std::span(encoded).first(n), decoded);
  if (r.error != kata::CobsDecodeError::kNone || r.size != frame.size() ||
      !std::equal(frame.begin(), frame.end(), decoded.begin())) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return kata::fuzz::run_parser(data, size, [](std::string_view text) {
    const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    // Chunk sizes taken from the input's first byte, so splits vary with the input.
    const std::size_t chunk = bytes.empty() ? 1 : 1 + bytes[0] % 61;
    kata::CobsFrameReader reader;
    std::uint64_t frames = 0;
    for (std::size_t at = 0; at < bytes.size(); at += chunk) {
      reader.feed(bytes.subspan(at, std::min(chunk, bytes.size() - at)), [&](std::span<const std::uint8_t> frame) {
        if (frame.size() > kata::CobsFrameReader::kMaxEncodedBytes) std::abort();
        ++frames;
        check_round_trip(frame);
      });
    }
    if (frames != reader.counters().frames || reader.counters().bytes != bytes.size()) std::abort();
    std::vector<std::uint8_t> whole(bytes.size());
    const kata::CobsDecodeResult r = kata::cobs_decode(bytes, whole);
    if (r.error == kata::CobsDecodeError::kNone) check_round_trip(std::span(whole).first(r.size));
  });
}
