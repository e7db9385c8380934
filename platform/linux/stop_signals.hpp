#pragma once
// A clean stop on SIGINT, SIGTERM, SIGHUP, SIGUSR1, SIGUSR2 and SIGALRM (every signal
// whose default would end the process without its final report): the handler only stores the signal number in a
// lock-free atomic (async-signal-safe); the threads poll stop_requested() once per
// period and wind down, so final stats can be printed. The handler is installed with
// SA_RESETHAND: a second signal of the same kind gets the default action (terminate),
// so an operator can still kill a process whose loop does not stop.
namespace kata {

// Installs the handler for those signals (again after a stop, if called again).
// Throws std::system_error when sigaction fails (start-up only).
void install_stop_signal_handlers();

// True once one of them arrived (or request_stop() was called). Any thread.
bool stop_requested() noexcept;
// The signal that asked for the stop; 0 for none or request_stop().
int stop_signal() noexcept;
// Asks for a stop from code (a `--frames N` run that is done, a fatal error). Any thread.
void request_stop() noexcept;
// Forgets a stop request (tests; a restarted run).
void clear_stop_request() noexcept;

}  // namespace kata
