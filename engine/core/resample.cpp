#include "engine/core/resample.hpp"
#include <algorithm>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace kata {

namespace {
// Copies layout, rate and provenance; frames are appended by the caller.
Recording empty_like(const Recording& recording, MarkerLayout layout, double rate_hz) {
  Recording out(std::move(layout), rate_hz);
  out.source = recording.source;
  return out;
}

// resampled_frame_count() in double, which a huge rate cannot overflow; frames > 0.
double resampled_frames(std::size_t frames, double rate_hz, double target_hz) {
  const double duration = static_cast<double>(frames - 1) / rate_hz;
  // A tolerance keeps k / target that equals the last frame's time from being lost to
  // rounding (e.g. 120 -> 30 Hz).
  return std::floor(duration * target_hz + 1e-9) + 1.0;
}

// Frames [first, last) of a recording with every position passed through `move` and
// validity kept: the one copy loop behind slicing and turning.
template <class Move>
Recording copy_frames(const Recording& recording, std::size_t first, std::size_t last, Move move) {
  Recording out = empty_like(recording, recording.layout(), recording.rate_hz());
  const std::size_t markers = recording.marker_count();
  out.reserve_frames(last - first);
  std::vector<Vec3f> positions(markers);
  std::vector<bool> valid(markers);
  for (std::size_t f = first; f < last; ++f) {
    for (std::size_t m = 0; m < markers; ++m) {
      positions[m] = move(recording.position(f, m));
      valid[m] = recording.valid(f, m);
    }
    out.append_frame(positions, valid);
  }
  return out;
}

}  // namespace

std::size_t resampled_frame_count(std::size_t frames, double rate_hz, double target_hz) {
  if (frames == 0) return 0;
  return static_cast<std::size_t>(resampled_frames(frames, rate_hz, target_hz));
}

Recording resample(const Recording& recording, double target_hz) {
  if (!(target_hz > 0.0) || !std::isfinite(target_hz)) {
    throw std::invalid_argument("resample: the rate must be a positive number of Hz");
  }
  Recording out = empty_like(recording, recording.layout(), target_hz);
  const std::size_t frames = recording.frame_count();
  if (frames == 0) return out;
  const std::size_t markers = recording.marker_count();
  const double wanted = resampled_frames(frames, recording.rate_hz(), target_hz);
  // No more than the file readers accept of a recording (1 GiB): a rate typed with a
  // few zeros too many is refused, not a machine's memory taken.
  constexpr double kMaxResampledBytes = double(std::size_t{1} << 30);
  const double bytes = wanted * double(markers) * double(sizeof(Vec3f) + 1);
  if (bytes > kMaxResampledBytes) {
    char what[200];
    std::snprintf(what, sizeof what,
                  "resample: %zu frames at %g Hz to %g Hz would be %.3g frames of %zu markers (%.3g GiB), more than "
                  "the 1 GiB kata holds of a recording",
                  frames, recording.rate_hz(), target_hz, wanted, markers, bytes / kMaxResampledBytes);
    throw std::invalid_argument(what);
  }
  const auto count = static_cast<std::size_t>(wanted);
  out.reserve_frames(count);
  std::vector<Vec3f> positions(markers);
  std::vector<bool> valid(markers);
  for (std::size_t k = 0; k < count; ++k) {
    const double source_index = static_cast<double>(k) * recording.rate_hz() / target_hz;
    auto lower = static_cast<std::size_t>(std::floor(source_index + 1e-9));
    lower = std::min(lower, frames - 1);
    const double fraction = std::max(0.0, source_index - static_cast<double>(lower));
    const bool exact = fraction < 1e-9 || lower + 1 >= frames;
    for (std::size_t m = 0; m < markers; ++m) {
      if (exact) {
        positions[m] = recording.position(lower, m);
        valid[m] = recording.valid(lower, m);
      } else {
        const auto w = static_cast<float>(fraction);
        positions[m] = (1.0f - w) * recording.position(lower, m) + w * recording.position(lower + 1, m);
        valid[m] = recording.valid(lower, m) && recording.valid(lower + 1, m);
      }
    }
    out.append_frame(positions, valid);
  }
  return out;
}

Recording select_markers(const Recording& recording, const std::vector<std::string>& labels,
                         const std::vector<std::string>& renamed) {
  if (!renamed.empty() && renamed.size() != labels.size()) {
    throw std::invalid_argument("select_markers: " + std::to_string(renamed.size()) + " new labels for " +
                                std::to_string(labels.size()) + " markers");
  }
  const std::vector<std::string>& out_labels = renamed.empty() ? labels : renamed;
  for (std::size_t i = 0; i < out_labels.size(); ++i) {
    if (std::find(out_labels.begin(), out_labels.begin() + static_cast<std::ptrdiff_t>(i), out_labels[i]) !=
        out_labels.begin() + static_cast<std::ptrdiff_t>(i)) {
      throw std::invalid_argument("marker label '" + out_labels[i] + "' would appear twice");
    }
  }
  std::vector<std::size_t> index;
  for (const std::string& label : labels) {
    const int i = recording.layout().find(label);
    if (i < 0) {
      std::string known;
      for (const std::string& l : recording.layout().labels) known += (known.empty() ? "" : " ") + l;
      throw std::invalid_argument("no marker '" + label + "' in the recording; its markers are: " + known);
    }
    const auto at = std::find(index.begin(), index.end(), static_cast<std::size_t>(i));
    if (at != index.end()) {
      throw std::invalid_argument("markers '" + labels[static_cast<std::size_t>(at - index.begin())] + "' and '" +
                                  label + "' would both be read from '" + recording.layout().labels[i] + "'");
    }
    index.push_back(static_cast<std::size_t>(i));
  }
  MarkerLayout layout;
  layout.labels = out_labels;
  Recording out = empty_like(recording, layout, recording.rate_hz());
  out.reserve_frames(recording.frame_count());
  std::vector<Vec3f> positions(index.size());
  std::vector<bool> valid(index.size());
  for (std::size_t f = 0; f < recording.frame_count(); ++f) {
    for (std::size_t k = 0; k < index.size(); ++k) {
      positions[k] = recording.position(f, index[k]);
      valid[k] = recording.valid(f, index[k]);
    }
    out.append_frame(positions, valid);
  }
  return out;
}

Recording slice_frames(const Recording& recording, std::size_t first, std::size_t last) {
  last = std::min(last, recording.frame_count());
  first = std::min(first, last);
  return copy_frames(recording, first, last, [](const Vec3f& p) { return p; });
}

Recording turn_about_vertical(const Recording& recording, double degrees) {
  if (!std::isfinite(degrees)) throw std::invalid_argument("turn: the angle must be a finite number of degrees");
  const double radians = degrees * std::numbers::pi / 180.0;
  const double c = std::cos(radians), s = std::sin(radians);
  return copy_frames(recording, 0, recording.frame_count(), [c, s](const Vec3f& p) {
    return Vec3f(static_cast<float>(c * p.x() - s * p.y()), static_cast<float>(s * p.x() + c * p.y()), p.z());
  });
}

}  // namespace kata
