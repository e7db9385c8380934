#pragma once
// Consistent Overhead Byte Stuffing (Cheshire & Baker, 1999): re-codes a packet so that
// it contains no 0x00 byte, which then delimits packets on a byte stream (the serial
// link: docs/protocol.md). Overhead: 1 byte per started 254 bytes of input. Encoding and
// decoding write into caller buffers and never allocate or throw.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace kata {

inline constexpr std::uint8_t kCobsDelimiter = 0x00;

// The largest encoding of `size` bytes (without the delimiter).
constexpr std::size_t cobs_max_encoded_size(std::size_t size) { return size + size / 254 + 1; }

// Encodes `in` into `out` (no delimiter appended) and returns the encoded size, or 0
// when `out` is smaller than cobs_max_encoded_size(in.size()) (an encoding is never empty).
std::size_t cobs_encode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) noexcept;

enum class CobsDecodeError : std::uint8_t {
  kNone = 0,
  kEmpty,           // no bytes: not an encoding
  kZeroByte,        // a 0x00 inside the encoding
  kTruncated,       // a code byte announces more bytes than follow
  kOutputTooSmall,  // `out` cannot hold the decoded bytes
};

struct CobsDecodeResult {
  CobsDecodeError error = CobsDecodeError::kNone;
  std::size_t size = 0;  // decoded bytes in `out` when error is kNone
};

// Decodes one encoding (without its delimiter) into `out`. `in` and `out` may be the
// same buffer (decoding never writes ahead of where it reads).
CobsDecodeResult cobs_decode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) noexcept;

// Counters of a CobsFrameReader; monotonically increasing.
struct CobsReaderCounters {
  std::uint64_t frames = 0;     // frames decoded
  std::uint64_t malformed = 0;  // delimited runs that are not valid COBS (garbage, torn frames)
  std::uint64_t oversized = 0;  // runs longer than the reader's capacity, dropped whole
  std::uint64_t bytes = 0;      // bytes fed
};

// Cuts a byte stream (a serial link) into frames at 0x00 and decodes each. After garbage
// or a torn frame it resynchronises at the next 0x00: only the run containing the bad
// bytes is lost. A run longer than kMaxEncodedBytes is dropped up to its delimiter.
// Empty runs (two delimiters in a row, a leading delimiter) are ignored, not counted.
// Fixed capacity; one thread.
class CobsFrameReader {
 public:
  // Large enough for any frame kata sends (a 48-byte pose packet encodes to 49 bytes).
  static constexpr std::size_t kMaxEncodedBytes = 1024;

  enum class Event : std::uint8_t { kNone, kFrame, kMalformed, kOversized };

  // Takes one byte. kFrame: frame() holds the decoded frame until the next push.
  Event push(std::uint8_t byte) noexcept;

  // Feeds bytes, calling on_frame(std::span<const std::uint8_t>) for each decoded frame.
  template <class OnFrame>
  void feed(std::span<const std::uint8_t> bytes, OnFrame&& on_frame) {
    for (const std::uint8_t byte : bytes) {
      if (push(byte) == Event::kFrame) on_frame(frame());
    }
  }

  std::span<const std::uint8_t> frame() const noexcept { return {decoded_.data(), decoded_size_}; }
  // Forgets a partial run (after the link was reopened, say).
  void reset() noexcept;
  const CobsReaderCounters& counters() const noexcept { return counters_; }

 private:
  std::array<std::uint8_t, kMaxEncodedBytes> encoded_{};
  std::array<std::uint8_t, kMaxEncodedBytes> decoded_{};
  std::size_t encoded_size_ = 0;
  std::size_t decoded_size_ = 0;
  bool overflowed_ = false;
  CobsReaderCounters counters_;
};

}  // namespace kata
