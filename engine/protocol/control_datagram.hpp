#pragma once
// The control datagram: 48 bytes, little-endian, one signed command to the kiosk over
// UDP (docs/control.md). Layout:
//   0 "KCTL" | 4 version u8 = 1 | 5 command u8 (KioskCommand) | 6 reserved u16 = 0
//   8 counter u64 (the sender's CLOCK_REALTIME ns when it signed)
//   16 HMAC-SHA256 tag, 32 bytes, over bytes 0..15
// The engine links no crypto library: the tag is computed and checked through a
// ControlMac the caller supplies (hal/crypto/hmac_sha256 in kata). Encoding and
// decoding never allocate, throw or lock. The replay rule (the counter must grow) is
// the receiver's (hal/net/udp_control_receiver): it needs state this codec has not.
#include <cstddef>
#include <cstdint>
#include <span>

#include "engine/protocol/kiosk_command.hpp"

namespace kata {

inline constexpr std::size_t kControlDatagramBytes = 48;
inline constexpr std::uint8_t kControlDatagramVersion = 1;
inline constexpr std::size_t kControlMacOffset = 16;  // the tag covers bytes 0..15
inline constexpr std::size_t kControlMacBytes = 32;

// A keyed message authentication code with a 32-byte tag. An implementation holds its
// key; one instance is used by one thread at a time (it may keep a working context).
class ControlMac {
 public:
  virtual ~ControlMac() = default;
  // Writes the tag of `message`. False only when the implementation failed (then `tag`
  // is unspecified and must not be sent). Never allocates or throws.
  virtual bool compute(std::span<const std::uint8_t> message,
                       std::span<std::uint8_t, kControlMacBytes> tag) noexcept = 0;
  // True when `tag` is the tag of `message`; the comparison takes the same time
  // wherever the first differing byte is. Never allocates or throws.
  virtual bool verify(std::span<const std::uint8_t> message,
                      std::span<const std::uint8_t, kControlMacBytes> tag) noexcept = 0;
};

struct ControlDatagram {
  KioskCommand command = KioskCommand::kStartSession;
  std::uint64_t counter = 0;  // sender's CLOCK_REALTIME ns at signing; must grow (docs/control.md)

  friend bool operator==(const ControlDatagram&, const ControlDatagram&) = default;
};

// Writes the 48 bytes of `datagram`, tag included. False when the MAC failed (then
// `out` must not be sent).
bool encode_control_datagram(const ControlDatagram& datagram, ControlMac& mac,
                             std::span<std::uint8_t, kControlDatagramBytes> out) noexcept;

// What is wrong with a buffer that is not an authentic control datagram; checked in
// this order, so that nothing after kBadMac can be caused without the key.
enum class ControlDecodeError : std::uint8_t {
  kNone = 0,
  kShort,            // fewer than 48 bytes
  kLong,             // more than 48 bytes (a datagram carries exactly one command)
  kBadMagic,         // bytes 0..3 are not "KCTL"
  kBadVersion,       // byte 4 is not 1
  kBadMac,           // bytes 16..47 are not the tag of bytes 0..15 under the key (unsigned, forged, damaged)
  kReservedNotZero,  // authentic, but bytes 6..7 are not zero (a sender of another revision)
  kUnknownCommand,   // authentic, but byte 5 is no KioskCommand code
};
inline constexpr std::size_t kControlDecodeErrorKinds = 8;

// A short constant description ("bad magic (not KCTL)", ...), for logs.
const char* describe(ControlDecodeError error) noexcept;

// Decodes `bytes`, checking the tag with `mac`; `out` is written only when the result
// is kNone. The tag is computed only for a datagram of the right length, magic and
// version.
ControlDecodeError decode_control_datagram(std::span<const std::uint8_t> bytes, ControlMac& mac,
                                           ControlDatagram& out) noexcept;

}  // namespace kata
