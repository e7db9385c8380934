#pragma once
// CRC-32 (zlib's, the IEEE 802.3 polynomial) of a byte range: the checksum of both wire
// formats. A thin wrapper so that only engine/protocol's sources include zlib.
#include <cstddef>
#include <cstdint>

namespace kata::wire {

std::uint32_t crc32_of(const std::uint8_t* bytes, std::size_t size) noexcept;

}  // namespace kata::wire
