#pragma once
// Real-time setup in one place: memory locking and prefaulting, and the table of the
// engine's threads (scheduling priority, stack, CPU) that the thread launcher applies.
// Nothing here is fatal: what the system refuses (no root or CAP_SYS_NICE/CAP_IPC_LOCK,
// no such CPU, a sanitizer build) is collected in a RealtimeReport, which the caller
// logs once (summary()) before running anyway with whatever was granted.
// All of it is start-up code: it may allocate; nothing here runs per frame.
#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <pthread.h>

namespace kata {

// What was not granted, one entry per refusal, each saying what and why.
struct RealtimeReport {
  std::vector<std::string> shortfalls;

  bool fully_granted() const noexcept { return shortfalls.empty(); }
  void merge(const RealtimeReport& other);
  // One log line: "real-time: all granted" or "real-time: running without: a; b; ...".
  std::string summary() const;
};

// The engine's threads, in the order of kThreadTable.
enum class ThreadRole : std::size_t {
  kAcquisition = 0,
  kControl,
  kOutput,
  kHousekeeping,
  kTraining,
  kControlPort,
  kSinkWriter,
  kSourceOpener,
};

struct ThreadSpec {
  const char* name;         // thread name as ps/top show it (at most 15 characters)
  int fifo_priority;        // 1..99: SCHED_FIFO at that priority; 0: the normal scheduler
  std::size_t stack_bytes;  // the thread's stack, reserved and prefaulted at start
  int cpu;                  // the CPU to pin the thread to; -1: any CPU
};

// THE table. Acquisition is highest: it timestamps frames on arrival and must drain the
// device before its buffers overflow; control runs the 30 Hz deadline loop; output
// writes the packet control produced; housekeeping (stats, logs) never competes with
// them. The kiosk adds two threads on the normal scheduler, so neither can hold off
// the real-time ones: training (a visitor's tables, tens of ms of allocating work per
// session) and the control port (signed control datagrams; it sleeps in ppoll on its
// socket, and a flood costs only it). A sink that may block (the WebSocket server's
// writes to browsers, engine/loop/sink_fanout.hpp) has a writer thread of its own, also
// on the normal scheduler: a stalled browser holds only it. So does the opener of a
// source absent at start (tools/run/deferred_source.hpp: a handshake that blocks). Priorities stay below 99 so kernel threads that run at 99 (watchdogs,
// migration) keep precedence. No pinning by default: a kiosk with cores to spare pins
// the three real-time threads off CPU 0, where interrupts tend to land.
inline constexpr std::array<ThreadSpec, 8> kThreadTable{{
    {"kata-acquire", 80, 256 * 1024, -1},
    {"kata-control", 70, 512 * 1024, -1},
    {"kata-output", 60, 256 * 1024, -1},
    {"kata-housekeep", 0, 256 * 1024, -1},
    {"kata-train", 0, 2 * 1024 * 1024, -1},
    {"kata-ctlport", 0, 256 * 1024, -1},
    {"kata-sinkwrite", 0, 256 * 1024, -1},
    {"kata-srcopen", 0, 1024 * 1024, -1},
}};

inline const ThreadSpec& thread_spec(ThreadRole role) { return kThreadTable[static_cast<std::size_t>(role)]; }

// mlockall(MCL_CURRENT | MCL_FUTURE), heap kept by malloc after free (no trimming, no
// per-allocation mmap) and prefaulted by heap_prefault_bytes, and the calling thread's
// stack prefaulted by stack_prefault_bytes. Call once at start-up, after the big
// buffers are allocated and before the threads start. In a sanitizer build it does not
// lock (the sanitizer's shadow memory is terabytes of reserved address space) and says so.
RealtimeReport lock_and_prefault_memory(std::size_t stack_prefault_bytes, std::size_t heap_prefault_bytes);

// Touches every page of a buffer the caller allocated at load time (frame rings,
// tables), reading and writing back each page's first byte, so its contents stay as
// they are while the pages become resident (and locked, after mlockall MCL_FUTURE or
// MCL_CURRENT). Call after lock_and_prefault_memory; not from the frame path.
void prefault_buffer(void* data, std::size_t bytes) noexcept;

// A PM QoS request, held while the object lives: no CPU enters an idle state that takes
// longer than max_latency_us to leave (/dev/cpu_dma_latency, written once and kept
// open; closing it withdraws the request). What cyclictest does by default, with 0:
// a thread woken by its timer then finds its CPU awake, at the price of the power the
// deeper idle states save. Start-up only.
class CpuLatencyRequest {
 public:
  CpuLatencyRequest() = default;
  // A refusal (no such device, no permission: it needs root) goes into *report.
  CpuLatencyRequest(int max_latency_us, RealtimeReport& report);
  ~CpuLatencyRequest();
  CpuLatencyRequest(CpuLatencyRequest&& other) noexcept;
  CpuLatencyRequest& operator=(CpuLatencyRequest&& other) noexcept;
  CpuLatencyRequest(const CpuLatencyRequest&) = delete;
  CpuLatencyRequest& operator=(const CpuLatencyRequest&) = delete;

  bool held() const noexcept { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

// Applies spec's scheduling (SCHED_FIFO priority or the normal scheduler), CPU affinity
// and name to the calling thread, and prefaults stack_prefault_bytes of its stack (at
// most what the thread's stack has left, less 32 KiB).
RealtimeReport apply_thread_spec_to_current_thread(const ThreadSpec& spec, std::size_t stack_prefault_bytes);

// A thread started from a table row: a stack of spec.stack_bytes (at least 64 KiB),
// then spec applied inside the new thread, its stack prefaulted down to 32 KiB above
// the end of the mapping (glibc's thread-local storage lives in the same mapping),
// then body runs. start() returns once the settings are
// applied, so report() is complete by then. Joins on destruction if still joinable.
class RealtimeThread {
 public:
  RealtimeThread() = default;
  ~RealtimeThread();
  RealtimeThread(RealtimeThread&& other) noexcept;
  RealtimeThread& operator=(RealtimeThread&& other) noexcept;
  RealtimeThread(const RealtimeThread&) = delete;
  RealtimeThread& operator=(const RealtimeThread&) = delete;

  // Throws std::system_error when no thread can be created at all (not for refused
  // real-time settings: those go into report()).
  static RealtimeThread start(const ThreadSpec& spec, std::function<void()> body);

  const RealtimeReport& report() const noexcept { return report_; }
  bool joinable() const noexcept { return started_; }
  void join();

 private:
  pthread_t handle_{};
  bool started_ = false;
  RealtimeReport report_;
};

}  // namespace kata
