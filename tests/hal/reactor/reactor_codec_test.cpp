// The ReActor packet format (docs/reactor.md): round trip, garbage, truncation,
// checksum, sequence gaps, bounded buffer, and no allocation while decoding.
#include "hal/reactor/reactor_codec.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>

#include "hal/reactor/usb_transport.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata::reactor {
namespace {

using Bytes = std::vector<std::uint8_t>;

Frame make_frame(std::uint32_t index, std::size_t markers = kReactorMarkers) {
  Frame f;
  f.marker_count = static_cast<std::uint16_t>(markers);
  for (std::size_t i = 0; i < markers; ++i) {
    const float t = static_cast<float>(index) * 0.033f;
    f.set_marker(i, Vec3f(100.0f * static_cast<float>(i) + std::sin(t), -250.5f + t, 1000.25f + 3.0f * t));
  }
  // A different marker occluded in every frame.
  f.set_marker(index % markers, Vec3f(std::numeric_limits<float>::quiet_NaN(), 0, 0));
  return f;
}

void expect_same_markers(const Frame& expected, const Frame& actual) {
  ASSERT_EQ(expected.marker_count, actual.marker_count);
  for (std::size_t i = 0; i < expected.marker_count; ++i) {
    ASSERT_EQ(expected.valid[i], actual.valid[i]) << "marker " << i;
    if (!expected.valid[i]) continue;
    for (int a = 0; a < 3; ++a) {
      ASSERT_EQ(std::bit_cast<std::uint32_t>(expected.position_mm[i][a]),
                std::bit_cast<std::uint32_t>(actual.position_mm[i][a]))
          << "marker " << i << " axis " << a;
    }
  }
}

std::vector<DecodedPacket> decode_all(ReactorDecoder& decoder, const Bytes& bytes, std::size_t chunk) {
  std::vector<DecodedPacket> out;
  DecodedPacket packet;
  // After a drain the decoder always has room for this much (see push()).
  chunk = std::min(chunk, decoder.capacity() - kMaxPacketBytes);
  for (std::size_t at = 0; at < bytes.size(); at += chunk) {
    const std::size_t n = std::min(chunk, bytes.size() - at);
    EXPECT_EQ(decoder.push(bytes.data() + at, n), n);
    while (decoder.next(packet)) out.push_back(packet);
  }
  return out;
}

void append(Bytes& to, const Bytes& what) { to.insert(to.end(), what.begin(), what.end()); }

TEST(ReactorCodec, LayoutIsThirtyDistinctLabels) {
  const MarkerLayout layout = reactor_layout();
  ASSERT_EQ(layout.count(), kReactorMarkers);
  for (std::size_t i = 0; i < layout.count(); ++i) EXPECT_EQ(layout.index_of(layout.labels[i]), static_cast<int>(i));
  EXPECT_EQ(kReactorPacketBytes, 380u);
}

TEST(ReactorCodec, RoundTripIsBitExactInAnyChunking) {
  Bytes stream;
  std::vector<Frame> frames;
  for (std::uint32_t i = 0; i < 50; ++i) {
    frames.push_back(make_frame(i));
    append(stream, encode_packet(frames.back(), 1000 + i, 33333 * i));
  }
  ASSERT_EQ(stream.size(), 50 * kReactorPacketBytes);
  for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{380}, std::size_t{512}, stream.size()}) {
    ReactorDecoder decoder;
    const auto packets = decode_all(decoder, stream, std::min(chunk, decoder.capacity() / 2));
    ASSERT_EQ(packets.size(), frames.size()) << "chunk " << chunk;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      expect_same_markers(frames[i], packets[i].frame);
      EXPECT_EQ(packets[i].device_sequence, 1000 + i);
      EXPECT_EQ(packets[i].frame.sequence, 1000 + i);
      EXPECT_EQ(packets[i].device_time_us, 33333 * i);
    }
    EXPECT_EQ(decoder.counters().packets, 50u);
    EXPECT_EQ(decoder.counters().skipped_bytes, 0u);
    EXPECT_EQ(decoder.counters().rejected(), 0u);
    EXPECT_EQ(decoder.counters().sequence_gaps, 0u);
    EXPECT_EQ(decoder.buffered(), 0u);
  }
}

TEST(ReactorCodec, ImplausibleCoordinatesArriveAsOccluded) {
  Frame f = make_frame(0, 4);
  f.position_mm[1] = Vec3f(std::numeric_limits<float>::infinity(), 0, 0);
  f.position_mm[2] = Vec3f(0, 2.0e6f, 0);  // 2 km: not in a capture volume
  f.valid.set(1);
  f.valid.set(2);
  ReactorDecoder decoder;
  const auto packets = decode_all(decoder, encode_packet(f, 1, 0), 1000);
  ASSERT_EQ(packets.size(), 1u);
  EXPECT_TRUE(packets[0].frame.valid[3]);
  EXPECT_FALSE(packets[0].frame.valid[0]);  // NaN in make_frame
  EXPECT_FALSE(packets[0].frame.valid[1]);
  EXPECT_FALSE(packets[0].frame.valid[2]);
}

TEST(ReactorCodec, EncoderRefusesWhatTheFormatCannotCarry) {
  Frame f = make_frame(0);
  std::uint8_t small[100];
  EXPECT_EQ(encode_packet(f, 0, 0, small, sizeof small), 0u);
  EXPECT_EQ(encode_packet(f, 0, 0, nullptr, 1000), 0u);
  f.marker_count = kMaxMarkers + 1;
  std::uint8_t big[2 * kMaxPacketBytes];
  EXPECT_EQ(encode_packet(f, 0, 0, big, sizeof big), 0u);
}

TEST(ReactorCodec, GarbageBetweenPacketsCostsNothingAndIsCounted) {
  Bytes stream;
  std::mt19937 rng(5);
  std::size_t garbage = 0;
  for (std::uint32_t i = 0; i < 20; ++i) {
    append(stream, encode_packet(make_frame(i), i, 0));
    // No 'R' in this garbage, so no false sync word: every byte is skipped exactly once.
    const std::size_t n = rng() % 700;
    for (std::size_t k = 0; k < n; ++k) {
      std::uint8_t b = static_cast<std::uint8_t>(rng());
      if (b == 'R') b = 0;
      stream.push_back(b);
    }
    garbage += n;
  }
  ReactorDecoder decoder;
  const auto packets = decode_all(decoder, stream, 97);
  ASSERT_EQ(packets.size(), 20u);
  for (std::uint32_t i = 0; i < 20; ++i) expect_same_markers(make_frame(i), packets[i].frame);
  EXPECT_EQ(decoder.counters().skipped_bytes + decoder.buffered(), garbage);
  EXPECT_EQ(decoder.counters().rejected(), 0u);
}

TEST(ReactorCodec, OneMegabyteOfRandomBytesInsideAPacketCostsThatPacketOnly) {
  std::mt19937 rng(11);
  Bytes garbage(1 << 20);
  for (auto& b : garbage) b = static_cast<std::uint8_t>(rng());
  Bytes stream;
  for (std::uint32_t i = 0; i < 10; ++i) append(stream, encode_packet(make_frame(i), i, 0));
  Bytes cut = encode_packet(make_frame(10), 10, 0);
  stream.insert(stream.end(), cut.begin(), cut.begin() + 150);
  append(stream, garbage);
  stream.insert(stream.end(), cut.begin() + 150, cut.end());
  for (std::uint32_t i = 11; i < 20; ++i) append(stream, encode_packet(make_frame(i), i, 0));

  ReactorDecoder decoder;
  const auto packets = decode_all(decoder, stream, 16384);
  ASSERT_EQ(packets.size(), 19u);
  for (std::size_t k = 0; k < packets.size(); ++k) {
    const std::uint32_t i = packets[k].device_sequence;
    EXPECT_NE(i, 10u);
    expect_same_markers(make_frame(i), packets[k].frame);
  }
  EXPECT_EQ(decoder.counters().sequence_gaps, 1u);
  EXPECT_EQ(decoder.counters().missing_packets, 1u);
  EXPECT_GT(decoder.counters().skipped_bytes, garbage.size() - 1000);
}

TEST(ReactorCodec, TruncatedPacketIsLostAndTheNextOneDecodes) {
  Bytes stream = encode_packet(make_frame(0), 0, 0);
  Bytes second = encode_packet(make_frame(1), 1, 0);
  stream.insert(stream.end(), second.begin(), second.begin() + 200);  // cut short
  append(stream, encode_packet(make_frame(2), 2, 0));
  ReactorDecoder decoder;
  const auto packets = decode_all(decoder, stream, 64);
  ASSERT_EQ(packets.size(), 2u);
  EXPECT_EQ(packets[0].device_sequence, 0u);
  EXPECT_EQ(packets[1].device_sequence, 2u);
  expect_same_markers(make_frame(2), packets[1].frame);
  EXPECT_EQ(decoder.counters().bad_crc, 1u);
  EXPECT_EQ(decoder.counters().missing_packets, 1u);
}

TEST(ReactorCodec, TruncatedStreamWaitsForTheRest) {
  const Bytes packet = encode_packet(make_frame(0), 0, 0);
  ReactorDecoder decoder;
  DecodedPacket out;
  decoder.push(packet.data(), packet.size() - 1);
  EXPECT_FALSE(decoder.next(out));
  EXPECT_EQ(decoder.buffered(), packet.size() - 1);
  decoder.push(packet.data() + packet.size() - 1, 1);
  EXPECT_TRUE(decoder.next(out));
}

TEST(ReactorCodec, EveryCorruptedByteIsCaughtByTheChecksum) {
  const Bytes good = encode_packet(make_frame(3), 3, 99);
  for (std::size_t at = 0; at < good.size(); ++at) {
    Bytes stream = good;
    stream[at] ^= 0x10;
    append(stream, encode_packet(make_frame(4), 4, 0));
    ReactorDecoder decoder;
    const auto packets = decode_all(decoder, stream, 512);
    ASSERT_EQ(packets.size(), 1u) << "byte " << at;
    EXPECT_EQ(packets[0].device_sequence, 4u);
    EXPECT_EQ(decoder.counters().rejected() + (at < 4 ? 1u : 0u), 1u) << "byte " << at;
  }
}

TEST(ReactorCodec, ImpossibleHeadersAreRejected) {
  struct Case {
    std::size_t offset;
    std::uint8_t value;
  };
  for (const Case c : {Case{6, 2},                       // version
                       Case{7, 65},                      // more markers than a frame holds
                       Case{4, 0x7b}, Case{5, 0x10}}) {  // length
    Bytes stream = encode_packet(make_frame(0), 0, 0);
    stream[c.offset] = c.value;
    append(stream, encode_packet(make_frame(1), 1, 0));
    ReactorDecoder decoder;
    const auto packets = decode_all(decoder, stream, 512);
    ASSERT_EQ(packets.size(), 1u);
    EXPECT_EQ(packets[0].device_sequence, 1u);
    EXPECT_EQ(decoder.counters().bad_header, 1u) << "offset " << c.offset;
  }
}

TEST(ReactorCodec, SequenceGapsWrapAndRestarts) {
  Bytes stream;
  for (std::uint32_t s : {5u, 6u, 9u, 10u, 0xfffffffeu, 0xffffffffu, 0u, 1u, 1u, 0u}) {
    append(stream, encode_packet(make_frame(s % 7), s, 0));
  }
  ReactorDecoder decoder;
  const auto packets = decode_all(decoder, stream, 512);
  ASSERT_EQ(packets.size(), 10u);
  // 6 -> 9 misses two; 10 -> 0xfffffffe is a backwards jump of the 32-bit count
  // (more than 2^31 ahead); 1 -> 1 a repeat; 1 -> 0 backwards.
  EXPECT_EQ(decoder.counters().sequence_gaps, 4u);
  EXPECT_EQ(decoder.counters().missing_packets, 2u);
  const std::vector<std::uint64_t> expected = {5, 6, 9, 10, 11, 12, 13, 14, 15, 16};
  for (std::size_t i = 0; i < packets.size(); ++i) EXPECT_EQ(packets[i].frame.sequence, expected[i]) << i;

  decoder.reset();  // a reconnect: the device starts counting again, not a gap
  append(stream, encode_packet(make_frame(0), 0, 0));
  const Bytes restart = encode_packet(make_frame(0), 0, 0);
  decoder.push(restart.data(), restart.size());
  DecodedPacket out;
  ASSERT_TRUE(decoder.next(out));
  EXPECT_EQ(out.frame.sequence, 17u);
  EXPECT_EQ(decoder.counters().sequence_gaps, 4u);
}

TEST(ReactorCodec, BufferIsBoundedAndOverflowIsCounted) {
  ReactorDecoder decoder(2 * kMaxPacketBytes);
  EXPECT_EQ(decoder.capacity(), 2 * kMaxPacketBytes);
  Bytes half(kMaxPacketBytes, 'R');
  EXPECT_EQ(decoder.push(half.data(), half.size()), half.size());
  EXPECT_EQ(decoder.push(half.data(), half.size()), half.size());
  EXPECT_EQ(decoder.push(half.data(), 10), 0u);
  EXPECT_EQ(decoder.counters().overflow_bytes, 10u);
  EXPECT_EQ(decoder.capacity(), 2 * kMaxPacketBytes);
  DecodedPacket out;
  EXPECT_FALSE(decoder.next(out));  // all 'R': no sync word, all but 3 bytes skipped
  EXPECT_EQ(decoder.buffered(), 3u);
}

TEST(ReactorCodec, TheCounterSeesADeliberateNewAndMalloc) { test::expect_deliberate_allocations_counted(); }

TEST(ReactorCodec, DecodingAllocatesNothingAfterConstruction) {
  Bytes stream;
  for (std::uint32_t i = 0; i < 300; ++i) append(stream, encode_packet(make_frame(i), i, 0));
  std::mt19937 rng(3);
  for (std::size_t k = 0; k < 5000; ++k) stream.insert(stream.begin() + 1000, static_cast<std::uint8_t>(rng()));
  ReactorDecoder decoder;
  DecodedPacket out;
  std::size_t decoded = 0;
  std::uint64_t allocations = 0;
  {
    const AllocationCountScope counting;
    for (std::size_t at = 0; at < stream.size(); at += 512) {
      decoder.push(stream.data() + at, std::min<std::size_t>(512, stream.size() - at));
      while (decoder.next(out)) ++decoded;
    }
    allocations = counting.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(decoded, 298u);
}

TEST(UsbDeviceIdText, ParsesAndRefusesWithTheReason) {
  EXPECT_EQ(parse_usb_device_id("1209:0001").vendor, 0x1209);
  EXPECT_EQ(parse_usb_device_id("0x04B4:0x1005").product, 0x1005);
  EXPECT_EQ(to_string(UsbDeviceId{0x1209, 0x1}), "1209:0001");
  for (const char* bad : {"", "1209", "1209:", ":0001", "12345:0001", "12g9:0001", "1209:0001:2"}) {
    EXPECT_THROW(parse_usb_device_id(bad), std::invalid_argument) << bad;
  }
  try {
    parse_usb_device_id("12g9:0001");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'12g9'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace kata::reactor
