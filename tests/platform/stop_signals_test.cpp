#include "platform/linux/stop_signals.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <thread>

#include "platform/linux/monotonic_clock.hpp"

namespace kata {
namespace {

TEST(StopSignals, SigintSetsTheStopFlag) {
  clear_stop_request();
  install_stop_signal_handlers();
  EXPECT_FALSE(stop_requested());
  ASSERT_EQ(raise(SIGINT), 0);
  EXPECT_TRUE(stop_requested());
  EXPECT_EQ(stop_signal(), SIGINT);
  clear_stop_request();
  EXPECT_FALSE(stop_requested());
}

TEST(StopSignals, HangupAndTheUserSignalsStopCleanlyToo) {
  // Their default would end the process without its final stats line.
  for (const int signal_number : {SIGHUP, SIGUSR1, SIGUSR2, SIGALRM}) {
    clear_stop_request();
    install_stop_signal_handlers();
    ASSERT_EQ(raise(signal_number), 0);
    EXPECT_TRUE(stop_requested()) << signal_number;
    EXPECT_EQ(stop_signal(), signal_number);
  }
  clear_stop_request();
}

TEST(StopSignals, SigtermStopsALoopThatPollsTheFlag) {
  clear_stop_request();
  install_stop_signal_handlers();
  MonotonicClock clock;
  std::atomic<long> periods{0};
  std::thread loop([&] {
    std::int64_t deadline = clock.now_ns();
    while (!stop_requested()) {
      deadline += 1'000'000;
      clock.sleep_until(deadline);
      periods.fetch_add(1, std::memory_order_relaxed);
    }
  });
  while (periods.load() < 3) std::this_thread::yield();
  ASSERT_EQ(kill(getpid(), SIGTERM), 0);
  loop.join();  // returns only because the flag was seen
  EXPECT_EQ(stop_signal(), SIGTERM);
  clear_stop_request();
}

TEST(StopSignals, RequestStopFromCodeKeepsAnEarlierSignal) {
  clear_stop_request();
  request_stop();
  EXPECT_TRUE(stop_requested());
  EXPECT_EQ(stop_signal(), 0);
  clear_stop_request();
  install_stop_signal_handlers();
  raise(SIGTERM);
  request_stop();
  EXPECT_EQ(stop_signal(), SIGTERM);
  clear_stop_request();
}

void second_sigint_terminates() {
  install_stop_signal_handlers();
  raise(SIGINT);  // sets the flag, handler reset to default
  if (!stop_requested()) std::_Exit(3);
  raise(SIGINT);  // default action: the process dies of SIGINT
  std::_Exit(4);
}

TEST(StopSignalsDeathTest, ASecondSignalTerminates) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(second_sigint_terminates(), ::testing::KilledBySignal(SIGINT), "");
}

}  // namespace
}  // namespace kata
