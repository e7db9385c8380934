#include "platform/linux/stop_signals.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <string>
#include <system_error>

namespace kata {

namespace {

// -1: stop requested from code; 0: running; > 0: the signal that asked.
std::atomic<int> g_stop_state{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free atomic");

extern "C" void on_stop_signal(int signal_number) { g_stop_state.store(signal_number, std::memory_order_relaxed); }

void install_one(int signal_number) {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  // No SA_RESTART: a blocking call in the main thread returns EINTR and the caller looks
  // at the flag. SA_RESETHAND: a second signal terminates (see the header).
  action.sa_flags = SA_RESETHAND;
  if (sigaction(signal_number, &action, nullptr) != 0) {
    throw std::system_error(errno, std::generic_category(), "sigaction(" + std::to_string(signal_number) + ")");
  }
}

}  // namespace

void install_stop_signal_handlers() {
  // Every signal whose default would end the process without a word: the run stops
  // cleanly and says so instead. SIGHUP (a closed terminal, or a reload asked by an
  // operator: kata re-reads nothing while running) stops like SIGTERM.
  for (const int signal_number : {SIGINT, SIGTERM, SIGHUP, SIGUSR1, SIGUSR2, SIGALRM}) install_one(signal_number);
}

bool stop_requested() noexcept { return g_stop_state.load(std::memory_order_relaxed) != 0; }

int stop_signal() noexcept {
  const int state = g_stop_state.load(std::memory_order_relaxed);
  return state > 0 ? state : 0;
}

void request_stop() noexcept {
  int expected = 0;
  // Keeps a signal number already stored, so the final report names the signal.
  g_stop_state.compare_exchange_strong(expected, -1, std::memory_order_relaxed);
}

void clear_stop_request() noexcept { g_stop_state.store(0, std::memory_order_relaxed); }

}  // namespace kata
