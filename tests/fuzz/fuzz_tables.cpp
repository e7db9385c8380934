// libFuzzer target of the tables loader: any input must parse or be refused with an
// InputError, without a crash, a sanitizer report, a hang or a huge allocation.
// A mutated file almost never keeps a valid CRC, which would stop every input at the
// header; so each input is also parsed a second time with its header's version, content
// size and CRC made right, which sends the mutations into the content's checks (and keeps
// a corpus grown on an older layout useful after the version changes).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <zlib.h>

#include "engine/tables/tables.hpp"
#include "tests/fuzz/fuzz_target.hpp"

namespace {

constexpr std::size_t kHeaderBytes = 24;  // docs/tables-format.md

void put_u32(std::string& bytes, std::size_t at, std::uint32_t value) {
  for (std::size_t i = 0; i < 4; ++i) bytes[at + i] = static_cast<char>((value >> (8 * i)) & 0xFF);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parse = [](std::string_view bytes) { kata::parse_tables(bytes, "fuzz.tables"); };
  kata::fuzz::run_parser(data, size, parse);
  if (size < kHeaderBytes) return 0;
  std::string sealed(reinterpret_cast<const char*>(data), size);
  const std::string_view content = std::string_view(sealed).substr(kHeaderBytes);
  put_u32(sealed, 12, kata::kTablesVersion);
  put_u32(sealed, 16, static_cast<std::uint32_t>(content.size()));
  put_u32(sealed, 20,
          static_cast<std::uint32_t>(crc32_z(0UL, reinterpret_cast<const Bytef*>(content.data()), content.size())));
  return kata::fuzz::run_parser(reinterpret_cast<const std::uint8_t*>(sealed.data()), sealed.size(), parse);
}
