#include "engine/protocol/link_log.hpp"

#include <array>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <mutex>

namespace kata {

namespace {

// A bounded multi-producer queue after Dmitry Vyukov's: each slot's sequence says
// whose turn it is, so producers on any thread claim a slot with one compare-exchange
// and never wait for each other or for the reader. One reader at a time (the mutex is
// the drainers' only: producers never take it).
struct Slot {
  std::atomic<std::uint64_t> sequence{0};
  char text[kLinkLogLineBytes];
};

struct Ring {
  Ring() {
    for (std::uint64_t i = 0; i < kLinkLogSlots; ++i) slots[i].sequence.store(i, std::memory_order_relaxed);
  }
  std::array<Slot, kLinkLogSlots> slots;
  alignas(64) std::atomic<std::uint64_t> write_position{0};
  alignas(64) std::uint64_t read_position = 0;  // the drainer's, under drain_mutex
  std::atomic<std::uint64_t> lost{0};
  std::uint64_t lost_reported = 0;  // the drainer's
  std::mutex drain_mutex;
  std::atomic<bool> deferred{false};
};

Ring& ring() {
  static Ring instance;  // constructed before the engine's threads start (defer_link_log)
  return instance;
}

bool enqueue(Ring& r, const char* line) noexcept {
  std::uint64_t position = r.write_position.load(std::memory_order_relaxed);
  for (;;) {
    Slot& slot = r.slots[position % kLinkLogSlots];
    const std::uint64_t sequence = slot.sequence.load(std::memory_order_acquire);
    if (sequence == position) {
      if (r.write_position.compare_exchange_weak(position, position + 1, std::memory_order_relaxed)) {
        std::strncpy(slot.text, line, kLinkLogLineBytes - 1);
        slot.text[kLinkLogLineBytes - 1] = '\0';
        slot.sequence.store(position + 1, std::memory_order_release);
        return true;
      }
    } else if (sequence < position) {
      return false;  // the slot still holds a line a lap behind: the ring is full
    } else {
      position = r.write_position.load(std::memory_order_relaxed);
    }
  }
}

}  // namespace

void log_link_to_stderr(const char* line) noexcept {
  Ring& r = ring();
  if (r.deferred.load(std::memory_order_acquire)) {
    if (!enqueue(r, line)) r.lost.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  std::fprintf(stderr, "%s\n", line);
}

void defer_link_log(bool deferred) noexcept {
  ring().deferred.store(deferred, std::memory_order_release);
  if (!deferred) drain_link_log();  // what waits; new lines are written at once from now
}

void drain_link_log() noexcept {
  Ring& r = ring();
  const std::lock_guard lock(r.drain_mutex);
  for (;;) {
    Slot& slot = r.slots[r.read_position % kLinkLogSlots];
    if (slot.sequence.load(std::memory_order_acquire) != r.read_position + 1) break;
    std::fprintf(stderr, "%s\n", slot.text);
    slot.sequence.store(r.read_position + kLinkLogSlots, std::memory_order_release);
    ++r.read_position;
  }
  const std::uint64_t lost = r.lost.load(std::memory_order_relaxed);
  if (lost != r.lost_reported) {
    std::fprintf(stderr, "kata: %llu link log line(s) lost to a full log ring\n",
                 static_cast<unsigned long long>(lost - r.lost_reported));
    r.lost_reported = lost;
  }
}

std::uint64_t link_log_lines_lost() noexcept { return ring().lost.load(std::memory_order_relaxed); }

}  // namespace kata
