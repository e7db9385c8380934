#pragma once
// The engine as `kata run` and `kata bench` build it: tables loaded, source, sink and
// GPIO opened from their command-line specs, the frame step (or the kiosk and its
// control port) and the control loop constructed, memory locked and the loop's
// threads started from platform/linux's thread table. One wiring for both commands; each adds only its own options and what
// it does while the threads run.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "engine/kiosk/calibration_trainer.hpp"
#include "engine/kiosk/kiosk_options.hpp"
#include "engine/kiosk/kiosk_processor.hpp"
#include "engine/loop/control_loop.hpp"
#include "engine/loop/sink_fanout.hpp"
#include "engine/ports/gpio.hpp"
#include "engine/ports/mocap_source.hpp"
#include "engine/ports/pose_sink.hpp"
#include "engine/runtime/frame_step.hpp"
#include "engine/runtime/step_work.hpp"
#include "engine/tables/tables.hpp"
#include "hal/natnet/natnet_source.hpp"
#include "platform/linux/monotonic_clock.hpp"
#include "platform/linux/realtime.hpp"
#include "tools/run/control_port.hpp"

namespace kata::cli {

// The NatNet source's options (--natnet-*), beside its spec.
struct NatNetSpec {
  std::string local;     // the interface that joins the multicast group; "" = any
  bool unicast = false;  // frames as unicast whatever the server says
  std::string up = "y";  // the server's up axis: y (Motive's default) or z
};

struct EngineSpec {
  std::string tables;
  std::string source;  // replay:FILE | udp:[ADDR:]PORT | reactor[:VID:PID] | natnet:SERVER[:PORT]
  NatNetSpec natnet;
  std::string marker_map;  // --marker-map FILE, or empty
  // --output-thread: packets through the output thread even for a sink that never
  // blocks (the design before control sent them itself; kept for the comparison).
  bool output_thread = false;
  // Where packets go, one or more (docs/display.md): udp:HOST:PORT | serial:DEVICE[@BAUD]
  // | osc:HOST:PORT | ws:[ADDR:]PORT. Several go through a SinkFanout.
  std::vector<std::string> sinks;
  std::string osc_prefix = "/kata";  // the OSC messages' address prefix (--osc-prefix)
  std::string skeleton;
  std::string gpio;  // CHIP:BUTTON,LED,PIN or empty
  double rate_hz = 30.0;
  bool unpaced = false;  // control periods back to back (rate_hz unused)
  std::uint64_t frames = 0;
  std::string replay_pace = "file";  // file | loop
  bool replay_loop = false;
  std::string recogniser = "smoothed";
  std::string retriever = "predicted";
  std::size_t queue_capacity = 0;     // frame and packet queues; 0: half a second of periods, at least 8
  std::size_t wake_samples_kept = 0;  // ControlLoopOptions::wake_samples_kept (kata bench)
  // --cpu-latency-us: a PM QoS request held while the engine runs (CpuLatencyRequest);
  // -1: none.
  int cpu_latency_us = -1;
  // kata run --kiosk: the kiosk (docs/kiosk.md) instead of the plain frame step, and
  // with `control`, its control port (docs/control.md) delivering into its queue.
  bool kiosk = false;
  KioskOptions kiosk_options;
  bool control = false;  // requires kiosk
  ControlPortOptions control_options;
};

// The command-line option of a KioskOptions field: "--kiosk-" and the field's name with
// '-' for '_' ("min_r2" -> "--kiosk-min-r2"); its configuration key is kiosk.FIELD.
std::string kiosk_option_name(std::string_view field);

// The kiosk options' problem for these tables with the command-line option and the
// configuration key named ("--kiosk-min-r2 (config kiosk.min_r2): 1.5 is outside
// [0, 1]"); "" when they suit the tables.
std::string kiosk_options_problem_for_cli(const KioskOptions& options, const Tables& tables);

// The options both commands take the same way: --tables, --source (help text given by
// the caller, which lists what it accepts), --skeleton, --recogniser, --retriever.
void add_engine_options(CLI::App& command, EngineSpec& spec, const std::string& source_help);
// --natnet-local, --natnet-unicast and --natnet-up (kata run, bench and record).
void add_natnet_options(CLI::App& command, NatNetSpec& spec);
// What a command asks of its source: the markers, by label, in order (empty: the
// source's own, as it names them), and the rate a replay is resampled to (0: the file's).
struct SourceWants {
  std::vector<std::string> labels;
  double replay_rate_hz = 0.0;
  // A NatNet server that does not answer at start is waited for (DeferredSource: the
  // loop runs meanwhile, the status says so) rather than refused; needs `labels`.
  bool wait_for_server = false;
};
// What open_source, open_sink (a --sink spec) and the GPIO adapter would refuse in a
// spec before they open anything: an unknown kind, a missing or malformed part (a port,
// a USB id, a baud rate, the GPIO lines), or a kind this build lacks; "" when none. The
// factories call them first, and the command line's validators call the same, so that
// `kata run --check-config` passes exactly what a run would open.
std::string source_spec_problem(const std::string& spec);
std::string sink_spec_problem(const std::string& spec);
std::string gpio_spec_problem(const std::string& spec);
// --replay-pace / --replay-loop given with a source that is not a replay; "" when fine.
std::string replay_options_problem(const EngineSpec& o);

// Opens o.source (with o.natnet, o.skeleton, o.replay_*): the one factory of the kinds
// in kSourceKinds. `pulled`: a replay the loop pulls (--replay-pace loop). Throws
// std::invalid_argument / std::runtime_error naming the spec.
std::unique_ptr<MocapSource> open_source(const EngineSpec& o, const SourceWants& wants, Clock& clock, bool& pulled);

// --marker-map (kata run, bench and record).
void add_marker_map_option(CLI::App& command, EngineSpec& spec);
// The names to look for in the source for `labels` (the tables' user markers): with
// --marker-map, its entries; else `labels`.
std::vector<std::string> source_names_of(const EngineSpec& o, const std::vector<std::string>& labels);

// The NatNet source's options from "SERVER[:COMMAND_PORT]" and the --natnet-* options.
natnet::NatNetSourceOptions natnet_source_options(const std::string& server, const NatNetSpec& spec);

class EngineRuntime {
 public:
  // Loads and opens everything, allocating all the loop needs. Throws what the tables'
  // reader and the adapters throw (std::runtime_error / std::invalid_argument), naming
  // the file or spec.
  explicit EngineRuntime(const EngineSpec& spec);
  ~EngineRuntime();
  EngineRuntime(const EngineRuntime&) = delete;
  EngineRuntime& operator=(const EngineRuntime&) = delete;

  // Locks memory, then starts the threads: housekeeping (a stats line every stats_s
  // seconds to emit, when both are set), output, control and, unless the replay is
  // pulled by the loop, acquisition; with the kiosk also training (the trainer's run())
  // and, with control, the control port (waits on its socket, polls, until the loop
  // has finished), both on the normal scheduler. Control runs control_body when given (it must end
  // control: ControlLoop::control_done()), run_control() otherwise. Returns what the
  // system did not grant (the caller says it once and runs anyway).
  RealtimeReport start(double stats_s, StatsLineFn emit, std::function<void()> control_body = {});
  // Before start(): the frame path's threads (acquisition, control, output)
  // switch allocation counting on for themselves as they begin
  // (set_thread_allocation_counting, tools/instrument), so that the count is theirs
  // alone while other threads (a sink's HTTP server) allocate as they may.
  void count_loop_thread_allocations() noexcept { count_loop_threads_ = true; }
  // Waits for every thread started: the loop's (which end with the run; the caller
  // ends it), then tells the trainer to stop and waits for it and the control port.
  void join();

  // The frame step's work, measured on the tables' reference poses when they loaded,
  // and what it means for the period ("" when the step fits; engine/runtime/step_work.hpp).
  const StepWork& step_work() const noexcept { return step_work_; }
  const std::string& step_work_problem() const noexcept { return step_work_problem_; }

  ControlLoop& loop() noexcept { return *loop_; }
  MonotonicClock& clock() noexcept { return clock_; }
  const Tables& tables() const noexcept { return tables_; }
  bool source_pulled_by_loop() const noexcept { return pulled_; }
  const MocapSource& source() const noexcept { return *source_; }
  // With --kiosk: the kiosk (status() from any thread); else null.
  const KioskProcessor* kiosk() const noexcept { return kiosk_; }
  // With control: the control port (its receiver's counters() from any thread); else null.
  const ControlPort* control_port() const noexcept { return control_port_.get(); }
  // The sinks, in the order of EngineSpec::sinks: each one's spec and counters (a
  // queued one's include its queue's drops), from any thread.
  std::size_t sink_count() const noexcept { return sinks_.size(); }
  const std::string& sink_spec(std::size_t i) const noexcept { return sinks_[i].spec; }
  SinkCounters sink_counters(std::size_t i) const noexcept { return sinks_[i].outer().counters(); }
  // Sink i's own step end -> written (for a queued sink, written by its writer); with
  // one sink the loop's kStepEndToWritten. From any thread.
  const LatencyHistogram& sink_latency(std::size_t i) const noexcept;
  // Who else allocates by design after start, off the frame path ("the web server's
  // threads": a ws: sink's HTTP side; "the thread that waits for the NatNet server": a
  // DeferredSource opening it), or nullptr: kata run and bench then count the frame
  // path's threads' allocations (count_loop_thread_allocations), not the process's.
  const char* also_allocating() const noexcept { return also_allocating_; }
  // The web display's port (ws: sink), 0 without one.
  std::uint16_t web_port() const noexcept { return web_port_; }

 private:
  Tables tables_;
  MonotonicClock clock_;
  bool pulled_ = false;
  int cpu_latency_us_ = -1;  // EngineSpec::cpu_latency_us
  std::unique_ptr<MocapSource> source_;
  struct OpenSink {
    std::string spec;
    std::unique_ptr<PoseSink> sink;
    std::unique_ptr<QueuedSink> queued;  // in front of a sink that may block
    const PoseSink& outer() const noexcept { return queued ? *queued : *sink; }
    PoseSink& outer() noexcept { return queued ? static_cast<PoseSink&>(*queued) : *sink; }
  };
  std::vector<OpenSink> sinks_;
  std::unique_ptr<SinkFanout> fanout_;  // with more than one sink
  PoseSink* loop_sink_ = nullptr;       // what the loop sends to: the fanout, or the one sink
  const char* also_allocating_ = nullptr;
  bool count_loop_threads_ = false;
  std::uint16_t web_port_ = 0;
  std::unique_ptr<Gpio> gpio_;
  std::unique_ptr<FrameStep> step_;
  StepWork step_work_;
  std::string step_work_problem_;
  std::unique_ptr<CalibrationTrainer> trainer_;
  std::unique_ptr<PeriodProcessor> processor_;
  KioskProcessor* kiosk_ = nullptr;  // processor_ when it is the kiosk
  std::unique_ptr<ControlPort> control_port_;
  std::unique_ptr<ControlLoop> loop_;
  CpuLatencyRequest cpu_latency_;          // held from start() on, when asked for
  std::vector<RealtimeThread> threads_;    // the loop's
  std::vector<RealtimeThread> auxiliary_;  // training, control port: joined after the loop's
  std::vector<RealtimeThread> writers_;    // the queued sinks': stopped and joined after the loop's
};

}  // namespace kata::cli
