#include "tools/kata/allocation_counter.hpp"

#include "engine/core/build_info.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>  // also defines __GLIBC__ on glibc

namespace {
std::atomic<bool> g_counting{false};
std::atomic<std::uint64_t> g_count{0};
// initial-exec: the executable's static TLS block, read without __tls_get_addr (which
// may itself allocate) from inside malloc.
[[gnu::tls_model("initial-exec")]] thread_local bool t_counting = false;

inline void note_allocation() noexcept {
  if (g_counting.load(std::memory_order_relaxed) || t_counting) g_count.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if defined(__GLIBC__) && !KATA_SANITIZED_BUILD
#define KATA_COUNTS_ALLOCATIONS 1
// glibc's own entry points: the interposed functions below forward to them, so the
// allocator stays glibc's (free, malloc_usable_size and the rest need no replacing).
extern "C" {
void* __libc_malloc(std::size_t size) noexcept;
void* __libc_calloc(std::size_t count, std::size_t size) noexcept;
void* __libc_realloc(void* pointer, std::size_t size) noexcept;
void* __libc_memalign(std::size_t alignment, std::size_t size) noexcept;

void* malloc(std::size_t size) noexcept {
  note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  note_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  note_allocation();
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  // posix_memalign's contract: a power of two, a multiple of sizeof(void*).
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}
#endif

namespace kata::cli {

bool allocation_counting_available() noexcept {
#ifdef KATA_COUNTS_ALLOCATIONS
  return true;
#else
  return false;
#endif
}
void set_allocation_counting(bool on) noexcept { g_counting.store(on, std::memory_order_relaxed); }
void set_thread_allocation_counting(bool on) noexcept { t_counting = on; }
std::uint64_t allocation_count() noexcept { return g_count.load(std::memory_order_relaxed); }
void reset_allocation_count() noexcept { g_count.store(0, std::memory_order_relaxed); }

}  // namespace kata::cli
