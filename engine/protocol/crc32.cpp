#include "engine/protocol/crc32.hpp"

#include <zlib.h>

namespace kata::wire {

std::uint32_t crc32_of(const std::uint8_t* bytes, std::size_t size) noexcept {
  return static_cast<std::uint32_t>(crc32_z(0UL, reinterpret_cast<const Bytef*>(bytes), size));
}

}  // namespace kata::wire
