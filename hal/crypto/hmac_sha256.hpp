#pragma once
// HMAC-SHA256 (RFC 2104, FIPS 180-4) by OpenSSL's libcrypto (EVP_MAC "HMAC" with digest
// SHA2-256): the ControlMac of the control datagram (engine/protocol/control_datagram).
//
// What a caller may rely on:
// - The constructor takes the key (any length >= 1; kata's keys are 32..64 bytes,
//   hal/crypto/control_key) and prepares OpenSSL's context once: it may allocate
//   and throws std::runtime_error when OpenSSL refuses. compute() and verify() then
//   reuse that context; they never throw or lock, but OpenSSL 3.0 allocates 2 small
//   blocks per message (HMAC_Init_ex/HMAC_Final copy their digest contexts; measured
//   by tests/platform/hmac_sha256_test): keep them off the frame path.
// - verify() compares with CRYPTO_memcmp: the time taken does not depend on where a
//   forged tag first differs.
// - One thread at a time per instance (the context is mutable state); instances are
//   independent.
#include <cstddef>
#include <cstdint>
#include <span>

#include <openssl/types.h>

#include "engine/protocol/control_datagram.hpp"

namespace kata {

inline constexpr std::size_t kHmacSha256Bytes = 32;
static_assert(kHmacSha256Bytes == kControlMacBytes);

class HmacSha256 final : public ControlMac {
 public:
  explicit HmacSha256(std::span<const std::uint8_t> key);
  ~HmacSha256() override;
  HmacSha256(const HmacSha256&) = delete;
  HmacSha256& operator=(const HmacSha256&) = delete;

  bool compute(std::span<const std::uint8_t> message, std::span<std::uint8_t, kHmacSha256Bytes> tag) noexcept override;
  bool verify(std::span<const std::uint8_t> message,
              std::span<const std::uint8_t, kHmacSha256Bytes> tag) noexcept override;

 private:
  EVP_MAC* mac_ = nullptr;
  EVP_MAC_CTX* context_ = nullptr;
};

}  // namespace kata
