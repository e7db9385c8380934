#include "engine/protocol/cobs.hpp"

namespace kata {

std::size_t cobs_encode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) noexcept {
  if (out.size() < cobs_max_encoded_size(in.size())) return 0;
  // Each block is a code byte c followed by c - 1 non-zero bytes; c < 0xFF means a zero
  // followed the block in the input (except after the last block).
  std::size_t code_at = 0;
  std::size_t write = 1;
  std::uint8_t code = 1;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const std::uint8_t byte = in[i];
    if (byte != 0) {
      out[write++] = byte;
      ++code;
    }
    if (byte == 0 || code == 0xFF) {
      out[code_at] = code;
      code = 1;
      code_at = write;
      // A full block that ends the input needs no empty block after it.
      if (byte != 0 && i + 1 == in.size()) return write;
      ++write;
    }
  }
  out[code_at] = code;
  return write;
}

CobsDecodeResult cobs_decode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) noexcept {
  if (in.empty()) return {CobsDecodeError::kEmpty, 0};
  std::size_t read = 0;
  std::size_t write = 0;
  while (read < in.size()) {
    const std::uint8_t code = in[read++];
    if (code == 0) return {CobsDecodeError::kZeroByte, 0};
    const std::size_t run = code - 1u;
    if (run > in.size() - read) return {CobsDecodeError::kTruncated, 0};
    // The zero a block < 0xFF stands for is implied only between blocks, not after the last.
    const bool zero_follows = code != 0xFF && read + run < in.size();
    if (run + (zero_follows ? 1 : 0) > out.size() - write) return {CobsDecodeError::kOutputTooSmall, 0};
    for (std::size_t i = 0; i < run; ++i) {
      const std::uint8_t byte = in[read++];
      if (byte == 0) return {CobsDecodeError::kZeroByte, 0};
      out[write++] = byte;
    }
    if (zero_follows) out[write++] = 0;
  }
  return {CobsDecodeError::kNone, write};
}

CobsFrameReader::Event CobsFrameReader::push(std::uint8_t byte) noexcept {
  ++counters_.bytes;
  if (byte != kCobsDelimiter) {
    if (overflowed_) return Event::kNone;
    if (encoded_size_ == encoded_.size()) {
      overflowed_ = true;
      encoded_size_ = 0;
      ++counters_.oversized;
      return Event::kOversized;
    }
    encoded_[encoded_size_++] = byte;
    return Event::kNone;
  }
  if (overflowed_) {
    overflowed_ = false;
    return Event::kNone;
  }
  if (encoded_size_ == 0) return Event::kNone;
  const CobsDecodeResult result = cobs_decode({encoded_.data(), encoded_size_}, decoded_);
  encoded_size_ = 0;
  if (result.error != CobsDecodeError::kNone) {
    decoded_size_ = 0;
    ++counters_.malformed;
    return Event::kMalformed;
  }
  decoded_size_ = result.size;
  ++counters_.frames;
  return Event::kFrame;
}

void CobsFrameReader::reset() noexcept {
  encoded_size_ = 0;
  decoded_size_ = 0;
  overflowed_ = false;
}

}  // namespace kata
