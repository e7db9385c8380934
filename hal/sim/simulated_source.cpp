#include "hal/sim/simulated_source.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace kata {

namespace {

std::int64_t start_time(const SimulatedSourceOptions& options, Clock& clock) {
  return options.start_ns == SimulatedSourceOptions::kStartNow ? clock.now_ns() : options.start_ns;
}

}  // namespace

SimulatedSource::SimulatedSource(const Recording& recording, Clock& clock, SimulatedSourceOptions options)
    : layout_(recording.layout()),
      rate_hz_(recording.rate_hz()),
      clock_(clock),
      options_(std::move(options)),
      start_ns_(start_time(options_, clock)) {
  if (recording.frame_count() == 0) throw std::invalid_argument("SimulatedSource: the recording has no frames");
  if (!(rate_hz_ > 0.0)) throw std::invalid_argument("SimulatedSource: the recording has no frame rate");
  if (recording.marker_count() > kMaxMarkers) {
    throw std::invalid_argument("SimulatedSource: the recording has " + std::to_string(recording.marker_count()) +
                                " markers, a frame holds " + std::to_string(kMaxMarkers));
  }
  frames_.reserve(recording.frame_count());
  for (std::size_t i = 0; i < recording.frame_count(); ++i) frames_.push_back(recording.frame(i));
}

SimulatedSource::SimulatedSource(MarkerLayout layout, double rate_hz, Generator generator, Clock& clock,
                                 SimulatedSourceOptions options)
    : layout_(std::move(layout)),
      rate_hz_(rate_hz),
      clock_(clock),
      options_(std::move(options)),
      generator_(std::move(generator)),
      start_ns_(start_time(options_, clock)) {
  if (!(rate_hz_ > 0.0)) throw std::invalid_argument("SimulatedSource: the rate must be positive");
  if (!generator_) throw std::invalid_argument("SimulatedSource: no generator");
  if (layout_.count() > kMaxMarkers) throw std::invalid_argument("SimulatedSource: too many markers for a frame");
  options_.loop = false;
}

std::int64_t SimulatedSource::next_due_ns() const noexcept {
  return start_ns_ + std::llround(static_cast<double>(next_index_) * 1e9 / rate_hz_);
}

const FrameGap* SimulatedSource::gap_at(std::uint64_t index) const noexcept {
  for (const FrameGap& gap : options_.gaps) {
    if (index >= gap.first_frame && index - gap.first_frame < gap.frame_count) return &gap;
  }
  return nullptr;
}

bool SimulatedSource::fill(std::uint64_t index, Frame& out) noexcept {
  if (generator_) return generator_(index, out);
  if (index >= frames_.size() && !options_.loop) return false;
  out = frames_[index % frames_.size()];
  return true;
}

SourceStatus SimulatedSource::next_frame(Frame& out, std::int64_t timeout_ns) noexcept {
  if (ended_) return SourceStatus::kEnd;
  const std::int64_t give_up_ns = clock_.now_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  for (;;) {
    const std::int64_t due = next_due_ns();
    if (due > give_up_ns) {
      clock_.sleep_until(give_up_ns);
      return SourceStatus::kTimeout;
    }
    clock_.sleep_until(due);
    const std::uint64_t index = next_index_++;
    if (const FrameGap* gap = gap_at(index)) {
      if (gap->bad_input) ++counters_.bad_input;
      continue;  // withheld: this frame never arrives
    }
    if (!fill(index, out)) {
      ended_ = true;
      return SourceStatus::kEnd;
    }
    out.capture_time_ns = clock_.now_ns();
    out.sequence = index;
    ++counters_.frames;
    return SourceStatus::kFrame;
  }
}

}  // namespace kata
