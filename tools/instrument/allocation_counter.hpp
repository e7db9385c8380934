#pragma once
// The process's heap allocation counter: the one way kata counts allocations, for
// `kata eval` and `kata bench` (the engine's rule: none after start) and for every test
// that proves a frame path allocates nothing.
//
// Linking it (target kata::allocation_counter, a static library of one object) replaces
// the allocator entry points of the whole process. The switches and counts below live in
// the same object as the replacement, so a binary that calls them always carries it
// (tests/support/allocation_self_check.hpp proves it in each counting binary). Counted:
//  - every replaceable global operator new (plain, array, aligned, nothrow), in every
//    build, sanitizers included;
//  - with glibc and no sanitizer (malloc_counted()): also malloc, calloc, realloc,
//    reallocarray (via realloc), aligned_alloc, memalign, posix_memalign, valloc and
//    pvalloc, so the count covers every heap allocation of the process: C libraries,
//    Eigen's aligned malloc, libstdc++ internals. Under a sanitizer its runtime owns
//    malloc; there only operator new is counted.
// A `new` counts once (operator new takes its memory from beneath the counted malloc);
// every realloc call counts, whatever it does; frees are not counted. The memory comes
// from glibc's allocator (or the sanitizer's), so free and malloc_usable_size keep
// working on it.
//
// Counting costs one relaxed atomic load and a thread-local read per allocation. It is
// off until switched on, for every thread or for the calling thread alone. The
// replacement lives in its own translation unit so that the compiler never inlines it
// into a caller (GCC would then misreport new/delete pairs). Every function here is
// noexcept, lock-free and allocation-free: safe on the frame path and in any thread.
#include <cstdint>

namespace kata {

// True where the malloc family is counted too (glibc, no sanitizer): a count of 0 then
// means no heap allocation at all. False: only operator new is counted.
bool malloc_counted() noexcept;

// Counting on/off for every thread; the counts accumulate until reset.
void set_allocation_counting(bool on) noexcept;
// Counting on/off for the calling thread alone (whatever the switch above says): a test
// proves that one thread (the control thread) allocates nothing while others (a trainer)
// may. The same counts as above.
void set_thread_allocation_counting(bool on) noexcept;
bool thread_allocation_counting() noexcept;

struct AllocationCounts {
  std::uint64_t operator_new = 0;   // calls of a global operator new
  std::uint64_t malloc_family = 0;  // calls of malloc and its kin; 0 unless malloc_counted()
  std::uint64_t total() const noexcept { return operator_new + malloc_family; }
  AllocationCounts operator-(const AllocationCounts& earlier) const noexcept {
    return {operator_new - earlier.operator_new, malloc_family - earlier.malloc_family};
  }
  AllocationCounts& operator+=(const AllocationCounts& more) noexcept {
    operator_new += more.operator_new;
    malloc_family += more.malloc_family;
    return *this;
  }
};
AllocationCounts allocation_counts() noexcept;
// allocation_counts().total().
std::uint64_t allocation_count() noexcept;
void reset_allocation_count() noexcept;

// Counts while alive: switches counting on (for every thread, or for the calling thread
// only) and restores the switch as it found it; counts() are the allocations since
// construction. Do not reset the count while one is alive.
class AllocationCountScope {
 public:
  enum class Threads { kEvery, kCalling };
  explicit AllocationCountScope(Threads threads = Threads::kEvery) noexcept;
  ~AllocationCountScope();
  AllocationCountScope(const AllocationCountScope&) = delete;
  AllocationCountScope& operator=(const AllocationCountScope&) = delete;

  AllocationCounts counts() const noexcept { return allocation_counts() - start_; }
  std::uint64_t allocations() const noexcept { return counts().total(); }

 private:
  Threads threads_;
  bool was_on_;
  AllocationCounts start_;
};

}  // namespace kata
