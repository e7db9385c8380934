// The control datagram's layout and decoder, with the real HMAC-SHA256 (libcrypto): the
// test vector of docs/control.md, then every rejection in its order.
#include "engine/protocol/control_datagram.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "engine/protocol/little_endian.hpp"
#include "hal/crypto/hmac_sha256.hpp"
#include "tests/engine/protocol/counting_mac.hpp"

namespace kata {
namespace {

std::vector<std::uint8_t> vector_key() {
  std::vector<std::uint8_t> key(32);
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(i);
  return key;
}

// docs/control.md's example. Computed independently of kata with Python:
//   import hmac, hashlib, struct
//   fields = b"KCTL" + struct.pack("<BBHQ", 1, 1, 0, 1765584000123456789)
//   fields + hmac.new(bytes(range(32)), fields, hashlib.sha256).digest()
// and the tag checked with
//   openssl dgst -sha256 -mac HMAC -macopt hexkey:000102...1e1f fields.bin
constexpr std::array<std::uint8_t, kControlDatagramBytes> kVector = {
    0x4B, 0x43, 0x54, 0x4C, 0x01, 0x01, 0x00, 0x00, 0x15, 0xCD, 0x78, 0x2C, 0x4B, 0x9D, 0x80, 0x18,
    0xAC, 0xBF, 0xF7, 0xD8, 0xCC, 0xD4, 0xE5, 0x82, 0xD8, 0x3A, 0x04, 0x7B, 0xE3, 0x08, 0x24, 0x2B,
    0xCE, 0xD5, 0xDA, 0x45, 0x55, 0x14, 0xC5, 0xB1, 0x78, 0xD7, 0x4C, 0x90, 0x42, 0x11, 0xFC, 0x68};
constexpr std::uint64_t kVectorCounter = 1765584000123456789u;

using test::CountingMac;  // counts the tags checked: which rejections come before the MAC

using Bytes = std::array<std::uint8_t, kControlDatagramBytes>;

void reseal(Bytes& bytes, ControlMac& mac) {
  ASSERT_TRUE(mac.compute(std::span(bytes).first<kControlMacOffset>(),
                          std::span(bytes).subspan<kControlMacOffset, kControlMacBytes>()));
}

TEST(ControlDatagram, EncodesTheDocumentedTestVector) {
  HmacSha256 mac(vector_key());
  Bytes bytes{};
  ASSERT_TRUE(encode_control_datagram({KioskCommand::kStartSession, kVectorCounter}, mac, bytes));
  EXPECT_EQ(bytes, kVector);
}

TEST(ControlDatagram, DecodesTheDocumentedTestVector) {
  HmacSha256 mac(vector_key());
  ControlDatagram out{KioskCommand::kAttract, 0};
  ASSERT_EQ(decode_control_datagram(kVector, mac, out), ControlDecodeError::kNone);
  EXPECT_EQ(out.command, KioskCommand::kStartSession);
  EXPECT_EQ(out.counter, kVectorCounter);
}

TEST(ControlDatagram, RoundTripsEveryCommand) {
  HmacSha256 mac(vector_key());
  for (const KioskCommand command : {KioskCommand::kStartSession, KioskCommand::kAttract}) {
    for (const std::uint64_t counter : {std::uint64_t{0}, std::uint64_t{1}, kVectorCounter, ~std::uint64_t{0}}) {
      Bytes bytes{};
      ASSERT_TRUE(encode_control_datagram({command, counter}, mac, bytes));
      ControlDatagram out;
      ASSERT_EQ(decode_control_datagram(bytes, mac, out), ControlDecodeError::kNone);
      EXPECT_EQ(out, (ControlDatagram{command, counter}));
    }
  }
}

TEST(ControlDatagram, RefusesWrongLengthMagicAndVersionBeforeComputingTheMac) {
  HmacSha256 hmac(vector_key());
  CountingMac mac(hmac);
  const ControlDatagram untouched{KioskCommand::kAttract, 77};
  ControlDatagram out = untouched;
  std::vector<std::uint8_t> longer(kVector.begin(), kVector.end());
  longer.push_back(0);
  EXPECT_EQ(decode_control_datagram(std::span(kVector).first(47), mac, out), ControlDecodeError::kShort);
  EXPECT_EQ(decode_control_datagram(std::span(kVector).first(16), mac, out), ControlDecodeError::kShort)
      << "the fields without their tag: unsigned";
  EXPECT_EQ(decode_control_datagram({}, mac, out), ControlDecodeError::kShort);
  EXPECT_EQ(decode_control_datagram(longer, mac, out), ControlDecodeError::kLong);
  Bytes bytes = kVector;
  bytes[0] = 'X';
  EXPECT_EQ(decode_control_datagram(bytes, mac, out), ControlDecodeError::kBadMagic);
  bytes = kVector;
  std::copy_n("KATA", 4, bytes.begin());  // a pose packet's magic
  EXPECT_EQ(decode_control_datagram(bytes, mac, out), ControlDecodeError::kBadMagic);
  bytes = kVector;
  bytes[4] = 2;
  EXPECT_EQ(decode_control_datagram(bytes, mac, out), ControlDecodeError::kBadVersion);
  EXPECT_EQ(mac.verified, 0);
  EXPECT_EQ(out, untouched);
}

TEST(ControlDatagram, RefusesAnyChangeWithoutTheKey) {
  HmacSha256 mac(vector_key());
  const ControlDatagram untouched{KioskCommand::kAttract, 77};
  ControlDatagram out = untouched;
  // Every single-bit change past the version byte: fields or tag.
  for (std::size_t byte = 5; byte < kControlDatagramBytes; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      Bytes bytes = kVector;
      bytes[byte] ^= static_cast<std::uint8_t>(1u << bit);
      EXPECT_EQ(decode_control_datagram(bytes, mac, out), ControlDecodeError::kBadMac) << byte << ":" << bit;
    }
  }
  Bytes unsigned_bytes = kVector;
  std::fill(unsigned_bytes.begin() + kControlMacOffset, unsigned_bytes.end(), 0);
  EXPECT_EQ(decode_control_datagram(unsigned_bytes, mac, out), ControlDecodeError::kBadMac);
  std::vector<std::uint8_t> other_key = vector_key();
  other_key[31] ^= 1;
  HmacSha256 forger(other_key);
  Bytes forged{};
  ASSERT_TRUE(encode_control_datagram({KioskCommand::kStartSession, kVectorCounter + 1}, forger, forged));
  EXPECT_EQ(decode_control_datagram(forged, mac, out), ControlDecodeError::kBadMac);
  EXPECT_EQ(out, untouched);
}

TEST(ControlDatagram, RefusesAuthenticReservedBitsAndUnknownCommands) {
  HmacSha256 mac(vector_key());
  const ControlDatagram untouched{KioskCommand::kAttract, 77};
  ControlDatagram out = untouched;
  Bytes bytes = kVector;
  wire::put_u16(bytes.data() + 6, 0x0100);
  reseal(bytes, mac);
  EXPECT_EQ(decode_control_datagram(bytes, mac, out), ControlDecodeError::kReservedNotZero);
  for (const int code : {0, 3, 0x7F, 0xFF}) {
    bytes = kVector;
    bytes[5] = static_cast<std::uint8_t>(code);
    reseal(bytes, mac);
    EXPECT_EQ(decode_control_datagram(bytes, mac, out), ControlDecodeError::kUnknownCommand) << code;
  }
  EXPECT_EQ(out, untouched);
}

TEST(ControlDatagram, DescribesEveryResult) {
  for (std::size_t kind = 0; kind < kControlDecodeErrorKinds; ++kind) {
    EXPECT_STRNE(describe(static_cast<ControlDecodeError>(kind)), "unknown error") << kind;
  }
}

}  // namespace
}  // namespace kata
