#include "engine/loop/control_loop.hpp"
#include "engine/protocol/link_log.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace kata {
namespace {

// Unpaced control's wait for room in the packet queue.
constexpr std::int64_t kUnpacedBackoffNs = 20'000;

const ControlLoopOptions& checked(const ControlLoopOptions& options) {
  period_ns_for_rate(options.rate_hz);
  if (options.frame_queue_capacity == 0) throw std::invalid_argument("frame queue capacity must be at least 1");
  if (options.packet_queue_capacity == 0) throw std::invalid_argument("packet queue capacity must be at least 1");
  if (options.source_timeout_ns <= 0) throw std::invalid_argument("source timeout must be positive");
  if (options.output_poll_ns <= 0) throw std::invalid_argument("output poll interval must be positive");
  if (options.latency_bins_us == 0) throw std::invalid_argument("latency histogram needs at least one bin");
  return options;
}

}  // namespace

std::array<LatencyHistogram, kLoopLatencyCount> ControlLoop::make_histograms(std::size_t bins,
                                                                             std::size_t wake_samples_kept) {
  static_assert(static_cast<std::size_t>(LoopLatency::kWakeLateness) == 0, "the wake-up histogram is the first");
  return {LatencyHistogram(bins, wake_samples_kept), LatencyHistogram(bins), LatencyHistogram(bins),
          LatencyHistogram(bins), LatencyHistogram(bins)};
}

ControlLoop::ControlLoop(MocapSource& source, PeriodProcessor& processor, PoseSink& sink, Clock& clock, Gpio* gpio,
                         const ControlLoopOptions& options)
    : source_(source),
      processor_(processor),
      sink_(sink),
      clock_(clock),
      gpio_(gpio),
      options_(checked(options)),
      frames_(options.frame_queue_capacity),
      packets_(options.packet_queue_capacity),
      latencies_(make_histograms(options_.latency_bins_us, options_.wake_samples_kept)),
      timer_(clock, period_ns_for_rate(options.rate_hz), latency_mut(LoopLatency::kWakeLateness)) {}

void ControlLoop::restart_schedule() noexcept { timer_.restart(clock_.now_ns() + timer_.schedule().period_ns()); }

SourceStatus ControlLoop::acquire_once(std::int64_t timeout_ns) noexcept {
  Frame& frame = current_scratch_;
  const SourceStatus status = source_.next_frame(frame, timeout_ns);
  note_source_counters();
  if (status == SourceStatus::kFrame) {
    acquisition_counts_.bump(&AcquisitionCounts::frames_in);
    frames_.push_or_drop_newest(frame);
  } else if (status == SourceStatus::kEnd) {
    source_ended_.store(true, std::memory_order_release);
  }
  return status;
}

void ControlLoop::note_source_counters() noexcept {
  // Copied on the thread that reads the source, so stats() never calls into the source
  // from another thread (a port's counters() need not be thread-safe).
  const SourceCounters c = source_.counters();
  acquisition_counts_.store(&AcquisitionCounts::bad_input, c.bad_input);
  acquisition_counts_.store(&AcquisitionCounts::source_disconnects, c.disconnects);
}

void ControlLoop::run_acquisition() noexcept {
  while (!stop_.load(std::memory_order_relaxed) && !control_done()) {
    if (acquire_once(options_.source_timeout_ns) == SourceStatus::kEnd) return;
  }
}

PeriodWake ControlLoop::wait_period() noexcept {
  const PeriodWake wake = timer_.wait_next();
  if (wake.skipped != 0) control_counts_.bump(&ControlCounts::missed_periods, wake.skipped);
  return wake;
}

void ControlLoop::finish_control() noexcept {
  if (gpio_ != nullptr) gpio_->set_status_led(false);
  control_done_.store(true, std::memory_order_release);
}

bool ControlLoop::serve_period() noexcept {
  if (control_done()) return false;
  if (stop_.load(std::memory_order_relaxed) ||
      (options_.max_frames != 0 && control_counts_.load(&ControlCounts::frames_stepped) >= options_.max_frames)) {
    finish_control();
    return false;
  }
  PeriodInput input;
  if (gpio_ != nullptr) {
    const bool pressed = gpio_->button_pressed();
    input.button_pressed = pressed && !button_was_pressed_;
    button_was_pressed_ = pressed;
  }

  bool fresh = false;
  if (options_.source_paced_by_loop) {
    const SourceStatus status = source_.next_frame(current_, 0);
    note_source_counters();
    if (status == SourceStatus::kFrame) {
      acquisition_counts_.bump(&AcquisitionCounts::frames_in);
      fresh = true;
    } else if (status == SourceStatus::kEnd) {
      source_ended_.store(true, std::memory_order_release);
    }
  } else {
    fresh = frames_.pop_latest(current_);
  }

  if (!fresh && source_ended_.load(std::memory_order_acquire) && frames_.empty_approx()) {
    // Everything the source had was stepped: the run is over (no trailing no-input packet).
    finish_control();
    return false;
  }

  Outgoing item;
  PeriodResult result;
  input.frame = fresh ? &current_ : nullptr;
  input.now_ns = clock_.now_ns();
  if (fresh) {
    item.arrival_ns = current_.capture_time_ns;
    item.dequeue_ns = input.now_ns;
  }
  processor_.process(input, result);
  if (fresh) {
    item.step_end_ns = clock_.now_ns();
    control_counts_.bump(&ControlCounts::frames_stepped);
  } else {
    control_counts_.bump(&ControlCounts::no_input_periods);
  }
  item.packet = make_pose_packet(result.pose, next_sequence_++, 0);
  item.fresh = fresh;
  item.has_event = result.has_event;
  if (result.has_event) {
    item.event = result.event;
    item.event_sequence = next_event_sequence_++;
    control_counts_.bump(&ControlCounts::events);
  }
  if (options_.send_on_control) {
    send_one(item);
  } else if (!packets_.push_or_drop_newest(item) && item.has_event) {
    control_counts_.bump(&ControlCounts::event_queue_drops);
  }
  control_counts_.bump(&ControlCounts::periods);
  if (gpio_ != nullptr) gpio_->set_status_led(true);
  return true;
}

void ControlLoop::run_control() noexcept {
  // The grid starts when the thread does: its creation and setup are not overruns.
  run_control_until(INT64_MAX);
}

bool ControlLoop::run_control_until(std::int64_t end_ns) noexcept {
  restart_schedule();
  for (;;) {
    if (stop_.load(std::memory_order_relaxed)) {
      finish_control();
      return false;
    }
    if (options_.unpaced) {
      // Back to back, but never faster than output sends: with the packet queue full,
      // control waits for room, so the sustained rate is the whole pipeline's and
      // nothing is dropped for speed alone.
      while (packets_.size_approx() >= packets_.capacity() && !stop_.load(std::memory_order_relaxed) &&
             clock_.now_ns() < end_ns) {
        clock_.sleep_until(clock_.now_ns() + kUnpacedBackoffNs);
      }
      if (clock_.now_ns() >= end_ns) return true;
    } else {
      if (timer_.schedule().deadline_ns() >= end_ns) return true;
      wait_period();
    }
    if (!serve_period()) return false;
  }
}

bool ControlLoop::send_one(Outgoing& item) noexcept {
  const std::int64_t now = clock_.now_ns();
  item.packet.send_time_ns = now > 0 ? static_cast<std::uint64_t>(now) : 0;
  encode_pose_packet(item.packet, std::span<std::uint8_t, kPosePacketBytes>(wire_));
  sink_.mark_step_end(item.fresh ? item.step_end_ns : -1);
  const bool sent = sink_.send(wire_);
  output_counts_.bump(sent ? &OutputCounts::packets_out : &OutputCounts::sink_failures);
  if (sent) {
    if (gpio_ != nullptr) gpio_->toggle_latency_pin();
    if (item.fresh) {
      const std::int64_t written_ns = clock_.now_ns();
      latency_mut(LoopLatency::kArrivalToDequeue).record(item.dequeue_ns - item.arrival_ns);
      latency_mut(LoopLatency::kDequeueToStepEnd).record(item.step_end_ns - item.dequeue_ns);
      latency_mut(LoopLatency::kStepEndToWritten).record(written_ns - item.step_end_ns);
      latency_mut(LoopLatency::kArrivalToWritten).record(written_ns - item.arrival_ns);
    }
  }
  if (item.has_event) {
    // After its pose, whether that went out or not: the event is news of its own.
    const std::int64_t event_now = clock_.now_ns();
    encode_move_event_packet(make_move_event_packet(item.event, item.event_sequence, item.packet.sequence, event_now),
                             std::span<std::uint8_t, kMoveEventPacketBytes>(event_wire_));
    output_counts_.bump(sink_.send(event_wire_) ? &OutputCounts::events_out : &OutputCounts::event_failures);
  }
  return sent;
}

std::size_t ControlLoop::drain_output() noexcept {
  std::size_t taken = 0;
  while (packets_.try_pop(outgoing_)) {
    send_one(outgoing_);
    ++taken;
  }
  return taken;
}

void ControlLoop::run_output() noexcept {
  // Control sends: nothing ever comes through the queue; wait for the end of the run.
  constexpr std::int64_t kIdleCheckNs = 10'000'000;
  while (options_.send_on_control && !control_done()) clock_.sleep_until(clock_.now_ns() + kIdleCheckNs);
  for (;;) {
    // Read the flag before draining: whatever control queued before it finished is
    // then certainly drained by this pass.
    const bool control_finished = control_done();
    if (drain_output() == 0) {
      if (control_finished) break;
      // A poll, not a futex wait that control would end: measured on this 2-core VM a
      // futex wake reaches an idle vCPU late (end-to-end p99 1.2-3.0 ms against
      // 0.23 ms polling; docs/benchmarks.md), while the poll keeps it responsive.
      clock_.sleep_until(clock_.now_ns() + options_.output_poll_ns);
    }
  }
  output_done_.store(true, std::memory_order_release);
}

void ControlLoop::run_housekeeping(double period_s, StatsLineFn emit) noexcept {
  // Sleeps in short slices so the end of a run is noticed promptly.
  constexpr std::int64_t kSliceNs = 50'000'000;
  const std::int64_t period_ns =
      period_s > 0.0 && emit != nullptr ? static_cast<std::int64_t>(std::llround(period_s * 1e9)) : 0;
  std::int64_t next_ns = clock_.now_ns() + period_ns;
  char line[512];
  while (!finished()) {
    const std::int64_t now = clock_.now_ns();
    if (period_ns > 0 && now >= next_ns) {
      format_stats_line(stats(), line, sizeof line);
      emit(line);
      next_ns += period_ns;
      if (next_ns <= now) next_ns = now + period_ns;
    }
    drain_link_log();  // the adapters' fault lines, queued on their threads (link_log.hpp)
    std::int64_t wake = now + kSliceNs;
    if (period_ns > 0 && next_ns < wake) wake = next_ns;
    clock_.sleep_until(wake);
  }
}

LoopStats ControlLoop::stats() const noexcept {
  LoopStats s;
  static_cast<AcquisitionCounts&>(s) = acquisition_counts_.snapshot();
  static_cast<ControlCounts&>(s) = control_counts_.snapshot();
  // The loop's own counts, not the sink's: the sink counts both packet kinds.
  static_cast<OutputCounts&>(s) = output_counts_.snapshot();
  const SpscCounters frame_queue = frames_.counters();
  s.frame_queue_drops = frame_queue.dropped_newest;
  s.frames_superseded = frame_queue.superseded;
  s.packet_queue_drops = packets_.counters().dropped_newest;
  const LatencyHistogram& end_to_end = latency(LoopLatency::kArrivalToWritten);
  const LatencyHistogram& wake = latency(LoopLatency::kWakeLateness);
  s.latency_p50_us = end_to_end.percentile_us(0.50);
  s.latency_p99_us = end_to_end.percentile_us(0.99);
  s.latency_max_us = end_to_end.max_ns() / 1000;
  s.wake_p99_us = wake.percentile_us(0.99);
  s.wake_max_us = wake.max_ns() / 1000;
  return s;
}

std::size_t format_stats_line(const LoopStats& s, char* out, std::size_t size) noexcept {
  if (size == 0) return 0;
  const int n = std::snprintf(out, size,
                              "stats: frames in %" PRIu64 " stepped %" PRIu64 " | packets out %" PRIu64 " of %" PRIu64
                              " periods (no input %" PRIu64 ") | drops: frame queue %" PRIu64 " superseded %" PRIu64
                              " packet queue %" PRIu64 " link %" PRIu64 " | overruns %" PRIu64 " | bad input %" PRIu64
                              " disconnects %" PRIu64 " | events %" PRIu64 " out %" PRIu64 " | latency us p50 %" PRId64
                              " p99 %" PRId64 " max %" PRId64 " | wake-up us p99 %" PRId64 " max %" PRId64,
                              s.frames_in, s.frames_stepped, s.packets_out, s.periods, s.no_input_periods,
                              s.frame_queue_drops, s.frames_superseded, s.packet_queue_drops, s.sink_failures,
                              s.missed_periods, s.bad_input, s.source_disconnects, s.events, s.events_out,
                              s.latency_p50_us, s.latency_p99_us, s.latency_max_us, s.wake_p99_us, s.wake_max_us);
  if (n < 0) {
    out[0] = '\0';
    return 0;
  }
  return static_cast<std::size_t>(n) < size ? static_cast<std::size_t>(n) : size - 1;
}

}  // namespace kata
