#include "tools/instrument/allocation_counter.hpp"

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>  // also defines __GLIBC__ on glibc
#include <new>
#include <utility>

#include "engine/core/build_info.hpp"

namespace {

std::atomic<bool> g_counting{false};
std::atomic<std::uint64_t> g_operator_new{0};
std::atomic<std::uint64_t> g_malloc_family{0};
// initial-exec: the executable's static TLS block, read without __tls_get_addr (which
// may itself allocate) from inside malloc.
[[gnu::tls_model("initial-exec")]] thread_local bool t_counting = false;

inline bool counting() noexcept { return t_counting || g_counting.load(std::memory_order_relaxed); }

}  // namespace

// ---- The C allocator: glibc exports its own implementation under __libc_*, so the
// functions below count and forward, and the allocator stays glibc's.
#if defined(__GLIBC__) && !KATA_SANITIZED_BUILD
#define KATA_COUNTS_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t size) noexcept;
void* __libc_calloc(std::size_t count, std::size_t size) noexcept;
void* __libc_realloc(void* pointer, std::size_t size) noexcept;
void* __libc_memalign(std::size_t alignment, std::size_t size) noexcept;
void* __libc_valloc(std::size_t size) noexcept;
void* __libc_pvalloc(std::size_t size) noexcept;
void __libc_free(void* pointer) noexcept;
}

namespace {
inline void note_malloc() noexcept {
  if (counting()) g_malloc_family.fetch_add(1, std::memory_order_relaxed);
}
// operator new's memory, from beneath the counted malloc (a `new` counts once).
void* raw_allocate(std::size_t size) noexcept { return __libc_malloc(size); }
void* raw_allocate_aligned(std::size_t alignment, std::size_t size) noexcept {
  return __libc_memalign(alignment, size);
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) noexcept {
  note_malloc();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  note_malloc();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  note_malloc();
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  note_malloc();
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  note_malloc();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  note_malloc();
  // posix_memalign's contract: a power of two, a multiple of sizeof(void*).
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* valloc(std::size_t size) noexcept {
  note_malloc();
  return __libc_valloc(size);
}
void* pvalloc(std::size_t size) noexcept {
  note_malloc();
  return __libc_pvalloc(size);
}
void free(void* pointer) noexcept { __libc_free(pointer); }
}
#else
#define KATA_COUNTS_MALLOC 0
namespace {
// The sanitizer's (or the platform's) allocator, not counted here.
void* raw_allocate(std::size_t size) noexcept { return std::malloc(size); }
void* raw_allocate_aligned(std::size_t alignment, std::size_t size) noexcept {
  // aligned_alloc wants a size that is a multiple of the alignment.
  return std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
}
}  // namespace
#endif

// ---- Every replaceable global operator new and delete.
namespace {
inline void note_operator_new() noexcept {
  if (counting()) g_operator_new.fetch_add(1, std::memory_order_relaxed);
}
void* counted_new(std::size_t size) noexcept {
  note_operator_new();
  return raw_allocate(size == 0 ? 1 : size);
}
void* counted_aligned_new(std::size_t size, std::align_val_t alignment) noexcept {
  note_operator_new();
  return raw_allocate_aligned(static_cast<std::size_t>(alignment), size == 0 ? 1 : size);
}
void* or_bad_alloc(void* p) {
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t size) { return or_bad_alloc(counted_new(size)); }
void* operator new[](std::size_t size) { return or_bad_alloc(counted_new(size)); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return counted_new(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return counted_new(size); }
void* operator new(std::size_t size, std::align_val_t alignment) {
  return or_bad_alloc(counted_aligned_new(size, alignment));
}
void* operator new[](std::size_t size, std::align_val_t alignment) {
  return or_bad_alloc(counted_aligned_new(size, alignment));
}
void* operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  return counted_aligned_new(size, alignment);
}
void* operator new[](std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  return counted_aligned_new(size, alignment);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace kata {

bool malloc_counted() noexcept { return KATA_COUNTS_MALLOC != 0; }
void set_allocation_counting(bool on) noexcept { g_counting.store(on, std::memory_order_relaxed); }
void set_thread_allocation_counting(bool on) noexcept { t_counting = on; }
bool thread_allocation_counting() noexcept { return t_counting; }
AllocationCounts allocation_counts() noexcept {
  return {g_operator_new.load(std::memory_order_relaxed), g_malloc_family.load(std::memory_order_relaxed)};
}
std::uint64_t allocation_count() noexcept { return allocation_counts().total(); }
void reset_allocation_count() noexcept {
  g_operator_new.store(0, std::memory_order_relaxed);
  g_malloc_family.store(0, std::memory_order_relaxed);
}

AllocationCountScope::AllocationCountScope(Threads threads) noexcept
    : threads_(threads),
      was_on_(threads == Threads::kEvery ? g_counting.exchange(true, std::memory_order_relaxed)
                                         : std::exchange(t_counting, true)),
      start_(allocation_counts()) {}

AllocationCountScope::~AllocationCountScope() {
  if (threads_ == Threads::kEvery) {
    g_counting.store(was_on_, std::memory_order_relaxed);
  } else {
    t_counting = was_on_;
  }
}

}  // namespace kata
