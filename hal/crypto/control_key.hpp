#pragma once
// The control datagram's key (docs/control.md, "Key file"): a file of hex digits, 32 to
// 64 bytes of key (64 to 128 hex digits, either case), optionally followed by
// whitespace (a newline); nothing else. Make one with
//   (umask 077; openssl rand -hex 32 > /etc/kata/control.key)
// and give it to the service user (chown kata: ..., mode 0600 or 0400).
//
// load_control_key refuses, with a std::runtime_error whose message starts with the
// file's path and says what to do, a file that
//   - is missing or cannot be opened, or is not a regular file;
//   - is readable, writable or executable by group or others (any of mode 077, as ssh
//     refuses a private key): anyone who can read it can forge commands;
//   - is owned by someone other than the user kata runs as, or root (that owner could
//     change it);
//   - holds anything but hex digits and trailing whitespace, an odd number of digits,
//     fewer than 32 bytes of key or more than 64.
// The checks are made on the opened file (fstat), so the file cannot be swapped
// between the check and the read. Load time only; not for the frame path.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace kata {

inline constexpr std::size_t kControlKeyMinBytes = 32;
inline constexpr std::size_t kControlKeyMaxBytes = 64;  // SHA-256's block: a longer HMAC key is hashed first anyway

// The key's bytes; wiped (OPENSSL_cleanse) when destroyed.
class ControlKey {
 public:
  ControlKey() = default;
  ~ControlKey();
  ControlKey(const ControlKey& other) = default;
  ControlKey& operator=(const ControlKey& other) = default;

  std::span<const std::uint8_t> bytes() const noexcept { return {bytes_.data(), size_}; }

 private:
  friend ControlKey load_control_key(const std::string& path);
  std::array<std::uint8_t, kControlKeyMaxBytes> bytes_{};
  std::size_t size_ = 0;
};

ControlKey load_control_key(const std::string& path);

}  // namespace kata
