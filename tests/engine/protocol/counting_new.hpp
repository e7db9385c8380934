#pragma once
// Replaces the global operator new of the test binary that includes this header (in
// exactly one of its sources) so a test can count heap allocations between two points:
// the frame-path code under test must make none.
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace kata::test {
inline std::atomic<std::uint64_t> g_heap_allocations{0};
inline std::uint64_t heap_allocations() { return g_heap_allocations.load(std::memory_order_relaxed); }
}  // namespace kata::test

void* operator new(std::size_t size) {
  kata::test::g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
