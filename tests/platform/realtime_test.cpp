#include "platform/linux/realtime.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include "engine/core/build_info.hpp"

namespace kata {
namespace {

bool contains(const RealtimeReport& report, const std::string& text) {
  for (const std::string& line : report.shortfalls) {
    if (line.find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(RealtimeTable, HasOneRowPerRoleWithSaneValues) {
  std::set<std::string> names;
  for (const ThreadSpec& spec : kThreadTable) {
    names.insert(spec.name);
    EXPECT_LE(std::string(spec.name).size(), 15u) << spec.name;
    EXPECT_GE(spec.fifo_priority, 0);
    EXPECT_LT(spec.fifo_priority, 99);
    EXPECT_GE(spec.stack_bytes, 64u * 1024u);
  }
  EXPECT_EQ(names.size(), kThreadTable.size());
  EXPECT_GT(thread_spec(ThreadRole::kAcquisition).fifo_priority, thread_spec(ThreadRole::kControl).fifo_priority);
  EXPECT_GT(thread_spec(ThreadRole::kControl).fifo_priority, thread_spec(ThreadRole::kOutput).fifo_priority);
  EXPECT_EQ(thread_spec(ThreadRole::kHousekeeping).fifo_priority, 0);
  // The kiosk's training and control-port threads never compete with the real-time ones.
  EXPECT_EQ(thread_spec(ThreadRole::kTraining).fifo_priority, 0);
  EXPECT_EQ(thread_spec(ThreadRole::kControlPort).fifo_priority, 0);
  EXPECT_EQ(thread_spec(ThreadRole::kSinkWriter).fifo_priority, 0);
  EXPECT_EQ(thread_spec(ThreadRole::kSourceOpener).fifo_priority, 0);
}

TEST(RealtimeReport, SummarisesInOneLine) {
  RealtimeReport report;
  EXPECT_EQ(report.summary(), "real-time: all granted");
  report.shortfalls = {"a", "b"};
  RealtimeReport more;
  more.shortfalls = {"c"};
  report.merge(more);
  EXPECT_EQ(report.summary(), "real-time: running without: a; b; c");
  EXPECT_EQ(report.summary().find('\n'), std::string::npos);
}

TEST(RealtimeSetup, LocksAndPrefaultsMemoryAsRoot) {
  const RealtimeReport report = lock_and_prefault_memory(256 * 1024, 4 * 1024 * 1024);
#if KATA_SANITIZED_BUILD
  EXPECT_TRUE(contains(report, "sanitizer")) << report.summary();
#else
  if (geteuid() == 0) {
    EXPECT_TRUE(report.fully_granted()) << report.summary();
  } else {
    EXPECT_TRUE(contains(report, "mlockall")) << report.summary();
  }
#endif
}

TEST(RealtimeSetup, PrefaultingABufferMakesItResidentAndKeepsItsContents) {
  const long page = sysconf(_SC_PAGESIZE);
  const std::size_t bytes = 64 * static_cast<std::size_t>(page);
  // Fresh anonymous pages are not resident until touched, unless an earlier test in this
  // process locked future mappings.
  munlockall();
  void* mapping = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(mapping, MAP_FAILED);
  std::vector<unsigned char> resident(64);
  ASSERT_EQ(mincore(mapping, bytes, resident.data()), 0);
  std::size_t before = 0;
  for (unsigned char r : resident) before += r & 1u;
  static_cast<unsigned char*>(mapping)[5] = 42;
  prefault_buffer(mapping, bytes);
  ASSERT_EQ(mincore(mapping, bytes, resident.data()), 0);
  std::size_t after = 0;
  for (unsigned char r : resident) after += r & 1u;
  EXPECT_LE(before, 1u);
  EXPECT_EQ(after, 64u);
  EXPECT_EQ(static_cast<unsigned char*>(mapping)[5], 42);
  munmap(mapping, bytes);
  prefault_buffer(nullptr, 10);  // harmless
}

TEST(RealtimeThread, AppliesATableRowToTheNewThread) {
  // As the table's control row, pinned to CPU 0 (always present).
  ThreadSpec spec = thread_spec(ThreadRole::kControl);
  spec.cpu = 0;
  std::atomic<int> policy{-1};
  std::atomic<int> priority{-1};
  std::atomic<int> cpu{-1};
  char name[16] = {};
  RealtimeThread thread = RealtimeThread::start(spec, [&] {
    sched_param param{};
    int p = 0;
    pthread_getschedparam(pthread_self(), &p, &param);
    policy = p;
    priority = param.sched_priority;
    cpu = sched_getcpu();
    pthread_getname_np(pthread_self(), name, sizeof(name));
  });
  const RealtimeReport report = thread.report();
  thread.join();
  EXPECT_FALSE(thread.joinable());
  if (geteuid() != 0) GTEST_SKIP() << "not root: " << report.summary();
  EXPECT_TRUE(report.fully_granted()) << report.summary();
  EXPECT_EQ(policy.load(), SCHED_FIFO);
  EXPECT_EQ(priority.load(), spec.fifo_priority);
  EXPECT_EQ(cpu.load(), 0);
  EXPECT_STREQ(name, spec.name);
}

TEST(RealtimeThread, HousekeepingRowStaysOnTheNormalScheduler) {
  std::atomic<int> policy{-1};
  RealtimeThread thread = RealtimeThread::start(thread_spec(ThreadRole::kHousekeeping), [&] {
    sched_param param{};
    int p = 0;
    pthread_getschedparam(pthread_self(), &p, &param);
    policy = p;
  });
  thread.join();
  EXPECT_TRUE(thread.report().fully_granted()) << thread.report().summary();
  EXPECT_EQ(policy.load(), SCHED_OTHER);
}

TEST(RealtimeThread, RefusedSettingsAreReportedAndTheThreadStillRuns) {
  // A priority beyond SCHED_FIFO's range and a CPU that does not exist: refused even for
  // root, so this is the path an unprivileged kiosk takes.
  const ThreadSpec spec{"kata-test-bad", 150, 128 * 1024, 4000};
  std::atomic<bool> ran{false};
  RealtimeThread thread = RealtimeThread::start(spec, [&] { ran = true; });
  thread.join();
  EXPECT_TRUE(ran.load());
  EXPECT_TRUE(contains(thread.report(), "kata-test-bad: SCHED_FIFO priority 150")) << thread.report().summary();
  EXPECT_TRUE(contains(thread.report(), "pinning to CPU 4000")) << thread.report().summary();
  EXPECT_EQ(thread.report().shortfalls.size(), 2u) << thread.report().summary();
}

TEST(RealtimeThread, TooSmallAStackIsRaisedAndSaid) {
  const ThreadSpec spec{"kata-test-tiny", 0, 1024, -1};
  std::atomic<bool> ran{false};
  RealtimeThread thread = RealtimeThread::start(spec, [&] { ran = true; });
  thread.join();
  EXPECT_TRUE(ran.load());
  EXPECT_TRUE(contains(thread.report(), "raised to the minimum")) << thread.report().summary();
}

// The unprivileged path for real: a child process that gives up root (and with it
// CAP_SYS_NICE and CAP_IPC_LOCK) and has no real-time or locking allowance.
void run_unprivileged_setup_and_exit() {
  rlimit none{0, 0};
  setrlimit(RLIMIT_MEMLOCK, &none);
  setrlimit(RLIMIT_RTPRIO, &none);
  if (geteuid() == 0 && setuid(65534) != 0) std::_Exit(10);
  const RealtimeReport memory = lock_and_prefault_memory(64 * 1024, 1024 * 1024);
  std::atomic<bool> ran{false};
  RealtimeThread thread = RealtimeThread::start(thread_spec(ThreadRole::kControl), [&] { ran = true; });
  thread.join();
  RealtimeReport all = memory;
  all.merge(thread.report());
  const bool memory_said = contains(all, "mlockall") || contains(all, "sanitizer");
  const bool fifo_said = contains(all, "kata-control: SCHED_FIFO priority 70");
  // AddressSanitizer's malloc refuses mallopt (ThreadSanitizer's takes it), so in a
  // sanitizer build the heap tuning may be a third shortfall; in a normal build never.
  const bool malloc_refused = contains(all, "mallopt");
  const std::size_t expected = 2 + (malloc_refused ? 1 : 0);
  std::fprintf(stderr, "%s\n", all.summary().c_str());  // shown when the test fails
  std::_Exit(
      ran && memory_said && fifo_said && (kSanitizedBuild || !malloc_refused) && all.shortfalls.size() == expected ? 0
                                                                                                                   : 1);
}

TEST(RealtimeSetupDeathTest, WithoutPrivilegesSaysSoAndCarriesOn) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(run_unprivileged_setup_and_exit(), ::testing::ExitedWithCode(0), "");
}

// The aggregated PM QoS target the kernel applies now (reading /dev/cpu_dma_latency
// gives it as a 32-bit binary value), or -1 when it cannot be read.
long current_cpu_latency_target() {
  const int fd = ::open("/dev/cpu_dma_latency", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  std::int32_t value = -1;
  const bool read_all = ::read(fd, &value, sizeof value) == static_cast<ssize_t>(sizeof value);
  ::close(fd);
  return read_all ? value : -1;
}

TEST(CpuLatencyRequest, HoldsTheTargetWhileItLivesAndWithdrawsIt) {
  if (geteuid() != 0 || current_cpu_latency_target() < 0) {
    GTEST_SKIP() << "needs root and /dev/cpu_dma_latency; not run, not passed";
  }
  const long before = current_cpu_latency_target();
  {
    RealtimeReport report;
    CpuLatencyRequest request(7, report);
    EXPECT_TRUE(report.fully_granted()) << report.summary();
    EXPECT_TRUE(request.held());
    EXPECT_LE(current_cpu_latency_target(), 7) << "the kernel takes the lowest request";
    CpuLatencyRequest moved = std::move(request);
    EXPECT_FALSE(request.held());
    EXPECT_TRUE(moved.held());
    EXPECT_LE(current_cpu_latency_target(), 7) << "moving keeps the request";
  }
  EXPECT_EQ(current_cpu_latency_target(), before) << "closing withdraws it";
}

void request_unprivileged_and_exit() {
  if (geteuid() == 0 && setuid(65534) != 0) std::_Exit(10);
  RealtimeReport report;
  const CpuLatencyRequest request(0, report);
  std::fprintf(stderr, "%s\n", report.summary().c_str());
  std::_Exit(!request.held() && contains(report, "CPU latency request (/dev/cpu_dma_latency: ") ? 0 : 1);
}

TEST(CpuLatencyRequestDeathTest, WithoutPermissionItIsAShortfallNotAnError) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to switch to the user nobody";
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(request_unprivileged_and_exit(), ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace kata
