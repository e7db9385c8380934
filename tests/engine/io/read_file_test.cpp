// read_file_bytes, the one way kata's readers take a file: a regular file only (a FIFO
// would block the command forever, a directory has no bytes), its size judged before
// anything is read or allocated.
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "engine/io/input_error.hpp"
#include "engine/tables/tables.hpp"

namespace kata {
namespace {

namespace fs = std::filesystem;

std::string message_of(const std::string& path, std::size_t max_bytes) {
  try {
    read_file_bytes(path, max_bytes);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(ReadFile, DirectoriesFifosAndOversizedFilesAreRefusedBeforeReading) {
  const fs::path dir = fs::temp_directory_path() / ("kata-read-file-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  EXPECT_NE(message_of(dir.string(), 100).find("is a directory; kata reads regular files"), std::string::npos)
      << message_of(dir.string(), 100);
  const fs::path fifo = dir / "tables.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Opening it would wait for a writer: refused without opening.
  EXPECT_NE(message_of(fifo.string(), 100).find("is a FIFO"), std::string::npos) << message_of(fifo.string(), 100);
  EXPECT_THROW(read_tables(fifo.string()), InputError);
  const fs::path big = dir / "big.trc";
  { std::ofstream(big) << std::string(11, 'x'); }
  EXPECT_NE(message_of(big.string(), 10).find("file is 11 bytes; kata reads at most 10"), std::string::npos);
  EXPECT_EQ(read_file_bytes(big.string(), 11), std::string(11, 'x'));
  EXPECT_NE(message_of((dir / "missing").string(), 10).find("cannot open"), std::string::npos);
  fs::remove_all(dir);
}

TEST(ReadFile, ALargeFileOfAnotherKindIsRefusedByItsFirstBytes) {
  // 512 MiB (sparse) that is no tables file: refused from its first 12 bytes, not read whole.
  const fs::path path = fs::temp_directory_path() / ("kata-not-tables-" + std::to_string(::getpid()));
  { std::ofstream(path) << "PK\x03\x04 a zip"; }
  fs::resize_file(path, std::uintmax_t{512} << 20);
  try {
    read_tables(path.string());
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("byte 0: not a kata tables file"), std::string::npos) << e.what();
  }
  fs::remove(path);
}

}  // namespace
}  // namespace kata
