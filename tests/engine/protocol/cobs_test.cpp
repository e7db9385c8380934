#include "engine/protocol/cobs.hpp"

#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace kata {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes encode(const Bytes& in) {
  Bytes out(cobs_max_encoded_size(in.size()));
  out.resize(cobs_encode(in, out));
  return out;
}

Bytes run(std::uint8_t from, std::size_t count) {
  Bytes b(count);
  std::iota(b.begin(), b.end(), from);
  return b;
}

Bytes cat(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The examples of Cheshire & Baker's paper and of the usual references.
TEST(Cobs, EncodesTheReferenceExamples) {
  EXPECT_EQ(encode({}), (Bytes{0x01}));
  EXPECT_EQ(encode({0x00}), (Bytes{0x01, 0x01}));
  EXPECT_EQ(encode({0x00, 0x00}), (Bytes{0x01, 0x01, 0x01}));
  EXPECT_EQ(encode({0x00, 0x11, 0x00}), (Bytes{0x01, 0x02, 0x11, 0x01}));
  EXPECT_EQ(encode({0x11, 0x22, 0x00, 0x33}), (Bytes{0x03, 0x11, 0x22, 0x02, 0x33}));
  EXPECT_EQ(encode({0x11, 0x22, 0x33, 0x44}), (Bytes{0x05, 0x11, 0x22, 0x33, 0x44}));
  EXPECT_EQ(encode({0x11, 0x00, 0x00, 0x00}), (Bytes{0x02, 0x11, 0x01, 0x01, 0x01}));
  // 254 non-zero bytes: one full block, no empty block after it.
  EXPECT_EQ(encode(run(0x01, 254)), cat({0xFF}, run(0x01, 254)));
  // 0x00 then 254 non-zero bytes.
  EXPECT_EQ(encode(cat({0x00}, run(0x01, 254))), cat({0x01, 0xFF}, run(0x01, 254)));
  // 255 non-zero bytes 01..FF: a full block, then a block of one.
  EXPECT_EQ(encode(run(0x01, 255)), cat(cat({0xFF}, run(0x01, 254)), {0x02, 0xFF}));
  // 0x02..0xFF, 0x00, 0x01: the zero closes the full block's successor.
  EXPECT_EQ(encode(cat(cat(run(0x02, 254), {0x00}), {0x01})),
            cat(cat(cat({0xFF}, run(0x02, 254)), {0x01}), {0x02, 0x01}));
}

TEST(Cobs, RoundTripsRandomBuffersOfEverySize) {
  std::mt19937 rng(5);
  for (std::size_t size = 0; size <= 800; ++size) {
    Bytes in(size);
    // Dense zeros in some buffers, none in others, to hit every block shape.
    const unsigned zero_one_in = 1 + size % 7 * 40;
    for (auto& b : in) b = (rng() % zero_one_in == 0) ? 0 : static_cast<std::uint8_t>(1 + rng() % 255);
    const Bytes encoded = encode(in);
    ASSERT_FALSE(encoded.empty());
    ASSERT_LE(encoded.size(), cobs_max_encoded_size(size));
    for (auto b : encoded) ASSERT_NE(b, 0) << "an encoding never contains the delimiter";
    Bytes decoded(size);
    const CobsDecodeResult r = cobs_decode(encoded, decoded);
    ASSERT_EQ(r.error, CobsDecodeError::kNone) << size;
    decoded.resize(r.size);
    ASSERT_EQ(decoded, in) << size;
  }
}

TEST(Cobs, DecodesInPlace) {
  const Bytes in = {0x00, 0x11, 0x00, 0x22, 0x33, 0x00};
  Bytes buffer = encode(in);
  const CobsDecodeResult r = cobs_decode(buffer, buffer);
  ASSERT_EQ(r.error, CobsDecodeError::kNone);
  buffer.resize(r.size);
  EXPECT_EQ(buffer, in);
}

TEST(Cobs, EncodeRefusesASmallBuffer) {
  const Bytes in(10, 0x11);
  Bytes out(10);
  EXPECT_EQ(cobs_encode(in, out), 0u);
}

TEST(Cobs, DecodeRejectsMalformedInput) {
  Bytes out(16);
  EXPECT_EQ(cobs_decode({}, out).error, CobsDecodeError::kEmpty);
  EXPECT_EQ(cobs_decode(Bytes{0x03, 0x11, 0x00}, out).error, CobsDecodeError::kZeroByte);
  EXPECT_EQ(cobs_decode(Bytes{0x00}, out).error, CobsDecodeError::kZeroByte);
  EXPECT_EQ(cobs_decode(Bytes{0x05, 0x11, 0x22}, out).error, CobsDecodeError::kTruncated);
  Bytes tiny(2);
  EXPECT_EQ(cobs_decode(Bytes{0x05, 0x11, 0x22, 0x33, 0x44}, tiny).error, CobsDecodeError::kOutputTooSmall);
}

// Bytes of the stream for these frames: each encoded and ended by 0x00.
Bytes stream_of(const std::vector<Bytes>& frames) {
  Bytes stream;
  for (const auto& f : frames) {
    stream = cat(stream, encode(f));
    stream.push_back(0x00);
  }
  return stream;
}

std::vector<Bytes> read_all(CobsFrameReader& reader, const Bytes& stream, std::size_t chunk) {
  std::vector<Bytes> frames;
  for (std::size_t at = 0; at < stream.size(); at += chunk) {
    const std::size_t n = std::min(chunk, stream.size() - at);
    reader.feed(std::span(stream).subspan(at, n),
                [&](std::span<const std::uint8_t> f) { frames.emplace_back(f.begin(), f.end()); });
  }
  return frames;
}

TEST(CobsFrameReader, ReadsFramesSplitAtAnyPoint) {
  const std::vector<Bytes> frames = {{0x00}, {0x11, 0x00, 0x0D, 0x03, 0x0A}, run(0x00, 256), {0x7E}};
  const Bytes stream = stream_of(frames);
  for (std::size_t chunk : {1u, 2u, 3u, 7u, 64u, 1000u}) {
    CobsFrameReader reader;
    EXPECT_EQ(read_all(reader, stream, chunk), frames) << "chunk " << chunk;
    EXPECT_EQ(reader.counters().frames, frames.size());
    EXPECT_EQ(reader.counters().malformed, 0u);
    EXPECT_EQ(reader.counters().bytes, stream.size());
  }
}

TEST(CobsFrameReader, ResynchronisesAfterGarbageAndTornFrames) {
  const Bytes a = {0x01, 0x02, 0x00, 0x03};
  const Bytes b = {0x00, 0x00, 0x00};
  Bytes stream = {0x05, 0x11, 0x22};  // the tail of a frame whose start we missed
  stream.push_back(0x00);
  stream = cat(stream, stream_of({a}));
  Bytes torn = encode(a);
  torn.resize(2);  // a frame cut short by a write error...
  stream = cat(stream, torn);
  stream = cat(stream, {0x00, 0x00});  // ...then the sender's resync delimiter and an empty run
  stream = cat(stream, stream_of({b, a}));
  CobsFrameReader reader;
  const auto frames = read_all(reader, stream, 5);
  EXPECT_EQ(frames, (std::vector<Bytes>{a, b, a}));
  EXPECT_EQ(reader.counters().malformed, 2u) << "the leading garbage run and the torn frame";
}

TEST(CobsFrameReader, DropsOversizedRunsWholeAndRecovers) {
  Bytes stream(CobsFrameReader::kMaxEncodedBytes * 3, 0x42);  // no delimiter for 3 KiB
  stream.push_back(0x00);
  const Bytes good = {0x10, 0x00, 0x20};
  stream = cat(stream, stream_of({good}));
  CobsFrameReader reader;
  const auto frames = read_all(reader, stream, 100);
  EXPECT_EQ(frames, std::vector<Bytes>{good});
  EXPECT_EQ(reader.counters().oversized, 1u);
  EXPECT_EQ(reader.counters().malformed, 0u);
}

TEST(CobsFrameReader, AcceptsARunOfExactlyTheCapacity) {
  const Bytes big(CobsFrameReader::kMaxEncodedBytes - 5, 0x33);
  const Bytes stream = stream_of({big});
  ASSERT_EQ(stream.size(), CobsFrameReader::kMaxEncodedBytes + 1);
  CobsFrameReader reader;
  EXPECT_EQ(read_all(reader, stream, 1), std::vector<Bytes>{big});
}

}  // namespace
}  // namespace kata
