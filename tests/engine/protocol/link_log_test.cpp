// The adapters' default fault log: written at once normally; while deferred (kata run's
// threads up) queued in a fixed ring without a lock or an allocation, written by the
// drainer in order, with the lines a full ring lost counted and said.
#include "engine/protocol/link_log.hpp"

#include <atomic>
#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tools/instrument/allocation_counter.hpp"

namespace kata {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(LinkLog, WritesAtOnceUnlessDeferredThenInOrderWhenDrained) {
  testing::internal::CaptureStderr();
  log_link_to_stderr("udp sink: first");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "udp sink: first\n");

  defer_link_log(true);
  testing::internal::CaptureStderr();
  log_link_to_stderr("serial sink: one");
  log_link_to_stderr("serial sink: two");
  const std::string while_deferred = testing::internal::GetCapturedStderr();
  EXPECT_EQ(while_deferred, "");  // nothing written from the calling thread
  testing::internal::CaptureStderr();
  drain_link_log();
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "serial sink: one\nserial sink: two\n");
  testing::internal::CaptureStderr();
  log_link_to_stderr("natnet: three");
  defer_link_log(false);  // writes what waits
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "natnet: three\n");
}

TEST(LinkLog, AFullRingLosesTheNewestAndSaysHowMany) {
  const std::uint64_t lost_before = link_log_lines_lost();
  defer_link_log(true);
  for (std::size_t i = 0; i < kLinkLogSlots + 5; ++i) log_link_to_stderr(("line " + std::to_string(i)).c_str());
  const std::string long_line(2 * kLinkLogLineBytes, 'x');
  const AllocationCountScope logging;
  log_link_to_stderr(long_line.c_str());
  EXPECT_EQ(logging.allocations(), 0u);
  EXPECT_EQ(link_log_lines_lost() - lost_before, 6u);
  testing::internal::CaptureStderr();
  defer_link_log(false);
  const std::vector<std::string> lines = lines_of(testing::internal::GetCapturedStderr());
  ASSERT_EQ(lines.size(), kLinkLogSlots + 1);
  EXPECT_EQ(lines.front(), "line 0");
  EXPECT_EQ(lines[kLinkLogSlots - 1], "line " + std::to_string(kLinkLogSlots - 1));
  EXPECT_EQ(lines.back(), "kata: 6 link log line(s) lost to a full log ring");
  // A line longer than a slot is cut, never written past it.
  defer_link_log(true);
  log_link_to_stderr(long_line.c_str());
  testing::internal::CaptureStderr();
  defer_link_log(false);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), std::string(kLinkLogLineBytes - 1, 'x') + "\n");
}

// Producers on several threads while a drainer drains: every line is written once or
// counted as lost, none twice, none torn (run under the tsan preset too).
TEST(LinkLog, ProducersOnManyThreadsAndADrainerLoseNothingUncounted) {
  constexpr int kThreads = 4, kLinesEach = 2000;
  const std::uint64_t lost_before = link_log_lines_lost();
  defer_link_log(true);
  testing::internal::CaptureStderr();
  std::atomic<int> running{kThreads};
  std::vector<std::thread> producers;
  for (int t = 0; t < kThreads; ++t) {
    producers.emplace_back([t, &running] {
      char line[64];
      for (int i = 0; i < kLinesEach; ++i) {
        std::snprintf(line, sizeof line, "thread %d line %d", t, i);
        log_link_to_stderr(line);
      }
      running.fetch_sub(1);
    });
  }
  while (running.load() > 0) drain_link_log();
  for (std::thread& p : producers) p.join();
  defer_link_log(false);
  const std::vector<std::string> lines = lines_of(testing::internal::GetCapturedStderr());
  std::set<std::string> seen;
  std::uint64_t reported_lost = 0;
  for (const std::string& line : lines) {
    unsigned long long n = 0;
    if (std::sscanf(line.c_str(), "kata: %llu link log line(s) lost", &n) == 1) {
      reported_lost += n;
      continue;
    }
    int t = -1, i = -1;
    ASSERT_EQ(std::sscanf(line.c_str(), "thread %d line %d", &t, &i), 2) << line;
    EXPECT_TRUE(seen.insert(line).second) << "twice: " << line;
  }
  const std::uint64_t lost = link_log_lines_lost() - lost_before;
  EXPECT_EQ(reported_lost, lost);
  EXPECT_EQ(seen.size() + lost, static_cast<std::size_t>(kThreads * kLinesEach));
  // Each thread's lines come out in the order it wrote them.
  std::vector<int> last(kThreads, -1);
  for (const std::string& line : lines) {
    int t = -1, i = -1;
    if (std::sscanf(line.c_str(), "thread %d line %d", &t, &i) != 2) continue;
    EXPECT_GT(i, last[static_cast<std::size_t>(t)]) << line;
    last[static_cast<std::size_t>(t)] = i;
  }
}

}  // namespace
}  // namespace kata
