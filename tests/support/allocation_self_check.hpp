#pragma once
// The check a test binary that counts allocations runs before it trusts a zero: in this
// binary, a deliberate `new` counts exactly one (as operator new, not again as malloc)
// and a deliberate malloc counts exactly one where malloc is counted (none where it is
// not: a sanitizer build). A counter that is broken or not linked in fails here, so it
// cannot pass the zero-allocation tests silently. Counted on the calling thread only, so
// other threads of the binary do not disturb the exact figures.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <thread>

#include "tools/instrument/allocation_counter.hpp"

namespace kata::test {

inline void expect_deliberate_allocations_counted() {
  AllocationCounts by_new;
  {
    const AllocationCountScope counting(AllocationCountScope::Threads::kCalling);
    int* volatile p = new int(1);  // volatile: the compiler may not drop the pair
    delete p;
    by_new = counting.counts();
  }
  AllocationCounts by_malloc;
  {
    const AllocationCountScope counting(AllocationCountScope::Threads::kCalling);
    void* volatile p = std::malloc(16);
    std::free(p);
    by_malloc = counting.counts();
  }
  EXPECT_EQ(by_new.operator_new, 1u) << "a deliberate new was not counted";
  EXPECT_EQ(by_new.malloc_family, 0u) << "a new was counted twice";
  EXPECT_EQ(by_malloc.operator_new, 0u);
  EXPECT_EQ(by_malloc.malloc_family, malloc_counted() ? 1u : 0u)
      << (malloc_counted() ? "a deliberate malloc was not counted" : "malloc is not interposed in this build");
}

// The per-thread switch counts the calling thread alone: another thread's allocations,
// made while it is on here, are not counted; with the switch for every thread they are.
inline void expect_thread_switch_ignores_other_threads() {
  std::atomic<int> go{0};
  std::atomic<int> done{0};
  std::thread other([&] {
    for (int round = 1; round <= 2; ++round) {
      while (go.load() < round) std::this_thread::yield();
      for (int i = 0; i < 10; ++i) {
        int* volatile p = new int(i);
        delete p;
      }
      done.store(round);
    }
  });
  AllocationCounts mine;
  {
    const AllocationCountScope counting(AllocationCountScope::Threads::kCalling);
    go.store(1);
    while (done.load() < 1) std::this_thread::yield();
    mine = counting.counts();
  }
  AllocationCounts everyone;
  {
    const AllocationCountScope counting(AllocationCountScope::Threads::kEvery);
    go.store(2);
    while (done.load() < 2) std::this_thread::yield();
    everyone = counting.counts();
  }
  other.join();
  EXPECT_EQ(mine.total(), 0u) << "another thread's allocations were counted";
  EXPECT_GE(everyone.operator_new, 10u) << "with counting on for every thread, another thread's count";
}

}  // namespace kata::test
