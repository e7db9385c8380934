#include "hal/crypto/hmac_sha256.hpp"

#include <openssl/core_names.h>
#include <openssl/crypto.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/params.h>

#include <array>
#include <stdexcept>
#include <string>

namespace kata {
namespace {

std::string openssl_error(const char* what) {
  char text[256] = "no detail";
  if (const unsigned long code = ERR_get_error(); code != 0) ERR_error_string_n(code, text, sizeof text);
  ERR_clear_error();
  return std::string("HMAC-SHA256: ") + what + " failed (OpenSSL: " + text + ")";
}

}  // namespace

HmacSha256::HmacSha256(std::span<const std::uint8_t> key) {
  if (key.empty()) throw std::invalid_argument("HMAC-SHA256: empty key");
  mac_ = EVP_MAC_fetch(nullptr, OSSL_MAC_NAME_HMAC, nullptr);
  if (mac_ == nullptr) throw std::runtime_error(openssl_error("EVP_MAC_fetch(HMAC)"));
  context_ = EVP_MAC_CTX_new(mac_);
  if (context_ == nullptr) {
    EVP_MAC_free(mac_);
    throw std::runtime_error(openssl_error("EVP_MAC_CTX_new"));
  }
  char digest[] = OSSL_DIGEST_NAME_SHA2_256;
  const OSSL_PARAM parameters[] = {OSSL_PARAM_construct_utf8_string(OSSL_MAC_PARAM_DIGEST, digest, 0),
                                   OSSL_PARAM_construct_end()};
  // The key is set here once; every compute() re-initialises with a null key, which
  // OpenSSL documents as "use the key set before", so no call after this one copies it.
  if (EVP_MAC_init(context_, key.data(), key.size(), parameters) != 1) {
    const std::string message = openssl_error("EVP_MAC_init");
    EVP_MAC_CTX_free(context_);
    EVP_MAC_free(mac_);
    throw std::runtime_error(message);
  }
}

HmacSha256::~HmacSha256() {
  EVP_MAC_CTX_free(context_);  // clears the key material it holds
  EVP_MAC_free(mac_);
}

bool HmacSha256::compute(std::span<const std::uint8_t> message,
                         std::span<std::uint8_t, kHmacSha256Bytes> tag) noexcept {
  std::size_t written = 0;
  const bool ok = EVP_MAC_init(context_, nullptr, 0, nullptr) == 1 &&
                  EVP_MAC_update(context_, message.data(), message.size()) == 1 &&
                  EVP_MAC_final(context_, tag.data(), &written, tag.size()) == 1 && written == tag.size();
  if (!ok) ERR_clear_error();
  return ok;
}

bool HmacSha256::verify(std::span<const std::uint8_t> message,
                        std::span<const std::uint8_t, kHmacSha256Bytes> tag) noexcept {
  std::array<std::uint8_t, kHmacSha256Bytes> expected{};
  const bool ok = compute(message, expected) && CRYPTO_memcmp(expected.data(), tag.data(), tag.size()) == 0;
  OPENSSL_cleanse(expected.data(), expected.size());
  return ok;
}

}  // namespace kata
