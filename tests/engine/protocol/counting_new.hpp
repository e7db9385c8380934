#pragma once
// A heap allocation counter for the test binaries that link counting_new.cpp (it replaces
// the global operator new): a test reads it before and after the frame-path code under
// test, which must make no allocation. The replacement lives in its own source so the
// compiler never inlines it into a caller (GCC would then misreport new/delete pairs).
#include <cstdint>

namespace kata::test {

// Allocations through operator new since the process started. Any thread.
std::uint64_t heap_allocations() noexcept;

}  // namespace kata::test
