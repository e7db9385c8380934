#pragma once
// The one setting through which tests find the real recordings: the environment
// variable KATA_MOCAP_DIR, else the CMake cache entry KATA_MOCAP_DIR (default
// ../shared/data/mocap beside the source tree).
#include <string>

#include <gtest/gtest.h>

namespace kata::test {

std::string mocap_dir();

// Absolute path of a file below the mocap folder; fails the calling test when it is
// missing.
std::string mocap_file(const std::string& relative);

// Base for tests on real data: fails the test, naming the folder searched and how to
// change it, when the folder is absent.
class RealData : public ::testing::Test {
 protected:
  void SetUp() override;
  // mocap_file(relative).
  std::string path(const std::string& relative) const { return mocap_file(relative); }
};

}  // namespace kata::test
