// libFuzzer target of the control datagram decoder with the real HMAC-SHA256: no input
// may crash, trip a sanitizer or hang, and none may decode without the key. A mutated
// datagram almost never keeps its tag, so each 48-byte input is also decoded with its
// tag made right (as a key holder would sign it), which reaches the reserved-field and
// command checks; every datagram that decodes must re-encode to the same bytes.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string_view>
#include <vector>

#include "engine/protocol/control_datagram.hpp"
#include "hal/crypto/hmac_sha256.hpp"
#include "tests/fuzz/fuzz_target.hpp"

namespace {

kata::HmacSha256& receiver_mac() {
  static kata::HmacSha256 mac(std::vector<std::uint8_t>(32, 0x6b));
  return mac;
}

// The key of docs/control.md's test vector: the seed corpus is signed with it, so seeds
// and their mutations reach the checks after the tag only through the resealed path.
kata::HmacSha256& sealing_mac() {
  static kata::HmacSha256 mac([] {
    std::vector<std::uint8_t> key(32);
    for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(i);
    return key;
  }());
  return mac;
}

void decode_and_check(std::span<const std::uint8_t> bytes, kata::ControlMac& mac) {
  kata::ControlDatagram datagram;
  if (kata::decode_control_datagram(bytes, mac, datagram) != kata::ControlDecodeError::kNone) return;
  std::array<std::uint8_t, kata::kControlDatagramBytes> again{};
  if (!kata::encode_control_datagram(datagram, mac, again)) std::abort();
  if (!std::equal(again.begin(), again.end(), bytes.begin(), bytes.end())) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return kata::fuzz::run_parser(data, size, [](std::string_view text) {
    const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    decode_and_check(bytes, receiver_mac());
    decode_and_check(bytes, sealing_mac());
    if (bytes.size() == kata::kControlDatagramBytes) {
      std::array<std::uint8_t, kata::kControlDatagramBytes> sealed{};
      std::copy(bytes.begin(), bytes.end(), sealed.begin());
      if (!sealing_mac().compute(std::span(sealed).first<kata::kControlMacOffset>(),
                                 std::span(sealed).subspan<kata::kControlMacOffset, kata::kControlMacBytes>())) {
        std::abort();
      }
      decode_and_check(sealed, sealing_mac());
      // Sealed under one key, refused under another.
      kata::ControlDatagram datagram;
      const kata::ControlDecodeError other = kata::decode_control_datagram(sealed, receiver_mac(), datagram);
      if (other == kata::ControlDecodeError::kNone || other == kata::ControlDecodeError::kUnknownCommand ||
          other == kata::ControlDecodeError::kReservedNotZero) {
        std::abort();
      }
    }
  });
}
