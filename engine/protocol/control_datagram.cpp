#include "engine/protocol/control_datagram.hpp"

#include "engine/protocol/wire_format.hpp"

namespace kata {
namespace {

constexpr wire::Opening kOpening{{'K', 'C', 'T', 'L'}, kControlDatagramVersion};
constexpr std::array<const char*, kControlDecodeErrorKinds> kErrorTexts = {
    "valid control datagram",
    "short datagram (fewer than 48 bytes)",
    "long datagram (more than 48 bytes)",
    "bad magic (not KCTL)",
    "unsupported version (not 1)",
    "bad HMAC (unsigned, forged or damaged)",
    "reserved field not zero",
    "unknown command code",
};

}  // namespace

bool encode_control_datagram(const ControlDatagram& datagram, ControlMac& mac,
                             std::span<std::uint8_t, kControlDatagramBytes> out) noexcept {
  std::uint8_t* p = out.data();
  wire::put_opening(p, kOpening);
  p[5] = static_cast<std::uint8_t>(datagram.command);
  wire::put_u16(p + 6, 0);
  wire::put_u64(p + 8, datagram.counter);
  return mac.compute(out.first<kControlMacOffset>(), out.subspan<kControlMacOffset, kControlMacBytes>());
}

const char* describe(ControlDecodeError error) noexcept { return wire::describe_error(kErrorTexts, error); }

ControlDecodeError decode_control_datagram(std::span<const std::uint8_t> bytes, ControlMac& mac,
                                           ControlDatagram& out) noexcept {
  const auto opening = wire::check_fixed_opening<ControlDecodeError>(bytes, kOpening, kControlDatagramBytes);
  if (opening != ControlDecodeError::kNone) return opening;
  const std::uint8_t* p = bytes.data();
  const auto whole = bytes.first<kControlDatagramBytes>();
  if (!mac.verify(whole.first<kControlMacOffset>(), whole.subspan<kControlMacOffset, kControlMacBytes>())) {
    return ControlDecodeError::kBadMac;
  }
  if (wire::get_u16(p + 6) != 0) return ControlDecodeError::kReservedNotZero;
  if (!is_kiosk_command(p[5])) return ControlDecodeError::kUnknownCommand;
  out.command = static_cast<KioskCommand>(p[5]);
  out.counter = wire::get_u64(p + 8);
  return ControlDecodeError::kNone;
}

}  // namespace kata
