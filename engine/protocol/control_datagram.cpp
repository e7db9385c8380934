#include "engine/protocol/control_datagram.hpp"

#include <algorithm>

#include "engine/protocol/little_endian.hpp"

namespace kata {
namespace {

constexpr std::uint8_t kMagic[4] = {'K', 'C', 'T', 'L'};

}  // namespace

bool encode_control_datagram(const ControlDatagram& datagram, ControlMac& mac,
                             std::span<std::uint8_t, kControlDatagramBytes> out) noexcept {
  std::uint8_t* p = out.data();
  std::copy(std::begin(kMagic), std::end(kMagic), p);
  p[4] = kControlDatagramVersion;
  p[5] = static_cast<std::uint8_t>(datagram.command);
  wire::put_u16(p + 6, 0);
  wire::put_u64(p + 8, datagram.counter);
  return mac.compute(out.first<kControlMacOffset>(), out.subspan<kControlMacOffset, kControlMacBytes>());
}

const char* describe(ControlDecodeError error) noexcept {
  switch (error) {
    case ControlDecodeError::kNone: return "valid control datagram";
    case ControlDecodeError::kShort: return "short datagram (fewer than 48 bytes)";
    case ControlDecodeError::kLong: return "long datagram (more than 48 bytes)";
    case ControlDecodeError::kBadMagic: return "bad magic (not KCTL)";
    case ControlDecodeError::kBadVersion: return "unsupported version (not 1)";
    case ControlDecodeError::kBadMac: return "bad HMAC (unsigned, forged or damaged)";
    case ControlDecodeError::kReservedNotZero: return "reserved field not zero";
    case ControlDecodeError::kUnknownCommand: return "unknown command code";
  }
  return "unknown error";
}

ControlDecodeError decode_control_datagram(std::span<const std::uint8_t> bytes, ControlMac& mac,
                                           ControlDatagram& out) noexcept {
  if (bytes.size() < kControlDatagramBytes) return ControlDecodeError::kShort;
  if (bytes.size() > kControlDatagramBytes) return ControlDecodeError::kLong;
  const std::uint8_t* p = bytes.data();
  if (!std::equal(std::begin(kMagic), std::end(kMagic), p)) return ControlDecodeError::kBadMagic;
  if (p[4] != kControlDatagramVersion) return ControlDecodeError::kBadVersion;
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
