#include "platform/linux/monotonic_clock.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <cstdint>
#include <thread>

#include <pthread.h>

#include "engine/loop/latency_histogram.hpp"
#include "engine/loop/periodic_timer.hpp"

// Only orderings are asserted here, never wall-clock bounds: the virtual machines the
// suite runs on show multi-millisecond scheduling spikes (docs: platform-notes).
namespace kata {
namespace {

TEST(MonotonicClock, NeverGoesBackwards) {
  MonotonicClock clock;
  std::int64_t previous = clock.now_ns();
  EXPECT_GT(previous, 0);
  for (int i = 0; i < 100000; ++i) {
    const std::int64_t now = clock.now_ns();
    ASSERT_GE(now, previous);
    previous = now;
  }
}

TEST(MonotonicClock, SleepUntilReturnsAtOrAfterTheDeadline) {
  MonotonicClock clock;
  for (std::int64_t delay_ns : {0LL, 1000LL, 100000LL, 2000000LL}) {
    const std::int64_t deadline = clock.now_ns() + delay_ns;
    clock.sleep_until(deadline);
    EXPECT_GE(clock.now_ns(), deadline) << "delay " << delay_ns;
  }
}

TEST(MonotonicClock, SleepUntilAPastDeadlineReturns) {
  MonotonicClock clock;
  const std::int64_t before = clock.now_ns();
  clock.sleep_until(before - 1'000'000'000);
  clock.sleep_until(-5);
  EXPECT_GE(clock.now_ns(), before);
}

std::atomic<int> g_interruptions{0};
extern "C" void count_interruption(int) { g_interruptions.fetch_add(1, std::memory_order_relaxed); }

TEST(MonotonicClock, SignalsDuringTheSleepDoNotCutItShort) {
  struct sigaction action {};
  action.sa_handler = count_interruption;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: clock_nanosleep returns EINTR to our retry loop
  struct sigaction previous {};
  ASSERT_EQ(sigaction(SIGUSR1, &action, &previous), 0);

  MonotonicClock clock;
  g_interruptions = 0;
  std::atomic<bool> asleep{false};
  std::int64_t deadline = 0;
  std::int64_t woke = 0;
  std::thread sleeper([&] {
    deadline = clock.now_ns() + 300'000'000;
    asleep = true;
    clock.sleep_until(deadline);
    woke = clock.now_ns();
  });
  while (!asleep) std::this_thread::yield();
  const pthread_t handle = sleeper.native_handle();
  // Interrupt until the sleeper has taken several signals (they are delivered while it
  // sleeps or just before; either way each one must leave the deadline in force).
  for (int i = 0; i < 5; ++i) {
    pthread_kill(handle, SIGUSR1);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  sleeper.join();
  sigaction(SIGUSR1, &previous, nullptr);
  EXPECT_GT(g_interruptions.load(), 0);
  EXPECT_GE(woke, deadline);
}

TEST(MonotonicClock, DrivesThePeriodicTimerToOrderedDeadlines) {
  MonotonicClock clock;
  LatencyHistogram latency(10000);
  PeriodicTimer timer(clock, 1'000'000, latency);
  std::int64_t previous_deadline = 0;
  for (int i = 0; i < 20; ++i) {
    const PeriodWake wake = timer.wait_next();
    EXPECT_GE(wake.wake_ns, wake.deadline_ns);
    EXPECT_GT(wake.deadline_ns, previous_deadline);
    EXPECT_EQ((wake.deadline_ns - timer.schedule().deadline_ns()) % 1'000'000, 0);
    previous_deadline = wake.deadline_ns;
  }
  EXPECT_EQ(latency.count(), 20u);
  EXPECT_EQ(latency.early(), 0u);
  EXPECT_EQ(timer.schedule().periods(), 20u);
}

}  // namespace
}  // namespace kata
