#pragma once
// The run-time loop: pure logic over the engine's ports, driven by the
// injected Clock. Four activities, each a method a thread runs (thread creation and
// real-time settings are platform/'s, wired by tools/run):
//   acquisition   source.next_frame -> frame queue (drop-newest when full, counted)
//   control       every period (absolute deadlines, missed ones skipped and counted):
//                 the newest queued frame (older ones superseded, counted), or none ->
//                 the period processor (engine/loop/period_processor.hpp; for one
//                 user, StepProcessor: the frame step, holding the last pose flagged
//                 kPoseNoInput when no frame came) -> pose packet, and a move event
//                 when one completed -> packet queue. A pose goes out every period.
//   output        packet queue -> send time stamped -> encode -> sink.send; the GPIO
//                 latency pin toggles after every pose packet the sink took whole. A
//                 period with a move event then sends its move-event packet
//                 (docs/protocol.md) as a second send on the same sink: a datagram or
//                 a COBS frame of its own, after the pose packet it belongs to. With
//                 nothing queued it polls (output_poll_ns): on this VM a futex wake
//                 from control measured worse (docs/benchmarks.md, 2026-12-13).
//                 With send_on_control (a sink that never blocks) control does this
//                 itself, right after the step, and no packet waits in a queue.
//   housekeeping  a stats line every N seconds.
// Instrumentation, always on, in preallocated 1-us histograms (LatencyHistogram): each
// fresh frame is timed at arrival (the source's capture time), at dequeue by control,
// at the end of its frame step and when the sink has written its packet; the stages
// between them, the whole way (arrival -> written) and control's wake-up lateness each
// have a histogram (latency()). The time stamps travel with the packet queue's items.
// With `source_paced_by_loop` there is no acquisition activity: the control period
// itself pulls one frame from the source (a replay played at the loop's rate), so
// every frame of the file is stepped exactly once, in order.
//
// What a caller may rely on: everything is allocated in the constructor; after it no
// method allocates, throws or locks (acquisition, control and output use only
// lock-free SPSC queues and relaxed atomic counters; housekeeping formats into a fixed
// buffer). The source's counters() are read only on the thread reading the source; the
// sink's counters() from any thread (the port's adapters keep them atomic). Each activity must be run by one thread at a time; stats() and
// request_stop() from any thread. The single-step methods (acquire_once,
// wait_period/serve_period, drain_output) let a test run the loop on one thread with
// a SimulatedClock, deterministically.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "engine/core/frame.hpp"
#include "engine/loop/counters.hpp"
#include "engine/loop/latency_histogram.hpp"
#include "engine/loop/period_processor.hpp"
#include "engine/loop/periodic_timer.hpp"
#include "engine/loop/spsc_queue.hpp"
#include "engine/ports/clock.hpp"
#include "engine/ports/gpio.hpp"
#include "engine/ports/mocap_source.hpp"
#include "engine/ports/pose_sink.hpp"
#include "engine/protocol/move_event_packet.hpp"
#include "engine/protocol/pose_packet.hpp"

namespace kata {

struct ControlLoopOptions {
  double rate_hz = 30.0;                        // control periods per second (> 0, <= 10 kHz)
  std::size_t frame_queue_capacity = 8;         // acquisition -> control
  std::size_t packet_queue_capacity = 8;        // control -> output
  bool source_paced_by_loop = false;            // control pulls one frame per period (see above)
  std::uint64_t max_frames = 0;                 // stop after stepping this many frames; 0: no limit
  std::int64_t source_timeout_ns = 50'000'000;  // acquisition's wait per next_frame call
  std::int64_t output_poll_ns = 100'000;        // output's sleep when its queue is empty
  // Every histogram (kLoopLatencyCount of them) covers 0..100 ms in 1 us bins: 8 bytes
  // a bin, 4 MB in all at the default, allocated and touched at construction.
  std::size_t latency_bins_us = 100'000;
  // The wake-up lateness histogram also keeps its first this many samples in order
  // (LatencyHistogram::kept_samples; kata bench's interval on its ratios); 0: none.
  std::size_t wake_samples_kept = 0;
  // Serve periods back to back without sleeping (kata bench --rate max: the sustained
  // frame rate). No deadlines then: no wake-up lateness and no missed periods; rate_hz
  // is still checked but unused. Control waits (20 us sleeps) while the packet queue is
  // full, so the rate sustained is the whole pipeline's, output and sink included.
  bool unpaced = false;
  // Control sends each period's packets itself, right after the step, instead of
  // queueing them for output (for a sink that never_blocks(): the hand-off to another
  // thread costs the packet a wake-up, tens of us). Output then has nothing to do and
  // run_output() only waits for control to finish.
  bool send_on_control = false;
};

// The loop's latency histograms (latency()), microsecond bins.
enum class LoopLatency : std::size_t {
  kWakeLateness = 0,  // control's wake-up minus its deadline, every period
  kArrivalToDequeue,  // frame captured by the source -> taken by control (queue wait)
  kDequeueToStepEnd,  // taken by control -> frame step done (the step itself)
  kStepEndToWritten,  // frame step done -> its packet written by the sink (queue + encode + send)
  kArrivalToWritten,  // end to end: frame captured -> its packet written
};
inline constexpr std::size_t kLoopLatencyCount = 5;

// The loop's counts, a struct per thread that writes them; the loop keeps each in a
// CountsOf block of its own (engine/loop/counters.hpp), a cache line apart. Every
// figure only grows over a run.
struct AcquisitionCounts {      // the acquisition thread (the control thread when the loop pulls)
  std::uint64_t frames_in = 0;  // frames the source delivered
  // The source's own counts, copied after each read:
  std::uint64_t bad_input = 0;           // its rejected packets/bytes
  std::uint64_t source_disconnects = 0;  // times it lost its device or link
};
struct ControlCounts {
  std::uint64_t frames_stepped = 0;    // frames the frame step processed
  std::uint64_t periods = 0;           // control periods served (= packets produced)
  std::uint64_t no_input_periods = 0;  // periods without a new frame (packets flagged bit 3)
  std::uint64_t missed_periods = 0;    // deadlines skipped after a late wake-up (overruns)
  // Move events (docs/protocol.md, "Move events"): produced by the processor; each goes
  // out, is lost to the link, or is lost with its pose to a full packet queue.
  std::uint64_t events = 0;             // move events the processor produced
  std::uint64_t event_queue_drops = 0;  // move events lost to a full packet queue (in packet_queue_drops too)
};
struct OutputCounts {
  std::uint64_t packets_out = 0;     // pose packets the sink took whole
  std::uint64_t sink_failures = 0;   // pose packets lost to the link
  std::uint64_t events_out = 0;      // move-event packets the sink took whole
  std::uint64_t event_failures = 0;  // move-event packets lost to the link
};

// A snapshot of the loop: its counts, the queues' and the latencies.
struct LoopStats : AcquisitionCounts, ControlCounts, OutputCounts {
  std::uint64_t frame_queue_drops = 0;   // frames lost to a full acquisition queue
  std::uint64_t frames_superseded = 0;   // frames replaced by a newer one before their period
  std::uint64_t packet_queue_drops = 0;  // packets lost to a full output queue
  // End to end (frame arrival to its packet written by the sink), over packets
  // carrying a new frame, microseconds.
  std::int64_t latency_p50_us = 0;
  std::int64_t latency_p99_us = 0;
  std::int64_t latency_max_us = 0;
  // Control wake-up lateness after its deadline, microseconds.
  std::int64_t wake_p99_us = 0;
  std::int64_t wake_max_us = 0;
};

// One line (no newline) into out; returns its length. Never allocates.
std::size_t format_stats_line(const LoopStats& stats, char* out, std::size_t size) noexcept;

// Called by housekeeping with each stats line; must not throw.
using StatsLineFn = void (*)(const char* line) noexcept;

class ControlLoop {
 public:
  // All references must outlive the loop; gpio may be null. The step's tables define
  // the frame layout the source must deliver (checked by the caller at open).
  // Throws std::invalid_argument for options out of range (naming the option).
  ControlLoop(MocapSource& source, PeriodProcessor& processor, PoseSink& sink, Clock& clock, Gpio* gpio,
              const ControlLoopOptions& options);
  ControlLoop(const ControlLoop&) = delete;
  ControlLoop& operator=(const ControlLoop&) = delete;

  // Thread bodies; each returns when the run is over (see finished()).
  void run_acquisition() noexcept;
  void run_control() noexcept;
  // Control for a window of the run: restarts the deadline grid one period from now and
  // serves periods until the next deadline (or, unpaced, the clock) reaches end_ns.
  // Returns true when the window ended with the run still going; false once control is
  // done (as run_control ends). kata bench alternates such windows with a bare loop's.
  bool run_control_until(std::int64_t end_ns) noexcept;
  void run_output() noexcept;
  // Emits a stats line every period_s seconds (<= 0: none) until the run is over.
  void run_housekeeping(double period_s, StatsLineFn emit) noexcept;

  // Asks every activity to wind down: control stops at its next period, output sends
  // what is queued, acquisition returns after its current wait. Any thread.
  void request_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  // True once control has stopped (stop requested, max_frames stepped, or the source
  // ended and its queue drained) and output has sent everything queued.
  // Whether control sends the packets itself (ControlLoopOptions::send_on_control).
  bool sends_on_control() const noexcept { return options_.send_on_control; }
  bool finished() const noexcept {
    return control_done_.load(std::memory_order_acquire) && output_done_.load(std::memory_order_acquire);
  }
  bool control_done() const noexcept { return control_done_.load(std::memory_order_acquire); }

  LoopStats stats() const noexcept;
  // One of the histograms above; readable from any thread while the loop runs.
  const LatencyHistogram& latency(LoopLatency which) const noexcept {
    return latencies_[static_cast<std::size_t>(which)];
  }

  // ---- single steps (one thread per activity, or one thread for all in a test)
  // Acquisition: one next_frame call with the given timeout; a frame goes to the queue.
  SourceStatus acquire_once(std::int64_t timeout_ns) noexcept;
  // Control: sleeps to the next deadline, counting skipped ones.
  PeriodWake wait_period() noexcept;
  // Control: serves the period just woken for (one packet queued). False once the run
  // should end (then control_done() is true and nothing was produced).
  bool serve_period() noexcept;
  // Output: sends every queued packet; returns how many were taken from the queue.
  std::size_t drain_output() noexcept;

  // Restarts the deadline schedule one period from now (run_control does, so thread
  // start-up does not count as missed periods; a test driving wait_period need not).
  void restart_schedule() noexcept;

 private:
  struct Outgoing {
    PosePacket packet;
    bool fresh = false;  // carries a new frame (its latency is measured)
    // The frame's time stamps so far (clock ns), for the stage histograms.
    std::int64_t arrival_ns = 0;
    std::int64_t dequeue_ns = 0;
    std::int64_t step_end_ns = 0;
    bool has_event = false;  // a move event follows the pose packet
    MoveEvent event;
    std::uint32_t event_sequence = 0;
  };
  LatencyHistogram& latency_mut(LoopLatency which) noexcept { return latencies_[static_cast<std::size_t>(which)]; }
  static std::array<LatencyHistogram, kLoopLatencyCount> make_histograms(std::size_t bins,
                                                                         std::size_t wake_samples_kept);
  bool send_one(Outgoing& item) noexcept;
  void note_source_counters() noexcept;
  void finish_control() noexcept;

  MocapSource& source_;
  PeriodProcessor& processor_;
  PoseSink& sink_;
  Clock& clock_;
  Gpio* gpio_;
  ControlLoopOptions options_;

  SpscQueue<Frame> frames_;
  SpscQueue<Outgoing> packets_;
  std::array<LatencyHistogram, kLoopLatencyCount> latencies_;
  PeriodicTimer timer_;

  // Acquisition thread's own state.
  Frame current_scratch_{};

  // Control thread's own state.
  Frame current_{};
  std::uint32_t next_sequence_ = 0;
  std::uint32_t next_event_sequence_ = 0;
  bool button_was_pressed_ = false;

  // Output thread's own state.
  Outgoing outgoing_{};
  std::array<std::uint8_t, kPosePacketBytes> wire_{};
  std::array<std::uint8_t, kMoveEventPacketBytes> event_wire_{};

  std::atomic<bool> stop_{false};
  std::atomic<bool> source_ended_{false};
  std::atomic<bool> control_done_{false};
  std::atomic<bool> output_done_{false};
  // The counts behind stats(), a block per writing thread (engine/loop/counters.hpp).
  CountsOf<AcquisitionCounts> acquisition_counts_;
  CountsOf<ControlCounts> control_counts_;
  CountsOf<OutputCounts> output_counts_;
};

}  // namespace kata
