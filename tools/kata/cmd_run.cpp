// kata run: the real-time engine. Loads the tables, opens the source and the sink the
// command line names, wires them to the control loop (engine/loop) and runs its
// threads with the real-time settings of platform/linux (tools/kata/engine_runtime)
// until the source ends, --frames are stepped, or SIGINT/SIGTERM arrives; then prints
// the final stats.
#include <cstdio>
#include <memory>
#include <string>

#include "platform/linux/stop_signals.hpp"
#include "tools/kata/commands.hpp"
#include "tools/kata/engine_runtime.hpp"

namespace kata::cli {
namespace {

struct RunOptions {
  EngineSpec engine;
  double stats_s = 5.0;
};

void print_stats_line(const char* line) noexcept { std::fprintf(stderr, "kata run: %s\n", line); }

void run(const RunOptions& o) {
  EngineRuntime engine(o.engine);
  ControlLoop& loop = engine.loop();
  install_stop_signal_handlers();
  const RealtimeReport report = engine.start(o.stats_s, print_stats_line);
  // Said once; the run goes on with whatever was granted.
  std::fprintf(stderr, "kata run: %s\n", report.summary().c_str());
  std::fprintf(stderr, "kata run: running at %.6g Hz: %s -> %s (Ctrl-C stops)\n", o.engine.rate_hz,
               o.engine.source.c_str(), o.engine.sink.c_str());

  while (!loop.finished()) {
    if (stop_requested()) loop.request_stop();
    engine.clock().sleep_until(engine.clock().now_ns() + 20'000'000);
  }
  engine.join();

  char line[512];
  format_stats_line(loop.stats(), line, sizeof line);
  const int signal = stop_signal();
  std::printf("final %s\n", line);
  if (signal != 0) std::printf("stopped by signal %d\n", signal);
  std::fflush(stdout);
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "run",
      "Run the real-time engine: live marker frames from --source -> the frame step (recogniser + retrieval rule over "
      "the tables) every control period -> one 48-byte pose packet per period to --sink (docs/protocol.md). Threads "
      "for acquisition, control, output and housekeeping get SCHED_FIFO priorities and locked memory when permitted "
      "(without permission kata says so once and runs anyway). Ends when the source ends (a replay without "
      "--replay-loop), after --frames, or on SIGINT/SIGTERM, then prints the final stats line");
  auto o = std::make_shared<RunOptions>();
  EngineSpec& e = o->engine;
  add_engine_options(*command, e,
                     "where frames come from: replay:FILE (any recording kata reads, resampled to the tables' rate, "
                     "markers matched to the tables' user markers by label), udp:[ADDR:]PORT (KMRK datagrams carrying "
                     "the tables' user markers in order) or reactor[:VID:PID] (the ReActor over USB, ids in hex; its "
                     "markers matched to the tables' user markers by label)");
  command->add_option("--sink", e.sink,
                      "where pose packets go: udp:HOST:PORT (one packet per datagram) or serial:DEVICE[@BAUD] (raw "
                      "termios, COBS frames ended by 0x00; default 115200 baud)")
      ->required();
  command->add_option("--rate", e.rate_hz, "control periods (= packets) per second")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 10000.0));
  command->add_option("--gpio", e.gpio,
                      "GPIO lines CHIP:BUTTON,LED,PIN (e.g. gpiochip0:17,27,22): the start/mode button (a press "
                      "resets the recognition for a new user), the status LED (on while periods run) and the latency "
                      "pin (toggled each time a packet is sent)");
  command->add_option("--stats", o->stats_s, "seconds between stats lines on stderr (0: only the final one)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  command->add_option("--frames", e.frames, "stop after stepping this many frames (0: no limit)")->capture_default_str();
  command->add_option("--replay-pace", e.replay_pace,
                      "replay only: 'file' plays frames at the tables' rate on the clock; 'loop' hands one frame to "
                      "each control period, so the file plays at --rate and every frame is stepped exactly once")
      ->check(CLI::IsMember({"file", "loop"}))
      ->capture_default_str();
  command->add_flag("--replay-loop", e.replay_loop, "replay only: start the file again after its last frame");
  command->callback([o]() { run(*o); });
}

}  // namespace kata::cli
