// write_file_atomically against the real file system: a link planted where the old
// predictable temporary name was cannot redirect the write; no temporary is left
// behind when the write fails; the target is replaced whole.
#include "platform/linux/atomic_file.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "engine/io/input_error.hpp"

namespace kata {
namespace {

namespace fs = std::filesystem;

std::string read_all(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t temporaries_in(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& entry : fs::directory_iterator(dir))
    n += entry.path().filename().string().find(".tmp-") != std::string::npos;
  return n;
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("kata-atomic-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AtomicFile, APlantedLinkAtThePredictableNameIsNotFollowed) {
  const fs::path victim = dir_ / "victim.txt";
  { std::ofstream(victim) << "precious"; }
  const fs::path target = dir_ / "out.tables";
  // The name the writer used to take (target.tmp-PID), pointing at another file.
  fs::create_symlink(victim, target.string() + ".tmp-" + std::to_string(::getpid()));
  write_file_atomically(target.string(), "new tables");
  EXPECT_EQ(read_all(victim), "precious");
  EXPECT_EQ(read_all(target), "new tables");
  EXPECT_EQ(temporaries_in(dir_), 1u);  // the planted link only: ours is renamed
}

TEST_F(AtomicFile, AFailedWriteLeavesNoTemporaryAndTheOldFile) {
  // The target is a folder: the rename fails after the temporary was written.
  const fs::path folder = dir_ / "out.tables";
  fs::create_directories(folder / "inside");
  EXPECT_THROW(write_file_atomically(folder.string(), "tables"), InputError);
  EXPECT_EQ(temporaries_in(dir_), 0u);
  EXPECT_TRUE(fs::is_directory(folder / "inside"));
  // A folder that does not exist: nothing created anywhere.
  EXPECT_THROW(write_file_atomically((dir_ / "no" / "such" / "x.tables").string(), "t"), InputError);
  EXPECT_EQ(temporaries_in(dir_), 0u);
}

TEST_F(AtomicFile, ReplacesTheTargetWhole) {
  const fs::path target = dir_ / "out.trc";
  write_file_atomically(target.string(), std::string(100000, 'a'));
  write_file_atomically(target.string(), "short");
  EXPECT_EQ(read_all(target), "short");
  EXPECT_EQ(temporaries_in(dir_), 0u);
}

}  // namespace
}  // namespace kata

namespace kata {
namespace {

TEST_F(AtomicFile, AStaleTemporaryOfTheTargetIsRemovedByTheNextWriteAndNothingElse) {
  const fs::path target = dir_ / "kick.tables";
  const auto make = [&](const std::string& name, std::chrono::minutes age) {
    std::ofstream(dir_ / name) << "left behind";
    fs::last_write_time(dir_ / name, fs::file_time_type::clock::now() - age);
  };
  make("kick.tables.tmp-0123456789abcdef", std::chrono::minutes(30));   // a killed writer's: stale
  make("kick.tables.tmp-fedcba9876543210", std::chrono::minutes(1));    // maybe another writer's, at work
  make("other.tables.tmp-0123456789abcdef", std::chrono::minutes(30));  // another target's
  make("kick.tables.tmp-notours", std::chrono::minutes(30));            // not our name
  make("victim", std::chrono::minutes(30));
  fs::create_symlink(dir_ / "victim", dir_ / "kick.tables.tmp-00000000deadbeef");  // a link is never ours
  fs::last_write_time(dir_ / "victim", fs::file_time_type::clock::now() - std::chrono::minutes(30));

  write_file_atomically(target.string(), "new");
  EXPECT_EQ(read_all(target), "new");
  EXPECT_FALSE(fs::exists(dir_ / "kick.tables.tmp-0123456789abcdef"));
  EXPECT_TRUE(fs::exists(dir_ / "kick.tables.tmp-fedcba9876543210"));
  EXPECT_TRUE(fs::exists(dir_ / "other.tables.tmp-0123456789abcdef"));
  EXPECT_TRUE(fs::exists(dir_ / "kick.tables.tmp-notours"));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "kick.tables.tmp-00000000deadbeef")));
  EXPECT_EQ(read_all(dir_ / "victim"), "left behind");
}

}  // namespace
}  // namespace kata
