// A power cut while kata train writes: `kata train` killed with SIGKILL at 100 points
// spread over the end of its run (where the tables are written), and after each kill
// the tables file is the old one or the new one, whole, never anything else.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "engine/tables/tables.hpp"
#include "tests/support/mocap_data.hpp"
#include "tests/tools/kata_command.hpp"

namespace kata {
namespace {

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Starts `kata train ...` as a child (no shell), returns its pid.
pid_t start_train(const std::string& plan, const std::string& out) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl(KATA_EXECUTABLE, KATA_EXECUTABLE, "train", plan.c_str(), "-o", out.c_str(), "--no-leave-one-out",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

class PowerCut : public test::RealData {};

TEST_F(PowerCut, AKilledTrainingLeavesTheOldTablesOrTheNewNeverABrokenFile) {
  if (!std::string(KATA_EMULATOR).empty()) GTEST_SKIP() << "kills a native child; not under an emulator";
  const std::string dir = test::process_temp_dir("kata-power-cut");
  const std::string plan = test::write_kick_plan(dir, path("asfamc/hdm05_kickLFront"));
  const std::string out = dir + "/kick.tables";
  // The new tables (a whole run), and how long a run takes.
  const auto begin = std::chrono::steady_clock::now();
  ASSERT_EQ(test::kata("train " + plan + " -o " + out + " --no-leave-one-out").exit_code, 0);
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  const std::string new_bytes = bytes_of(out);
  // The old tables: the same plan with fewer variables, so the two differ.
  ASSERT_EQ(test::kata("train " + plan + " -o " + out + " --no-leave-one-out --max-variables 2").exit_code, 0);
  const std::string old_bytes = bytes_of(out);
  ASSERT_NE(old_bytes, new_bytes);

  std::mt19937 rng(20261224);
  std::uniform_real_distribution<double> at(0.6 * run_s, 1.1 * run_s);  // the write is near the end
  int old_left = 0, new_left = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const pid_t pid = start_train(plan, out);
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::duration<double>(at(rng)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    const std::string now = bytes_of(out);
    ASSERT_TRUE(now == old_bytes || now == new_bytes) << "trial " << trial << ": " << now.size() << " bytes";
    EXPECT_NO_THROW(read_tables(out)) << "trial " << trial;
    if (now == new_bytes) {
      ++new_left;
      std::ofstream(out, std::ios::binary) << old_bytes;  // the next trial starts from the old again
    } else {
      ++old_left;
    }
  }
  std::size_t litter = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    litter += entry.path().filename().string().find(".tmp-") != std::string::npos;
  }
  // A SIGKILL between creating the temporary and renaming it leaves the temporary: it
  // is counted here (the target is never touched by it).
  std::printf("100 kills: %d left the old tables, %d the new, %zu temporaries left (run %.3f s)\n", old_left, new_left,
              litter, run_s);
  // The kills must have fallen on both sides of the write, or the test proved nothing.
  EXPECT_GT(old_left, 0);
  EXPECT_GT(new_left, 0);
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().filename().string().find(".tmp-") != std::string::npos) std::filesystem::remove(entry.path());
  }
}

}  // namespace
}  // namespace kata
