// The run record's parts that need no particular machine: the command line quoted as a
// shell reads it back, and the Markdown rows it heads a results table with.
#include "tools/bench/run_record.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <string>

namespace kata {
namespace {

TEST(ShellCommandLine, QuotesOnlyWhatAShellWouldReadDifferently) {
  const std::array<const char*, 7> argv{
      "build/release/tools/kata",    "bench", "--rate", "30", "--sink", "osc:127.0.0.1:9000",
      "it's a file name with spaces"};
  EXPECT_EQ(shell_command_line(static_cast<int>(argv.size()), argv.data()),
            "build/release/tools/kata bench --rate 30 --sink osc:127.0.0.1:9000 'it'\\''s a file name with spaces'");
  const std::array<const char*, 3> special{"kata", "", "a|b;c$d"};
  EXPECT_EQ(shell_command_line(3, special.data()), "kata '' 'a|b;c$d'");
}

TEST(RunRecord, NamesTheMachineTheBuildAndTheCommandInMarkdownRows) {
  RunRecord run = RunRecord::start("kata bench --sink 'a|b'");
  run.finish();
  EXPECT_GT(run.cpus_online, 0);
  EXPECT_EQ(run.build.rfind("kata 0.1.0, ", 0), 0u) << run.build;
  EXPECT_EQ(std::count(run.load_start.begin(), run.load_start.end(), ' '), 2) << run.load_start;
  const std::string rows = run.markdown_rows();
  EXPECT_EQ(rows.rfind("| kata bench | |\n|---|---|\n", 0), 0u) << rows;
  EXPECT_NE(rows.find("| date | " + run.date_utc + " |"), std::string::npos) << rows;
  EXPECT_NE(rows.find(" at the start, " + run.load_end + " at the end |"), std::string::npos) << rows;
  // A | in the command is escaped, so the row keeps its two cells.
  EXPECT_NE(rows.find("| command | `kata bench --sink 'a\\|b'` |"), std::string::npos) << rows;
  EXPECT_EQ(run.to_json()["machine"]["cpus_online"], run.cpus_online);
}

}  // namespace
}  // namespace kata
