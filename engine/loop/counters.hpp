#pragma once
// Counts that one thread writes and any thread reads (stats lines, health, status): the
// one mechanism for them in the loop, the adapters and the kiosk.
//
// One writer per count, so a relaxed load and store suffice: no read-modify-write (a
// locked add costs tens of ns and buys nothing when no other thread writes), and a
// reader sees each count whole, though two counts read one after the other may be a
// period apart. A block of counts is aligned to its own cache line, so that counts of
// two writing threads never share one (false sharing would make each writer's store a
// cache miss for the other): give each writing thread its own block.
//
// Nothing here allocates, throws or locks: it runs on the frame path.
#include <array>
#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace kata {

inline constexpr std::size_t kCacheLineBytes = 64;

// +by on a count whose only writer is the caller's thread.
inline void bump_relaxed(std::atomic<std::uint64_t>& count, std::uint64_t by = 1) noexcept {
  count.store(count.load(std::memory_order_relaxed) + by, std::memory_order_relaxed);
}

// The live counts of one writer, shaped like `Counts`, a plain struct of std::uint64_t
// fields that readers get as a snapshot:
//   struct SinkCounters { std::uint64_t packets = 0, failures = 0; };
//   CountsOf<SinkCounters> counts_;
//   counts_.bump(&SinkCounters::packets);       // the writer
//   SinkCounters now = counts_.snapshot();      // any reader
template <class Counts>
class alignas(kCacheLineBytes) CountsOf {
  static_assert(std::is_trivially_copyable_v<Counts> && sizeof(Counts) % sizeof(std::uint64_t) == 0,
                "Counts must be a plain struct of std::uint64_t fields");
  static constexpr std::size_t kSlots = sizeof(Counts) / sizeof(std::uint64_t);

 public:
  using Field = std::uint64_t Counts::*;

  void bump(Field field, std::uint64_t by = 1) noexcept { bump_relaxed(slots_[index(field)], by); }
  void store(Field field, std::uint64_t value) noexcept {
    slots_[index(field)].store(value, std::memory_order_relaxed);
  }
  std::uint64_t load(Field field) const noexcept { return slots_[index(field)].load(std::memory_order_relaxed); }

  Counts snapshot() const noexcept {
    std::array<std::uint64_t, kSlots> values{};
    for (std::size_t i = 0; i < kSlots; ++i) values[i] = slots_[i].load(std::memory_order_relaxed);
    return std::bit_cast<Counts>(values);
  }

 private:
  // The field's place in Counts (all fields are 8 bytes wide, so there is no padding).
  static std::size_t index(Field field) noexcept {
    static constexpr Counts kProbe{};
    const auto* base = reinterpret_cast<const unsigned char*>(&kProbe);
    const auto* at = reinterpret_cast<const unsigned char*>(&(kProbe.*field));
    return static_cast<std::size_t>(at - base) / sizeof(std::uint64_t);
  }

  std::array<std::atomic<std::uint64_t>, kSlots> slots_{};
};

}  // namespace kata
