#include "engine/io/byte_cursor.hpp"

#include "engine/io/input_error.hpp"

namespace kata {

void ByteCursor::need(std::size_t count) const {
  if (count > remaining()) {
    fail("unexpected end of file: " + std::to_string(count) + " bytes needed, " + std::to_string(remaining()) +
         " left");
  }
}

void ByteCursor::seek(std::size_t offset) {
  if (offset > bytes_.size()) {
    fail("offset " + std::to_string(offset) + " is beyond the end of the file (" + std::to_string(bytes_.size()) +
         " bytes)");
  }
  offset_ = offset;
}

void ByteCursor::skip(std::size_t count) {
  need(count);
  offset_ += count;
}

std::uint8_t ByteCursor::u8() {
  need(1);
  return static_cast<std::uint8_t>(bytes_[offset_++]);
}

std::uint16_t ByteCursor::u16(Endian e) {
  need(2);
  const auto b0 = static_cast<std::uint8_t>(bytes_[offset_]);
  const auto b1 = static_cast<std::uint8_t>(bytes_[offset_ + 1]);
  offset_ += 2;
  return e == Endian::kLittle ? static_cast<std::uint16_t>(b0 | (b1 << 8)) : static_cast<std::uint16_t>((b0 << 8) | b1);
}

std::uint32_t ByteCursor::u32(Endian e) {
  need(4);
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) {
    const auto b = static_cast<std::uint32_t>(static_cast<std::uint8_t>(bytes_[offset_ + static_cast<std::size_t>(i)]));
    v |= e == Endian::kLittle ? b << (8 * i) : b << (8 * (3 - i));
  }
  offset_ += 4;
  return v;
}

std::string_view ByteCursor::text(std::size_t count) {
  need(count);
  const std::string_view t = bytes_.substr(offset_, count);
  offset_ += count;
  return t;
}

void ByteCursor::fail(const std::string& message) const { fail_at(offset_, message); }

void ByteCursor::fail_at(std::size_t offset, const std::string& message) const {
  throw InputError::at_byte(file_, offset, message);
}

}  // namespace kata
