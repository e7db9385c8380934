#include "platform/linux/realtime.hpp"

#include "engine/core/build_info.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <future>
#include <memory>
#include <system_error>
#include <utility>

#include <fcntl.h>
#include <malloc.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

namespace kata {

namespace {

std::string errno_text(int error) { return std::strerror(error); }

constexpr std::size_t kStackChunkBytes = 4096;
// A launched thread's stack is at least this big (PTHREAD_STACK_MIN, 16 KiB, leaves no
// room for prefaulting), and this much above the end of a stack is never prefaulted.
constexpr std::size_t kMinimumStackBytes = 64 * 1024;
constexpr std::size_t kStackReserveBytes = 32 * 1024;

// Touches the stack below the caller down to the address `stop`, one page-sized frame
// per call, so that the pages are present (and, after mlockall, locked) before the loop
// needs them. The depth is measured on the frames' own addresses, not counted in
// chunks: a frame is bigger than its chunk (a sanitizer build adds red zones around
// it), and counting would run past the end of the stack.
[[gnu::noinline]] void prefault_stack(std::uintptr_t stop) {
  volatile unsigned char chunk[kStackChunkBytes];
  for (std::size_t i = 0; i < kStackChunkBytes; i += 64) chunk[i] = 0;
  const auto here = reinterpret_cast<std::uintptr_t>(&chunk[0]);
  if (here > stop + 2 * kStackChunkBytes) prefault_stack(stop);
  chunk[0] = chunk[kStackChunkBytes - 1];  // keeps the frame alive across the call
}

// The lowest address of the calling thread's stack mapping, 0 when unknown. glibc puts
// thread-local storage (large in a sanitizer build) inside the requested size, so the
// whole size is never ours to touch: the prefault stays above this.
std::uintptr_t stack_lowest_address() {
  pthread_attr_t attributes;
  if (pthread_getattr_np(pthread_self(), &attributes) != 0) return 0;
  void* lowest = nullptr;
  std::size_t size = 0;
  const int rc = pthread_attr_getstack(&attributes, &lowest, &size);
  pthread_attr_destroy(&attributes);
  return rc == 0 ? reinterpret_cast<std::uintptr_t>(lowest) : 0;
}

// Prefaults up to `wanted` bytes of the caller's stack, leaving kStackReserveBytes
// untouched above the end of the mapping.
void prefault_own_stack(std::size_t wanted) {
  const std::uintptr_t bottom = stack_lowest_address();
  if (bottom == 0) return;
  volatile char here_marker = 0;
  const auto here = reinterpret_cast<std::uintptr_t>(&here_marker);
  const std::uintptr_t floor = bottom + kStackReserveBytes;
  if (here <= floor) return;
  const std::uintptr_t stop = here - floor > wanted ? here - wanted : floor;
  prefault_stack(stop);
}

void prefault_heap(std::size_t bytes, RealtimeReport& report) {
  if (bytes == 0) return;
  // Freed memory stays with the process instead of going back to the kernel, so the
  // pages touched here serve later allocations without faulting.
  if (mallopt(M_TRIM_THRESHOLD, -1) == 0 || mallopt(M_MMAP_MAX, 0) == 0) {
    report.shortfalls.push_back("malloc tuning (mallopt) refused: the heap may be returned to the kernel");
  }
  auto* block = static_cast<volatile unsigned char*>(std::malloc(bytes));
  if (block == nullptr) {
    report.shortfalls.push_back("heap prefault: cannot allocate " + std::to_string(bytes) + " bytes");
    return;
  }
  const long page = sysconf(_SC_PAGESIZE);
  const std::size_t step = page > 0 ? static_cast<std::size_t>(page) : 4096;
  for (std::size_t i = 0; i < bytes; i += step) block[i] = 0;
  std::free(const_cast<unsigned char*>(block));
}

void apply_scheduling(const ThreadSpec& spec, RealtimeReport& report) {
  const std::string who = std::string(spec.name != nullptr ? spec.name : "thread");
  sched_param param{};
  int policy = SCHED_OTHER;
  if (spec.fifo_priority != 0) {
    policy = SCHED_FIFO;
    param.sched_priority = spec.fifo_priority;
  }
  const int rc = pthread_setschedparam(pthread_self(), policy, &param);
  if (rc != 0) {
    report.shortfalls.push_back(who + ": SCHED_FIFO priority " + std::to_string(spec.fifo_priority) + " (" +
                                errno_text(rc) + ")");
  }
}

void apply_affinity(const ThreadSpec& spec, RealtimeReport& report) {
  if (spec.cpu < 0) return;
  const std::string who = std::string(spec.name != nullptr ? spec.name : "thread");
  if (spec.cpu >= CPU_SETSIZE) {
    report.shortfalls.push_back(who + ": pinning to CPU " + std::to_string(spec.cpu) + " (beyond CPU_SETSIZE)");
    return;
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<unsigned>(spec.cpu), &set);
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
  if (rc != 0) {
    report.shortfalls.push_back(who + ": pinning to CPU " + std::to_string(spec.cpu) + " (" + errno_text(rc) + ")");
  }
}

void apply_name(const ThreadSpec& spec, RealtimeReport& report) {
  if (spec.name == nullptr) return;
  const int rc = pthread_setname_np(pthread_self(), spec.name);
  if (rc != 0) report.shortfalls.push_back(std::string(spec.name) + ": thread name (" + errno_text(rc) + ")");
}

// What the new thread receives: its settings, its body, and where to hand its report.
struct ThreadStart {
  ThreadSpec spec;
  std::function<void()> body;
  std::promise<RealtimeReport> applied;
};

extern "C" void* run_realtime_thread(void* argument) {
  std::unique_ptr<ThreadStart> start(static_cast<ThreadStart*>(argument));
  // As much of the stack as there is (prefault_own_stack keeps clear of its end).
  start->applied.set_value(apply_thread_spec_to_current_thread(start->spec, start->spec.stack_bytes));
  std::function<void()> body = std::move(start->body);
  start.reset();
  body();
  return nullptr;
}

}  // namespace

void RealtimeReport::merge(const RealtimeReport& other) {
  shortfalls.insert(shortfalls.end(), other.shortfalls.begin(), other.shortfalls.end());
}

std::string RealtimeReport::summary() const {
  if (shortfalls.empty()) return "real-time: all granted";
  std::string line = "real-time: running without: ";
  for (std::size_t i = 0; i < shortfalls.size(); ++i) {
    if (i != 0) line += "; ";
    line += shortfalls[i];
  }
  return line;
}

CpuLatencyRequest::CpuLatencyRequest(int max_latency_us, RealtimeReport& report) {
  const char* path = "/dev/cpu_dma_latency";
  fd_ = ::open(path, O_WRONLY | O_CLOEXEC);
  if (fd_ < 0) {
    report.shortfalls.push_back("CPU latency request (" + std::string(path) + ": " + std::strerror(errno) + ")");
    return;
  }
  // The kernel takes the 32-bit value as binary.
  const std::int32_t value = max_latency_us;
  if (::write(fd_, &value, sizeof value) != static_cast<ssize_t>(sizeof value)) {
    report.shortfalls.push_back("CPU latency request (writing " + std::string(path) + ": " + std::strerror(errno) +
                                ")");
    ::close(fd_);
    fd_ = -1;
  }
}

CpuLatencyRequest::~CpuLatencyRequest() {
  if (fd_ >= 0) ::close(fd_);
}

CpuLatencyRequest::CpuLatencyRequest(CpuLatencyRequest&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

CpuLatencyRequest& CpuLatencyRequest::operator=(CpuLatencyRequest&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

RealtimeReport lock_and_prefault_memory(std::size_t stack_prefault_bytes, std::size_t heap_prefault_bytes) {
  RealtimeReport report;
  if (kSanitizedBuild) {
    report.shortfalls.push_back("memory locking: skipped in a sanitizer build (its shadow memory cannot be locked)");
  } else if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int error = errno;
    report.shortfalls.push_back(
        "memory locking (mlockall): " + errno_text(error) +
        (error == ENOMEM || error == EPERM ? " (needs CAP_IPC_LOCK or a larger RLIMIT_MEMLOCK)" : ""));
  }
  prefault_heap(heap_prefault_bytes, report);
  prefault_own_stack(stack_prefault_bytes);
  return report;
}

void prefault_buffer(void* data, std::size_t bytes) noexcept {
  if (data == nullptr || bytes == 0) return;
  const long page = sysconf(_SC_PAGESIZE);
  const std::size_t step = page > 0 ? static_cast<std::size_t>(page) : 4096;
  auto* bytes_of = static_cast<volatile unsigned char*>(data);
  // One byte per page, plus the last byte (the buffer need not start on a page).
  for (std::size_t i = 0; i < bytes; i += step) bytes_of[i] = bytes_of[i];
  bytes_of[bytes - 1] = bytes_of[bytes - 1];
}

RealtimeReport apply_thread_spec_to_current_thread(const ThreadSpec& spec, std::size_t stack_prefault_bytes) {
  RealtimeReport report;
  apply_name(spec, report);
  apply_scheduling(spec, report);
  apply_affinity(spec, report);
  prefault_own_stack(stack_prefault_bytes);
  return report;
}

RealtimeThread::~RealtimeThread() {
  if (started_) join();
}

RealtimeThread::RealtimeThread(RealtimeThread&& other) noexcept
    : handle_(other.handle_), started_(std::exchange(other.started_, false)), report_(std::move(other.report_)) {}

RealtimeThread& RealtimeThread::operator=(RealtimeThread&& other) noexcept {
  if (this != &other) {
    if (started_) join();
    handle_ = other.handle_;
    started_ = std::exchange(other.started_, false);
    report_ = std::move(other.report_);
  }
  return *this;
}

RealtimeThread RealtimeThread::start(const ThreadSpec& spec, std::function<void()> body) {
  auto start = std::make_unique<ThreadStart>(ThreadStart{spec, std::move(body), {}});
  std::future<RealtimeReport> applied = start->applied.get_future();

  RealtimeThread thread;
  pthread_attr_t attributes;
  pthread_attr_init(&attributes);
  std::size_t stack_bytes = spec.stack_bytes;
  const long system_minimum = sysconf(_SC_THREAD_STACK_MIN);
  const std::size_t minimum = system_minimum > 0 && static_cast<std::size_t>(system_minimum) > kMinimumStackBytes
                                  ? static_cast<std::size_t>(system_minimum)
                                  : kMinimumStackBytes;
  if (stack_bytes < minimum) {
    thread.report_.shortfalls.push_back(std::string(spec.name) + ": stack of " + std::to_string(spec.stack_bytes) +
                                        " bytes raised to the minimum " + std::to_string(minimum));
    stack_bytes = minimum;
    start->spec.stack_bytes = stack_bytes;
  }
  int rc = pthread_attr_setstacksize(&attributes, stack_bytes);
  if (rc != 0) {
    thread.report_.shortfalls.push_back(std::string(spec.name) + ": stack of " + std::to_string(stack_bytes) +
                                        " bytes (" + errno_text(rc) + "), default stack used");
  }
  rc = pthread_create(&thread.handle_, &attributes, run_realtime_thread, start.get());
  pthread_attr_destroy(&attributes);
  if (rc != 0) throw std::system_error(rc, std::generic_category(), std::string("pthread_create ") + spec.name);
  start.release();  // the thread owns it now
  thread.started_ = true;
  thread.report_.merge(applied.get());
  return thread;
}

void RealtimeThread::join() {
  if (!started_) return;
  pthread_join(handle_, nullptr);
  started_ = false;
}

}  // namespace kata
