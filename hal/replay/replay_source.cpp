#include "hal/replay/replay_source.hpp"

#include <cmath>
#include <stdexcept>

#include "engine/core/resample.hpp"

namespace kata {
namespace {

std::string joined(const std::vector<std::string>& labels) {
  std::string out;
  for (const auto& label : labels) {
    if (!out.empty()) out += ", ";
    out += label;
  }
  return out;
}

}  // namespace

ReplaySource::ReplaySource(const std::string& path, const std::vector<std::string>& labels, Clock& clock,
                           const ReplayOptions& options)
    : ReplaySource(read_recording(path, options.read), path, labels, clock, options) {}

ReplaySource::ReplaySource(const Recording& recording, const std::string& name, const std::vector<std::string>& labels,
                           Clock& clock, const ReplayOptions& options)
    : options_(options), clock_(clock) {
  const std::string where = "replay " + name + ": ";
  if (recording.frame_count() == 0) throw std::invalid_argument(where + "the recording has no frames");
  if (!(recording.rate_hz() > 0.0) || !std::isfinite(recording.rate_hz())) {
    throw std::invalid_argument(where + "the recording has no valid frame rate");
  }
  if (options.rate_hz && (!(*options.rate_hz > 0.0) || !std::isfinite(*options.rate_hz))) {
    throw std::invalid_argument(where + "replay rate must be a positive number of Hz");
  }
  // No labels: every marker of the file, in its order.
  const std::vector<std::string>& wanted = labels.empty() ? recording.layout().labels : labels;
  if (wanted.empty()) throw std::invalid_argument(where + "the recording has no markers");
  if (wanted.size() > kMaxMarkers) {
    throw std::invalid_argument(where + std::to_string(wanted.size()) + " markers; a frame holds at most " +
                                std::to_string(kMaxMarkers));
  }
  for (const auto& label : wanted) {
    if (recording.layout().find(label) < 0) {
      throw std::invalid_argument(where + "marker '" + label +
                                  "' (wanted by the tables) is not in the recording; it has " +
                                  std::to_string(recording.marker_count()) + ": " + joined(recording.layout().labels));
    }
  }
  const Recording selected = select_markers(recording, wanted);
  // Resampled only when the rate differs, as kata eval does, so both see the same frames.
  const Recording played =
      options.rate_hz && *options.rate_hz != selected.rate_hz() ? resample(selected, *options.rate_hz) : selected;
  if (played.frame_count() == 0) throw std::invalid_argument(where + "no frames left after resampling");
  layout_ = played.layout();
  rate_hz_ = played.rate_hz();
  frames_.reserve(played.frame_count());
  for (std::size_t i = 0; i < played.frame_count(); ++i) frames_.push_back(played.frame(i));
}

SourceStatus ReplaySource::next_frame(Frame& out, std::int64_t timeout_ns) noexcept {
  const std::uint64_t count = frames_.size();
  if (!options_.loop && next_index_ >= count) return SourceStatus::kEnd;
  const std::int64_t now = clock_.now_ns();
  if (options_.pacing == ReplayPacing::kOwnRate) {
    if (!started_) {
      started_ = true;
      start_ns_ = now;
    }
    // Due times from the index (not by adding periods), so rounding never accumulates.
    const auto due =
        start_ns_ + static_cast<std::int64_t>(std::llround(static_cast<double>(next_index_) * 1e9 / rate_hz_));
    const std::int64_t give_up = now + (timeout_ns > 0 ? timeout_ns : 0);
    if (due > give_up) {
      clock_.sleep_until(give_up);
      return SourceStatus::kTimeout;
    }
    clock_.sleep_until(due);
  }
  out = frames_[next_index_ % count];
  out.capture_time_ns = clock_.now_ns();
  out.sequence = next_index_;
  ++next_index_;
  delivered_.store(delivered_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  return SourceStatus::kFrame;
}

SourceCounters ReplaySource::counters() const noexcept {
  SourceCounters c;
  c.frames = delivered_.load(std::memory_order_relaxed);
  return c;
}

}  // namespace kata
