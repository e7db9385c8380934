#include "engine/loop/counters.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

namespace kata {
namespace {

struct ThreeCounts {
  std::uint64_t first = 0;
  std::uint64_t second = 0;
  std::uint64_t third = 0;
};

TEST(Counters, EachFieldCountsOnItsOwnAndTheSnapshotHasThemAll) {
  CountsOf<ThreeCounts> counts;
  counts.bump(&ThreeCounts::first);
  counts.bump(&ThreeCounts::third, 5);
  counts.bump(&ThreeCounts::third);
  counts.store(&ThreeCounts::second, 42);
  const ThreeCounts now = counts.snapshot();
  EXPECT_EQ(now.first, 1u);
  EXPECT_EQ(now.second, 42u);
  EXPECT_EQ(now.third, 6u);
  EXPECT_EQ(counts.load(&ThreeCounts::third), 6u);
}

TEST(Counters, ABlockHasACacheLineOfItsOwn) {
  // Two writers' blocks side by side never share a line.
  struct TwoWriters {
    CountsOf<ThreeCounts> a;
    CountsOf<ThreeCounts> b;
  };
  EXPECT_EQ(alignof(CountsOf<ThreeCounts>), kCacheLineBytes);
  EXPECT_GE(offsetof(TwoWriters, b), kCacheLineBytes);
}

TEST(Counters, AReaderSeesEveryCountOfAWriterThatHasFinished) {
  CountsOf<ThreeCounts> counts;
  constexpr std::uint64_t kBumps = 100000;
  std::thread writer([&] {
    for (std::uint64_t i = 0; i < kBumps; ++i) counts.bump(&ThreeCounts::second);
  });
  std::uint64_t last = 0;
  while (last < kBumps) {
    const std::uint64_t now = counts.snapshot().second;
    ASSERT_GE(now, last);  // a count only grows, and is never seen torn
    last = now;
  }
  writer.join();
  EXPECT_EQ(counts.load(&ThreeCounts::second), kBumps);
}

}  // namespace
}  // namespace kata
