// HMAC-SHA256 by libcrypto: the RFC 4231 test vectors, the verify, and the allocations
// per message once constructed (OpenSSL's allocator is replaced by a counting one
// before any OpenSSL call of this process).
#include "hal/crypto/hmac_sha256.hpp"

#include <openssl/crypto.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace kata {
namespace {

std::atomic<std::uint64_t> g_openssl_allocations{0};

void* counting_malloc(std::size_t size, const char*, int) {
  g_openssl_allocations.fetch_add(1);
  return std::malloc(size);
}
void* counting_realloc(void* p, std::size_t size, const char*, int) {
  g_openssl_allocations.fetch_add(1);
  return std::realloc(p, size);
}
void counting_free(void* p, const char*, int) { std::free(p); }

// Runs before main, hence before any OpenSSL allocation (CRYPTO_set_mem_functions
// refuses once one happened).
const bool g_counting_installed = CRYPTO_set_mem_functions(counting_malloc, counting_realloc, counting_free) == 1;

std::vector<std::uint8_t> from_hex(const std::string& hex) {
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
    bytes.push_back(static_cast<std::uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
  return bytes;
}

std::vector<std::uint8_t> bytes_of(const std::string& text) { return {text.begin(), text.end()}; }

std::string tag_hex(HmacSha256& mac, const std::vector<std::uint8_t>& message) {
  std::array<std::uint8_t, kHmacSha256Bytes> tag{};
  EXPECT_TRUE(mac.compute(message, tag));
  std::string hex;
  char two[3];
  for (const std::uint8_t b : tag) {
    std::snprintf(two, sizeof two, "%02x", b);
    hex += two;
  }
  return hex;
}

// RFC 4231, section 4: test cases 1, 2, 3, 4 and 6 (case 5 truncates the tag; case 6 has
// a 131-byte key, longer than the block, which HMAC hashes first).
TEST(HmacSha256, MatchesRfc4231TestVectors) {
  {
    HmacSha256 mac(std::vector<std::uint8_t>(20, 0x0b));
    EXPECT_EQ(tag_hex(mac, bytes_of("Hi There")), "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  }
  {
    HmacSha256 mac(bytes_of("Jefe"));
    EXPECT_EQ(tag_hex(mac, bytes_of("what do ya want for nothing?")),
              "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  }
  {
    HmacSha256 mac(std::vector<std::uint8_t>(20, 0xaa));
    EXPECT_EQ(tag_hex(mac, std::vector<std::uint8_t>(50, 0xdd)),
              "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe");
  }
  {
    HmacSha256 mac(from_hex("0102030405060708090a0b0c0d0e0f10111213141516171819"));
    EXPECT_EQ(tag_hex(mac, std::vector<std::uint8_t>(50, 0xcd)),
              "82558a389a443c0ea4cc819899f2083a85f0faa3e578f8077a2e3ff46729665b");
  }
  {
    HmacSha256 mac(std::vector<std::uint8_t>(131, 0xaa));
    EXPECT_EQ(tag_hex(mac, bytes_of("Test Using Larger Than Block-Size Key - Hash Key First")),
              "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
  }
}

TEST(HmacSha256, ReusesItsKeyForEveryMessage) {
  HmacSha256 mac(bytes_of("Jefe"));
  const std::string first = tag_hex(mac, bytes_of("what do ya want for nothing?"));
  tag_hex(mac, bytes_of("something else"));
  EXPECT_EQ(tag_hex(mac, bytes_of("what do ya want for nothing?")), first);
}

TEST(HmacSha256, VerifyAcceptsOnlyTheExactTag) {
  HmacSha256 mac(std::vector<std::uint8_t>(32, 0x42));
  const std::vector<std::uint8_t> message = bytes_of("KCTL control");
  std::array<std::uint8_t, kHmacSha256Bytes> tag{};
  ASSERT_TRUE(mac.compute(message, tag));
  EXPECT_TRUE(mac.verify(message, tag));
  for (std::size_t byte = 0; byte < tag.size(); ++byte) {
    for (int bit = 0; bit < 8; bit += 7) {
      auto wrong = tag;
      wrong[byte] ^= static_cast<std::uint8_t>(1u << bit);
      EXPECT_FALSE(mac.verify(message, wrong)) << "byte " << byte << " bit " << bit;
    }
  }
  HmacSha256 other(std::vector<std::uint8_t>(32, 0x43));
  EXPECT_FALSE(other.verify(message, tag));
  EXPECT_THROW(HmacSha256(std::vector<std::uint8_t>{}), std::invalid_argument);
}

TEST(HmacSha256, AllocatesAtMostTwoSmallBlocksPerMessage) {
  ASSERT_TRUE(g_counting_installed) << "OpenSSL allocated before the counting allocator was installed";
  HmacSha256 mac(std::vector<std::uint8_t>(32, 0x5a));
  EXPECT_GT(g_openssl_allocations.load(), 0u)
      << "the counter sees OpenSSL's allocations (a figure below means something)";
  std::array<std::uint8_t, 16> message{};
  std::array<std::uint8_t, kHmacSha256Bytes> tag{};
  constexpr std::uint64_t kMessages = 1000;
  const std::uint64_t before = g_openssl_allocations.load();
  for (std::uint64_t i = 0; i < kMessages; ++i) {
    message[0] = static_cast<std::uint8_t>(i);
    if (!mac.compute(message, tag)) ADD_FAILURE();
  }
  const std::uint64_t per_message = (g_openssl_allocations.load() - before) / kMessages;
  // Shortfall, measured: OpenSSL 3.0 (3.0.22 here) makes 2 allocations per HMAC even on
  // a context whose key is set once, because HMAC_Init_ex and HMAC_Final copy their
  // prepared inner/outer digest contexts (EVP_MD_CTX_copy_ex -> the provider's dupctx)
  // and there is no allocation-free HMAC in its API. The goal was 0; HMAC is not
  // hand-written here, so the figure is pinned (at most 2) and the receiver keeps HMAC
  // off the frame path and away from unknown peers (docs/control.md).
  EXPECT_LE(per_message, 2u);
  const std::uint64_t verify_before = g_openssl_allocations.load();
  for (std::uint64_t i = 0; i < kMessages; ++i) {
    if (!mac.verify(message, tag)) ADD_FAILURE();
  }
  EXPECT_LE((g_openssl_allocations.load() - verify_before) / kMessages, 2u);
}

}  // namespace
}  // namespace kata
