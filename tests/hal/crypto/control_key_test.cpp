// The control key file on the real file system: the format (hex, 32..64 bytes) and the
// refusals, each naming the file: missing, not a regular file, open to group or others,
// owned by someone else, malformed, too short or too long.
#include "hal/crypto/control_key.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace kata {
namespace {

class ControlKeyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("kata-control-key-" + std::to_string(::getpid()) + "-" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& contents, mode_t mode = 0600) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << contents;
    EXPECT_EQ(::chmod(path.c_str(), mode), 0);
    return path;
  }

  // The message of the refusal, which must name the file.
  std::string refusal(const std::string& path) {
    try {
      load_control_key(path);
    } catch (const std::runtime_error& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(path), std::string::npos) << message;
      return message;
    }
    ADD_FAILURE() << path << " was accepted";
    return "";
  }

  std::filesystem::path dir_;
};

const std::string k32Bytes = "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";

TEST_F(ControlKeyFile, LoadsHexDigitsFollowedByANewline) {
  const ControlKey key = load_control_key(write("key", k32Bytes + "\n"));
  ASSERT_EQ(key.bytes().size(), 32u);
  for (std::size_t i = 0; i < 32; ++i) EXPECT_EQ(key.bytes()[i], i);
}

TEST_F(ControlKeyFile, LoadsUpperCaseAndTheLongestKeyReadOnly) {
  std::string digits;
  for (int i = 0; i < 64; ++i) digits += "A5";
  const ControlKey key = load_control_key(write("key", digits + " \r\n\t", 0400));
  ASSERT_EQ(key.bytes().size(), 64u);
  for (const std::uint8_t b : key.bytes()) EXPECT_EQ(b, 0xA5);
}

TEST_F(ControlKeyFile, RefusesAMissingFile) {
  const std::string message = refusal((dir_ / "absent.key").string());
  EXPECT_NE(message.find("No such file"), std::string::npos) << message;
}

TEST_F(ControlKeyFile, RefusesAFileOpenToGroupOrOthers) {
  for (const mode_t mode : {0640, 0620, 0610, 0604, 0602, 0601, 0644, 0660, 0666, 0700 | 0004}) {
    const std::string path = write("key" + std::to_string(mode), k32Bytes, mode);
    const std::string message = refusal(path);
    EXPECT_NE(message.find("chmod 600"), std::string::npos) << message;
    char octal[8];
    std::snprintf(octal, sizeof octal, "%04o", static_cast<unsigned>(mode));
    EXPECT_NE(message.find(octal), std::string::npos) << message;
  }
}

TEST_F(ControlKeyFile, RefusesWhatIsNotARegularFile) {
  EXPECT_NE(refusal(dir_.string()).find("not a regular file"), std::string::npos);
  const std::string fifo = (dir_ / "fifo").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Opened without blocking (no writer), then refused.
  EXPECT_NE(refusal(fifo).find("not a regular file"), std::string::npos);
}

TEST_F(ControlKeyFile, RefusesAFileOwnedBySomeoneElse) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to give the file to another user";
  const std::string path = write("key", k32Bytes);
  ASSERT_EQ(::chown(path.c_str(), 65534, 65534), 0);
  EXPECT_NE(refusal(path).find("owned by uid 65534"), std::string::npos);
}

TEST_F(ControlKeyFile, RefusesMalformedShortAndLongKeys) {
  EXPECT_NE(refusal(write("short", k32Bytes.substr(0, 62) + "\n")).find("31 bytes of key, fewer than the 32"),
            std::string::npos);
  EXPECT_NE(refusal(write("empty", "")).find("0 bytes of key"), std::string::npos);
  EXPECT_NE(refusal(write("odd", k32Bytes + "a")).find("odd number of hex digits (65)"), std::string::npos);
  EXPECT_NE(refusal(write("prefix", "0x" + k32Bytes)).find("byte 1 is not a hex digit"), std::string::npos);
  EXPECT_NE(refusal(write("inner space", k32Bytes.substr(0, 32) + " " + k32Bytes.substr(32))).find("byte 32"),
            std::string::npos);
  EXPECT_NE(refusal(write("two lines", k32Bytes + "\n" + k32Bytes + "\n")).find("byte 64"), std::string::npos);
  std::string long_key;
  for (int i = 0; i < 65; ++i) long_key += "01";
  EXPECT_NE(refusal(write("long", long_key)).find("65 bytes of key, more than the 64"), std::string::npos);
  EXPECT_NE(refusal(write("huge", std::string(5000, '0'))).find("larger than 1024 bytes"), std::string::npos);
}

}  // namespace
}  // namespace kata
