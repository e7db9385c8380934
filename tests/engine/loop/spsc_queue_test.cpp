#include "engine/loop/spsc_queue.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <thread>

namespace kata {
namespace {

// Counts every construction and destruction, so a test can see that the queue builds
// elements only on push, destroys each exactly once, and never default-constructs one.
struct Counted {
  static inline int default_constructions = 0;
  static inline int value_constructions = 0;
  static inline int copies = 0;
  static inline int moves = 0;
  static inline int destructions = 0;
  static void reset_counts() { default_constructions = value_constructions = copies = moves = destructions = 0; }
  static int alive() { return default_constructions + value_constructions + copies + moves - destructions; }

  int value = -1;
  Counted() { ++default_constructions; }
  explicit Counted(int v) : value(v) { ++value_constructions; }
  Counted(const Counted& other) : value(other.value) { ++copies; }
  Counted(Counted&& other) noexcept : value(other.value) { ++moves; }
  Counted& operator=(const Counted& other) = default;
  Counted& operator=(Counted&& other) noexcept = default;
  ~Counted() { ++destructions; }
};

TEST(SpscQueue, RejectsZeroCapacity) { EXPECT_THROW(SpscQueue<int>(0), std::invalid_argument); }

TEST(SpscQueue, HoldsExactlyItsCapacityWhichNeedNotBeAPowerOfTwo) {
  for (std::size_t capacity : {1u, 3u, 5u, 7u, 8u, 100u}) {
    SpscQueue<int> queue(capacity);
    EXPECT_EQ(queue.capacity(), capacity);
    for (std::size_t i = 0; i < capacity; ++i) ASSERT_TRUE(queue.try_push(static_cast<int>(i))) << capacity;
    EXPECT_FALSE(queue.try_push(-1)) << "full at " << capacity;
    EXPECT_EQ(queue.size_approx(), capacity);
    int out = 0;
    for (std::size_t i = 0; i < capacity; ++i) {
      ASSERT_TRUE(queue.try_pop(out));
      EXPECT_EQ(out, static_cast<int>(i));
    }
    EXPECT_FALSE(queue.try_pop(out));
    EXPECT_TRUE(queue.empty_approx());
  }
}

TEST(SpscQueue, KeepsFifoOrderAcrossManyWrapArounds) {
  SpscQueue<int> queue(3);
  int expected = 0;
  int next = 0;
  int out = 0;
  for (int round = 0; round < 1000; ++round) {
    const int burst = 1 + round % 3;
    for (int i = 0; i < burst; ++i) ASSERT_TRUE(queue.try_push(next++));
    for (int i = 0; i < burst; ++i) {
      ASSERT_TRUE(queue.try_pop(out));
      ASSERT_EQ(out, expected++);
    }
  }
  EXPECT_EQ(queue.counters().pushed, static_cast<std::uint64_t>(next));
  EXPECT_EQ(queue.counters().popped, static_cast<std::uint64_t>(expected));
}

TEST(SpscQueue, DropNewestRejectsAndCountsWhenFull) {
  SpscQueue<int> queue(2);
  EXPECT_TRUE(queue.push_or_drop_newest(1));
  EXPECT_TRUE(queue.push_or_drop_newest(2));
  EXPECT_FALSE(queue.push_or_drop_newest(3));
  EXPECT_FALSE(queue.push_or_drop_newest(4));
  const SpscCounters counters = queue.counters();
  EXPECT_EQ(counters.pushed, 2u);
  EXPECT_EQ(counters.dropped_newest, 2u);
  int out = 0;
  ASSERT_TRUE(queue.try_pop(out));
  EXPECT_EQ(out, 1);  // the old elements were kept, the new ones dropped
  ASSERT_TRUE(queue.try_pop(out));
  EXPECT_EQ(out, 2);
}

TEST(SpscQueue, PopLatestKeepsTheNewestAndCountsTheSuperseded) {
  SpscQueue<int> queue(8);
  int out = 0;
  EXPECT_FALSE(queue.pop_latest(out));
  for (int i = 1; i <= 5; ++i) ASSERT_TRUE(queue.try_push(i));
  ASSERT_TRUE(queue.pop_latest(out));
  EXPECT_EQ(out, 5);
  EXPECT_TRUE(queue.empty_approx());
  EXPECT_EQ(queue.counters().superseded, 4u);
  EXPECT_EQ(queue.counters().popped, 1u);

  ASSERT_TRUE(queue.try_push(6));
  ASSERT_TRUE(queue.pop_latest(out));
  EXPECT_EQ(out, 6);
  EXPECT_EQ(queue.counters().superseded, 4u);  // a single element supersedes nothing
}

TEST(SpscQueue, ConstructsOnPushDestroysOnPopAndNeverDefaultConstructs) {
  Counted::reset_counts();
  {
    SpscQueue<Counted> queue(4);
    EXPECT_EQ(Counted::alive(), 0) << "storage must be raw: no element exists before a push";
    ASSERT_TRUE(queue.try_emplace(1));
    ASSERT_TRUE(queue.try_emplace(2));
    const Counted third(3);
    ASSERT_TRUE(queue.try_push(third));
    EXPECT_EQ(Counted::value_constructions, 3);
    EXPECT_EQ(Counted::copies, 1);
    EXPECT_EQ(Counted::alive(), 4);  // three queued plus `third`

    Counted out(0);
    ASSERT_TRUE(queue.try_pop(out));
    EXPECT_EQ(out.value, 1);
    EXPECT_EQ(Counted::alive(), 4);  // popped element destroyed, `out` alive

    ASSERT_TRUE(queue.try_emplace(4));
    ASSERT_TRUE(queue.pop_latest(out));  // 2 and 3 superseded, 4 kept
    EXPECT_EQ(out.value, 4);
    EXPECT_EQ(Counted::alive(), 2);  // `third` and `out`

    ASSERT_TRUE(queue.try_emplace(5));
    ASSERT_TRUE(queue.try_emplace(6));
    EXPECT_EQ(Counted::alive(), 4);
  }
  // The queue destroyed the two it still held; everything built was destroyed once.
  EXPECT_EQ(Counted::alive(), 0);
  EXPECT_EQ(Counted::default_constructions, 0);
}

TEST(SpscQueue, FailedPushConstructsNothing) {
  Counted::reset_counts();
  SpscQueue<Counted> queue(1);
  ASSERT_TRUE(queue.try_emplace(1));
  EXPECT_FALSE(queue.try_emplace(2));
  EXPECT_EQ(Counted::value_constructions, 1);
  EXPECT_EQ(Counted::alive(), 1);
}

TEST(SpscQueue, CarriesMoveOnlyElements) {
  SpscQueue<std::unique_ptr<int>> queue(2);
  ASSERT_TRUE(queue.try_push(std::make_unique<int>(7)));
  std::unique_ptr<int> out;
  ASSERT_TRUE(queue.try_pop(out));
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(*out, 7);
}

TEST(SpscQueue, KeepsTheTwoSidesOnSeparateCacheLines) {
  // The producer's and the consumer's indices are each aligned to a line of their own,
  // so the object spans at least three lines (shared fields, producer, consumer).
  EXPECT_GE(alignof(SpscQueue<int>), kCacheLineBytes);
  EXPECT_GE(sizeof(SpscQueue<int>), 3 * kCacheLineBytes);
}

// A wide element, so that a consumer reading a slot before the producer's writes to it
// are visible shows up as a torn element rather than passing by luck.
struct Stamped {
  std::array<std::uint64_t, 6> words{};
  explicit Stamped(std::uint64_t sequence = 0) { words.fill(sequence); }
  bool intact() const {
    for (std::uint64_t word : words) {
      if (word != words[0]) return false;
    }
    return true;
  }
};

// Waiting for the other side: spin briefly (cheap when both threads are on a core),
// then yield (when they share one core, the other side needs it to make progress).
class Backoff {
 public:
  void wait() {
    if (++spins_ < 128) return;
    spins_ = 0;
    std::this_thread::yield();
  }
  void reset() { spins_ = 0; }

 private:
  int spins_ = 0;
};

// Producer pushes 0..items-1 (retrying when full), consumer pops: every item must arrive
// exactly once, in order, intact.
void stress_in_order(std::uint64_t items, std::size_t capacity) {
  SpscQueue<Stamped> queue(capacity);
  std::thread producer([&] {
    Backoff backoff;
    for (std::uint64_t i = 0; i < items; ++i) {
      while (!queue.try_push(Stamped(i))) backoff.wait();
      backoff.reset();
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t out_of_order = 0;
  std::uint64_t torn = 0;
  Stamped out;
  Backoff backoff;
  while (expected < items) {
    if (!queue.try_pop(out)) {
      backoff.wait();
      continue;
    }
    backoff.reset();
    if (!out.intact()) ++torn;
    if (out.words[0] != expected) ++out_of_order;
    expected = out.words[0] + 1;
  }
  producer.join();
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(torn, 0u);
  EXPECT_FALSE(queue.try_pop(out)) << "an item arrived twice";
  EXPECT_EQ(queue.counters().pushed, items);
  EXPECT_EQ(queue.counters().popped, items);
}

// Producer drops the newest when full, consumer takes only the latest: what arrives is
// strictly increasing, and every push is accounted for as popped, superseded or dropped.
void stress_latest_value(std::uint64_t items, std::size_t capacity) {
  SpscQueue<Stamped> queue(capacity);
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= items; ++i) queue.push_or_drop_newest(Stamped(i));
  });
  std::uint64_t last = 0;
  std::uint64_t not_increasing = 0;
  std::uint64_t torn = 0;
  Stamped out;
  bool producer_done = false;
  for (;;) {
    if (queue.pop_latest(out)) {
      if (!out.intact()) ++torn;
      if (out.words[0] <= last) ++not_increasing;
      last = out.words[0];
      continue;
    }
    if (producer_done) break;
    if (queue.counters().pushed + queue.counters().dropped_newest == items) producer_done = true;
  }
  producer.join();
  const SpscCounters counters = queue.counters();
  EXPECT_EQ(not_increasing, 0u);
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(counters.pushed + counters.dropped_newest, items);
  EXPECT_EQ(counters.popped + counters.superseded, counters.pushed);
  EXPECT_GT(counters.popped, 0u);
}

// Part of the normal suite, each well under 5 s in the dev build (about 1 s) and under
// ThreadSanitizer (the tsan preset runs them as ctest -R Spsc). The one-slot queue
// hands over one item per round trip between the threads, hence fewer items.
constexpr std::uint64_t kStressItems = 2'000'000;
TEST(SpscStress, TwoThreadsMillionsOfItemsArriveOnceInOrder) { stress_in_order(kStressItems, 1000); }
TEST(SpscStress, TwoThreadsTinyQueueMostlyFull) { stress_in_order(5'000, 1); }
TEST(SpscStress, TwoThreadsLatestValueAccountsForEveryPush) { stress_latest_value(kStressItems, 16); }

// Label soak (excluded from the default test presets): the same checks, much longer.
TEST(SpscSoak, TwoThreadsHundredsOfMillionsInOrder) { stress_in_order(200'000'000, 1000); }
TEST(SpscSoak, TwoThreadsLatestValueLong) { stress_latest_value(100'000'000, 16); }

}  // namespace
}  // namespace kata
