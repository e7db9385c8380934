#pragma once
// Counts heap allocations made while counting is on, so that `kata eval` can report how
// many the frame step made (the engine's rule: none after start). The kata binary (and
// any binary linking kata_eval) interposes glibc's malloc family: every allocation of
// the process goes through malloc there (operator new, Eigen, C code), so counting
// malloc sees them all. Counting costs one relaxed atomic load per allocation.
//
// Available only on glibc without a sanitizer (a sanitizer interposes malloc itself);
// elsewhere allocation_counting_available() is false and the count stays 0.
#include <cstdint>

namespace kata::cli {

bool allocation_counting_available() noexcept;
// Counting on/off for every thread; the count accumulates until reset.
void set_allocation_counting(bool on) noexcept;
// Counting on/off for the calling thread alone (whatever the switch above says): a test
// proves that one thread (the control thread) allocates nothing while others (a trainer)
// may. Same count as above.
void set_thread_allocation_counting(bool on) noexcept;
std::uint64_t allocation_count() noexcept;
void reset_allocation_count() noexcept;

}  // namespace kata::cli
