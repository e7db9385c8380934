// The allocation counter (tools/instrument/allocation_counter): every operator new form
// and, where malloc is counted, every member of the malloc family counts exactly once;
// the switches count what they say, for every thread or one thread.
#include <gtest/gtest.h>

#include <malloc.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "engine/core/build_info.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata {
namespace {

using Threads = AllocationCountScope::Threads;

// The counts f makes on this thread.
template <class F>
AllocationCounts counts_of(F&& f) {
  const AllocationCountScope counting(Threads::kCalling);
  f();
  return counting.counts();
}

bool aligned_to(const void* p, std::size_t alignment) { return reinterpret_cast<std::uintptr_t>(p) % alignment == 0; }

TEST(AllocationCounter, CountsADeliberateNewAndMalloc) { test::expect_deliberate_allocations_counted(); }

TEST(AllocationCounter, EveryOperatorNewFormCountsOnce) {
  struct alignas(64) Wide {
    float v[16];
  };
  const auto once = [](auto&& f) {
    const AllocationCounts c = counts_of(f);
    EXPECT_EQ(c.operator_new, 1u);
    EXPECT_EQ(c.malloc_family, 0u);
  };
  once([] {
    int* volatile p = new int(1);
    delete p;
  });
  once([] {
    double* volatile p = new double[8];
    delete[] p;
  });
  once([] {
    int* volatile p = new (std::nothrow) int(2);
    delete p;
  });
  once([] {
    int* volatile p = new (std::nothrow) int[3];
    delete[] p;
  });
  once([] {
    Wide* volatile p = new Wide;
    EXPECT_TRUE(aligned_to(p, 64));
    delete p;
  });
  once([] {
    Wide* volatile p = new Wide[3];
    EXPECT_TRUE(aligned_to(p, 64));
    delete[] p;
  });
  once([] {
    void* volatile p = ::operator new (100, std::align_val_t{256}, std::nothrow);
    EXPECT_TRUE(aligned_to(p, 256));
    ::operator delete (p, std::align_val_t{256}, std::nothrow);
  });
  once([] {
    void* volatile p = ::operator new[](0, std::align_val_t{128}, std::nothrow);
    EXPECT_NE(p, nullptr);
    ::operator delete[](p, std::align_val_t{128}, std::nothrow);
  });
  once([] { std::vector<int> v(100); });
  once([] { std::string s(200, 'x'); });
}

TEST(AllocationCounter, TooLargeANewThrowsOrReturnsNull) {
  // A sanitizer's allocator reports such a request as an error and stops the process.
  if (KATA_SANITIZED_BUILD) GTEST_SKIP() << "sanitizer build: its allocator aborts on this size";
  const std::size_t huge = static_cast<std::size_t>(-1) / 2;
  EXPECT_THROW(
      {
        void* volatile p = ::operator new(huge);
        ::operator delete(p);
      },
      std::bad_alloc);
  void* volatile p = ::operator new(huge, std::nothrow);
  EXPECT_EQ(p, nullptr);
}

TEST(AllocationCounter, EveryMallocFormCountsOnceWhereMallocIsCounted) {
  const std::uint64_t expected = malloc_counted() ? 1u : 0u;
  const auto once = [&](auto&& f) {
    const AllocationCounts c = counts_of(f);
    EXPECT_EQ(c.malloc_family, expected);
    EXPECT_EQ(c.operator_new, 0u);
  };
  once([] {
    void* volatile p = std::malloc(10);
    std::free(p);
  });
  once([] {
    auto* volatile p = static_cast<unsigned char*>(std::calloc(4, 4));
    for (int i = 0; i < 16; ++i) EXPECT_EQ(p[i], 0);
    std::free(p);
  });
  void* kept = std::malloc(8);
  std::memcpy(kept, "kata", 5);
  once([&] { kept = std::realloc(kept, 1000); });
  EXPECT_STREQ(static_cast<const char*>(kept), "kata");
  std::free(kept);
  once([] {
    void* volatile p = std::aligned_alloc(64, 128);
    EXPECT_TRUE(aligned_to(p, 64));
    std::free(p);
  });
  once([] {
    void* volatile p = memalign(32, 10);
    EXPECT_TRUE(aligned_to(p, 32));
    std::free(p);
  });
  once([] {
    void* p = nullptr;
    EXPECT_EQ(posix_memalign(&p, 128, 10), 0);
    EXPECT_TRUE(aligned_to(p, 128));
    std::free(p);
  });
  // Our posix_memalign keeps the contract (EINVAL); a sanitizer's aborts the process on
  // a bad alignment instead, so the case is ours to check only where we count malloc.
  if (malloc_counted()) {
    once([] {
      void* p = nullptr;
      EXPECT_EQ(posix_memalign(&p, 3, 10), EINVAL);
      EXPECT_EQ(p, nullptr);
    });
  }
  const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  once([&] {
    void* volatile p = valloc(10);
    EXPECT_TRUE(aligned_to(p, page));
    std::free(p);
  });
  once([&] {
    void* volatile p = pvalloc(10);
    EXPECT_TRUE(aligned_to(p, page));
    std::free(p);
  });
  // A C library's own allocation: strdup calls malloc inside glibc.
  once([] {
    char* volatile p = strdup("a string");
    std::free(p);
  });
  // free is no allocation.
  void* p = std::malloc(10);
  EXPECT_EQ(counts_of([&] { std::free(p); }).total(), 0u);
}

TEST(AllocationCounter, SwitchedOffCountsNothing) {
  ASSERT_FALSE(thread_allocation_counting());
  const AllocationCounts before = allocation_counts();
  int* volatile p = new int(1);
  delete p;
  void* volatile q = std::malloc(10);
  std::free(q);
  EXPECT_EQ((allocation_counts() - before).total(), 0u);
}

TEST(AllocationCounter, TheThreadSwitchCountsTheCallingThreadAlone) {
  test::expect_thread_switch_ignores_other_threads();
}

TEST(AllocationCounter, AScopeRestoresTheSwitchItFound) {
  {
    const AllocationCountScope outer(Threads::kCalling);
    { const AllocationCountScope inner(Threads::kCalling); }
    EXPECT_TRUE(thread_allocation_counting());
    int* volatile p = new int(1);
    delete p;
    EXPECT_EQ(outer.counts().operator_new, 1u);
  }
  EXPECT_FALSE(thread_allocation_counting());
  set_allocation_counting(true);
  { const AllocationCountScope inner(Threads::kEvery); }
  const AllocationCounts before = allocation_counts();
  int* volatile p = new int(1);
  delete p;
  set_allocation_counting(false);
  EXPECT_EQ((allocation_counts() - before).operator_new, 1u) << "still on after the inner scope";
}

TEST(AllocationCounter, ResetZeroesTheCounts) {
  set_thread_allocation_counting(true);
  int* volatile p = new int(1);
  delete p;
  set_thread_allocation_counting(false);
  EXPECT_GE(allocation_count(), 1u);
  reset_allocation_count();
  EXPECT_EQ(allocation_count(), 0u);
  EXPECT_EQ(allocation_counts().malloc_family, 0u);
}

}  // namespace
}  // namespace kata
