#include "tests/support/mocap_data.hpp"

#include <cstdlib>
#include <filesystem>

namespace kata::test {

std::string mocap_dir() {
  if (const char* env = std::getenv("KATA_MOCAP_DIR"); env != nullptr && *env != '\0') return env;
  return KATA_MOCAP_DIR_DEFAULT;
}

std::string truth_dir() {
  if (const char* env = std::getenv("KATA_TRUTH_DIR"); env != nullptr && *env != '\0') return env;
  return (std::filesystem::path(mocap_dir()) / ".." / "truth").lexically_normal().string();
}

std::string truth_file(const std::string& name) {
  const std::string full = truth_dir() + "/" + name;
  EXPECT_TRUE(std::filesystem::exists(full))
      << "truth file missing: " << full << " (set KATA_TRUTH_DIR to the folder of ../shared/data/truth)";
  return full;
}

std::string natnet_dir() {
  if (const char* env = std::getenv("KATA_NATNET_DIR"); env != nullptr && *env != '\0') return env;
  return (std::filesystem::path(mocap_dir()) / ".." / "natnet").lexically_normal().string();
}

std::string natnet_file(const std::string& name) {
  const std::string full = natnet_dir() + "/" + name;
  EXPECT_TRUE(std::filesystem::exists(full))
      << "NatNet packet missing: " << full << " (set KATA_NATNET_DIR to the folder of ../shared/data/natnet)";
  return full;
}

void RealData::SetUp() {
  if (!std::filesystem::is_directory(mocap_dir())) {
    FAIL() << "real mocap data not found at '" << mocap_dir()
           << "': set KATA_MOCAP_DIR (environment or CMake cache) to the folder of ../shared/data/mocap";
  }
}

std::string mocap_file(const std::string& relative) {
  const std::string full = mocap_dir() + "/" + relative;
  EXPECT_TRUE(std::filesystem::exists(full)) << "real mocap file missing: " << full;
  return full;
}

}  // namespace kata::test
