#pragma once
// The one setting through which tests find the real recordings: the environment
// variable KATA_MOCAP_DIR, else the CMake cache entry KATA_MOCAP_DIR (default
// ../shared/data/mocap beside the source tree).
#include <string>

#include <gtest/gtest.h>

namespace kata::test {

std::string mocap_dir();

// The per-frame truth of HDM05 takes (user frame -> actor frame, made by a separate
// implementation): the environment variable KATA_TRUTH_DIR, else the folder `truth`
// beside the mocap folder (../shared/data/truth for the default).
std::string truth_dir();
// Absolute path of a truth file; fails the calling test, naming the folder and how to
// change it, when it is missing.
std::string truth_file(const std::string& name);

// The real OptiTrack Motive packets: the environment variable KATA_NATNET_DIR, else the
// folder `natnet` beside the mocap folder (../shared/data/natnet for the default).
std::string natnet_dir();
// Absolute path of one of them; fails the calling test, naming the folder and how to
// change it, when it is missing.
std::string natnet_file(const std::string& name);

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
