#pragma once
// How a link adapter (hal/net, hal/serial) reports a fault: one line per kind of fault,
// the first time it happens (counters carry the rest). A plain function pointer, so an
// adapter can hold it without allocating; tests install one that records the lines.
#include <cstddef>
#include <cstdint>

namespace kata {

using LinkLogFn = void (*)(const char* line) noexcept;

// Writes the line and a newline to stderr; while deferred (below), queues it instead.
void log_link_to_stderr(const char* line) noexcept;

// While the engine's threads run, the default log must not write from them: stderr's
// lock is shared with the status lines of other threads (no priority inheritance) and a
// write blocks while the terminal or the journal's pipe is full. Deferred, a line is
// copied into a fixed ring (kLinkLogSlots lines of kLinkLogLineBytes, cut to fit) and
// the call returns at once, lock-free and without allocating; a line that finds the
// ring full is counted as lost. drain_link_log() writes what waits, oldest first, and
// then how many were lost (kata run's housekeeping thread, every 50 ms, and once after
// the threads end).
inline constexpr std::size_t kLinkLogSlots = 32;
inline constexpr std::size_t kLinkLogLineBytes = 256;
void defer_link_log(bool deferred) noexcept;
void drain_link_log() noexcept;
// Lines lost to a full ring since the start (for tests and the final report).
std::uint64_t link_log_lines_lost() noexcept;

}  // namespace kata
