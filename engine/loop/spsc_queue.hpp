#pragma once
// A bounded lock-free queue between exactly one producer thread and one consumer
// thread: one per thread edge of the run-time loop (acquisition -> control -> output).
//
// What a caller may rely on:
// - Capacity is fixed at construction and may be any value >= 1 (it need not be a power
//   of two: indices wrap by comparison, not by a mask). Storage is allocated once, in the
//   constructor; push and pop never allocate, lock, block or make a system call.
// - try_push / try_emplace and push_or_drop_newest are called from the producer thread
//   only; try_pop and pop_latest from the consumer thread only; counters(), capacity()
//   and size_approx() from any thread.
// - Elements are constructed in their slot on push and destroyed on pop (or when the
//   queue is destroyed), so a queue never holds default-constructed values.
// - Drop policies are explicit and counted: push_or_drop_newest rejects the new element
//   when full (drop-newest); pop_latest hands the consumer only the newest element and
//   discards the older ones (latest-value semantics for a loop that wants the newest
//   frame). Plain try_push/try_pop count nothing but pushes and pops.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "engine/loop/counters.hpp"

namespace kata {

struct SpscCounters {
  std::uint64_t pushed = 0;          // elements accepted by the queue
  std::uint64_t popped = 0;          // elements handed to the consumer
  std::uint64_t dropped_newest = 0;  // pushes rejected because the queue was full
  std::uint64_t superseded = 0;      // older elements discarded by pop_latest
};

template <typename T>
class SpscQueue {
 public:
  // Allocates room for `capacity` elements (throws std::invalid_argument for 0 and
  // std::bad_alloc when memory is short: construction is load time).
  explicit SpscQueue(std::size_t capacity) : slot_count_(capacity + 1) {
    // One slot stays empty so that a full queue (write one behind read) differs from an
    // empty one (write == read) without a shared element count.
    if (capacity == 0) throw std::invalid_argument("SpscQueue: capacity must be at least 1");
    if (capacity > kMaxCapacity) throw std::invalid_argument("SpscQueue: capacity too large");
    // Whole cache lines, so no other heap object shares the first or last slot's line.
    const std::size_t bytes = (sizeof(T) * slot_count_ + kCacheLineBytes - 1) / kCacheLineBytes * kCacheLineBytes;
    slots_ = static_cast<T*>(::operator new (bytes, std::align_val_t{kSlotAlignment}));
  }

  ~SpscQueue() {
    destroy_remaining();
    ::operator delete (slots_, std::align_val_t{kSlotAlignment});
  }

  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  std::size_t capacity() const noexcept { return slot_count_ - 1; }

  // Producer: constructs an element from args in the next free slot. False when full
  // (nothing is constructed then).
  template <typename... Args>
  [[nodiscard]] bool try_emplace(Args&&... args) noexcept(std::is_nothrow_constructible_v<T, Args&&...>) {
    const std::size_t write = write_index_.load(std::memory_order_relaxed);
    const std::size_t next = increment(write);
    if (next == cached_read_index_) {
      // Looks full: only now pay for the acquire load of the consumer's index.
      cached_read_index_ = read_index_.load(std::memory_order_acquire);
      if (next == cached_read_index_) return false;
    }
    ::new (static_cast<void*>(slots_ + write)) T(std::forward<Args>(args)...);
    write_index_.store(next, std::memory_order_release);
    bump_relaxed(pushed_);
    return true;
  }

  [[nodiscard]] bool try_push(const T& value) noexcept(std::is_nothrow_copy_constructible_v<T>) {
    return try_emplace(value);
  }
  [[nodiscard]] bool try_push(T&& value) noexcept(std::is_nothrow_move_constructible_v<T>) {
    return try_emplace(std::move(value));
  }

  // Producer, drop-newest policy: like try_push, but a rejected element is counted in
  // counters().dropped_newest. The result says whether it was queued.
  bool push_or_drop_newest(const T& value) noexcept(std::is_nothrow_copy_constructible_v<T>) {
    if (try_emplace(value)) return true;
    bump_relaxed(dropped_newest_);
    return false;
  }

  // Consumer: moves the oldest element into `out`. False when empty (out untouched).
  [[nodiscard]] bool try_pop(T& out) noexcept(std::is_nothrow_move_assignable_v<T>) {
    const std::size_t read = read_index_.load(std::memory_order_relaxed);
    if (read == cached_write_index_) {
      cached_write_index_ = write_index_.load(std::memory_order_acquire);
      if (read == cached_write_index_) return false;
    }
    out = std::move(slots_[read]);
    slots_[read].~T();
    read_index_.store(increment(read), std::memory_order_release);
    bump_relaxed(popped_);
    return true;
  }

  // Consumer, latest-value policy: moves the newest element present into `out` and
  // destroys the older ones, counting them in counters().superseded. False when empty.
  // Elements the producer pushes while this runs stay queued for the next call.
  bool pop_latest(T& out) noexcept(std::is_nothrow_move_assignable_v<T>) {
    std::size_t read = read_index_.load(std::memory_order_relaxed);
    cached_write_index_ = write_index_.load(std::memory_order_acquire);
    if (read == cached_write_index_) return false;
    std::uint64_t discarded = 0;
    for (std::size_t next = increment(read); next != cached_write_index_; next = increment(next)) {
      slots_[read].~T();
      read = next;
      ++discarded;
    }
    out = std::move(slots_[read]);
    slots_[read].~T();
    read_index_.store(increment(read), std::memory_order_release);
    bump_relaxed(popped_);
    if (discarded != 0) bump_relaxed(superseded_, discarded);
    return true;
  }

  // Elements queued at some instant during the call; exact only when both sides are idle.
  std::size_t size_approx() const noexcept {
    const std::size_t write = write_index_.load(std::memory_order_acquire);
    const std::size_t read = read_index_.load(std::memory_order_acquire);
    return write >= read ? write - read : write + slot_count_ - read;
  }
  bool empty_approx() const noexcept { return size_approx() == 0; }

  // Any thread; each figure is monotonically increasing.
  SpscCounters counters() const noexcept {
    return SpscCounters{pushed_.load(std::memory_order_relaxed), popped_.load(std::memory_order_relaxed),
                        dropped_newest_.load(std::memory_order_relaxed), superseded_.load(std::memory_order_relaxed)};
  }

 private:
  static constexpr std::size_t kSlotAlignment = alignof(T) > kCacheLineBytes ? alignof(T) : kCacheLineBytes;
  static constexpr std::size_t kMaxCapacity = (static_cast<std::size_t>(-1) / 2) / sizeof(T);

  std::size_t increment(std::size_t index) const noexcept {
    const std::size_t next = index + 1;
    return next == slot_count_ ? 0 : next;
  }

  void destroy_remaining() noexcept {
    std::size_t read = read_index_.load(std::memory_order_relaxed);
    const std::size_t write = write_index_.load(std::memory_order_relaxed);
    for (; read != write; read = increment(read)) slots_[read].~T();
  }

  // Read by both sides, written by neither after construction.
  const std::size_t slot_count_;
  T* slots_ = nullptr;

  // Producer's line: its index, its cached view of the consumer's, its counters.
  alignas(kCacheLineBytes) std::atomic<std::size_t> write_index_{0};
  std::size_t cached_read_index_ = 0;
  std::atomic<std::uint64_t> pushed_{0};
  std::atomic<std::uint64_t> dropped_newest_{0};

  // Consumer's line.
  alignas(kCacheLineBytes) std::atomic<std::size_t> read_index_{0};
  std::size_t cached_write_index_ = 0;
  std::atomic<std::uint64_t> popped_{0};
  std::atomic<std::uint64_t> superseded_{0};
};

}  // namespace kata
