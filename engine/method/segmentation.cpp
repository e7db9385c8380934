#include "engine/method/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/synth/minimum_jerk_actor.hpp"

namespace kata {

namespace {

// Fractions of a minimum-jerk bell (speed 30 tau^2 (1 - tau)^2, peak 1.875 at 0.5):
// 16 tau^2 (1 - tau)^2 = 1/2 at tau = 0.2294 and 0.7706, so its half-maximum width
// is 0.5412 of its duration.
constexpr double kHalfRiseTau = 0.229402;
constexpr double kHalfWidthFraction = 1.0 - 2.0 * kHalfRiseTau;

// Speed at (continuous) frame t of a unit minimum-jerk stroke over [0, duration],
// after a centred moving average of `window` frames and central differencing, as the
// analysis computes it from sampled positions.
double observed_speed(double t, double duration, int window) {
  const int half = window / 2;
  const auto smoothed = [&](double u) {
    double sum = 0;
    for (int k = -half; k <= half; ++k) sum += minimum_jerk((u + k) / duration);
    return sum / window;
  };
  return (smoothed(t + 1) - smoothed(t - 1)) / 2;
}

// Where, in frames from the true start, the observed bell first reaches half its peak.
double observed_half_rise(double duration, int window) {
  const double centre = duration / 2;
  const double half_peak = observed_speed(centre, duration, window) / 2;
  double lo = centre - duration / 2 - window - 1, hi = centre;  // speed(lo) = 0 < half <= speed(hi)
  for (int i = 0; i < 60; ++i) {
    const double mid = (lo + hi) / 2;
    (observed_speed(mid, duration, window) < half_peak ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

// The true duration whose observed half-maximum width is `width` (inverse of
// observed_half_width, by bisection: the width grows with the duration).
double duration_for_observed_width(double width, int window) {
  double lo = 0.5, hi = std::max(4.0, 4.0 * width);
  if (observed_half_width(lo, window) >= width) return lo;
  for (int i = 0; i < 60; ++i) {
    const double mid = (lo + hi) / 2;
    (observed_half_width(mid, window) < width ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

std::vector<double> moving_average(const std::vector<double>& x, int window) {
  const int half = window / 2;
  const auto n = static_cast<int>(x.size());
  std::vector<double> out(x.size());
  for (int t = 0; t < n; ++t) {
    double sum = 0;
    int count = 0;
    for (int k = std::max(0, t - half); k <= std::min(n - 1, t + half); ++k) {
      sum += x[static_cast<std::size_t>(k)];
      ++count;
    }
    out[static_cast<std::size_t>(t)] = sum / count;
  }
  return out;
}

}  // namespace

double observed_half_width(double duration, int window) {
  return duration - 2.0 * observed_half_rise(duration, window);
}

std::size_t Segmentation::moving_count() const {
  return static_cast<std::size_t>(
      std::count_if(primitives.begin(), primitives.end(), [](const Primitive& p) { return p.moving; }));
}

GroupSeries group_series(const Recording& recording, const ResolvedGroups& groups, int window) {
  if (window < 1 || window % 2 == 0)
    throw std::invalid_argument("smoothing window must be an odd number of frames >= 1");
  GroupSeries out;
  out.rate_hz = recording.rate_hz();
  out.names = groups.names;
  const std::size_t n = recording.frame_count();
  for (std::size_t g = 0; g < groups.size(); ++g) {
    // Mean of the valid members; frames with none are bridged afterwards.
    std::vector<Eigen::Vector3d> mean(n, Eigen::Vector3d::Zero());
    std::vector<char> have(n, 0);
    for (std::size_t f = 0; f < n; ++f) {
      int count = 0;
      for (std::size_t m : groups.markers[g]) {
        if (!recording.valid(f, m)) continue;
        mean[f] += recording.position(f, m).cast<double>();
        ++count;
      }
      if (count > 0) {
        mean[f] /= count;
        have[f] = 1;
      }
    }
    const auto first = std::find(have.begin(), have.end(), 1);
    if (first == have.end()) throw std::invalid_argument("marker group '" + groups.names[g] + "' is never visible");
    std::size_t last_valid = static_cast<std::size_t>(first - have.begin());
    for (std::size_t f = 0; f < last_valid; ++f) mean[f] = mean[last_valid];
    for (std::size_t f = last_valid + 1; f < n; ++f) {
      if (!have[f]) continue;
      for (std::size_t k = last_valid + 1; k < f; ++k) {
        const double w = static_cast<double>(k - last_valid) / static_cast<double>(f - last_valid);
        mean[k] = (1 - w) * mean[last_valid] + w * mean[f];
      }
      last_valid = f;
    }
    for (std::size_t f = last_valid + 1; f < n; ++f) mean[f] = mean[last_valid];

    std::vector<Eigen::Vector3d> smooth(n);
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<double> x(n);
      for (std::size_t f = 0; f < n; ++f) x[f] = mean[f][axis];
      const std::vector<double> s = moving_average(x, window);
      for (std::size_t f = 0; f < n; ++f) smooth[f][axis] = s[f];
    }
    std::vector<double> speed(n, 0.0);
    for (std::size_t f = 0; f < n; ++f) {
      const std::size_t a = f == 0 ? 0 : f - 1, b = std::min(n - 1, f + 1);
      if (b > a) speed[f] = (smooth[b] - smooth[a]).norm() * out.rate_hz / static_cast<double>(b - a);
    }
    out.position.push_back(std::move(smooth));
    out.speed.push_back(std::move(speed));
  }
  return out;
}

std::vector<BellWaveform> detect_waveforms(const std::vector<double>& s, int group, const SegmentationParams& params) {
  std::vector<BellWaveform> out;
  const std::size_t n = s.size();
  if (n < 3) return out;
  std::vector<std::size_t> peaks;
  for (std::size_t t = 1; t + 1 < n; ++t) {
    if (s[t] > s[t - 1] && s[t] >= s[t + 1]) peaks.push_back(t);
  }
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    const std::size_t t = peaks[i];
    // Bases: the lowest point between this peak and the nearest higher peak each side
    // (its topographic bases), so a noise wiggle on a flank does not cut the bell.
    std::size_t left_limit = 0, right_limit = n - 1;
    for (std::size_t k = i; k-- > 0;) {
      if (s[peaks[k]] >= s[t]) {
        left_limit = peaks[k];
        break;
      }
    }
    for (std::size_t k = i + 1; k < peaks.size(); ++k) {
      if (s[peaks[k]] > s[t]) {
        right_limit = peaks[k];
        break;
      }
    }
    const auto lowest = [&](std::size_t a, std::size_t b) {
      std::size_t best = a;
      for (std::size_t k = a; k <= b; ++k) best = s[k] < s[best] ? k : best;
      return best;
    };
    const std::size_t base_left = lowest(left_limit, t), base_right = lowest(t, right_limit);

    // Rest points from the half-maximum crossings and the minimum-jerk shape: they are
    // well defined under noise, where the speed at rest is a noisy floor whose minimum
    // lies anywhere. The bases bound them.
    const double half = s[t] / 2;
    double rise = -1, fall = -1;
    for (std::size_t k = t; k > base_left; --k) {
      if (s[k - 1] < half) {
        rise = static_cast<double>(k - 1) + (half - s[k - 1]) / (s[k] - s[k - 1]);
        break;
      }
    }
    for (std::size_t k = t; k < base_right; ++k) {
      if (s[k + 1] < half) {
        fall = static_cast<double>(k) + (s[k] - half) / (s[k] - s[k + 1]);
        break;
      }
    }
    BellWaveform w;
    w.group = group;
    w.peak_time = static_cast<double>(t);
    w.peak_speed = s[t];
    w.start = static_cast<double>(base_left);
    w.end = static_cast<double>(base_right);
    if (rise >= 0 || fall >= 0) {
      const double tt = static_cast<double>(t);
      const double width = rise >= 0 && fall >= 0 ? fall - rise : 2 * (rise >= 0 ? tt - rise : fall - tt);
      double duration = width / kHalfWidthFraction, lead = kHalfRiseTau * duration;
      if (params.compensate_widening) {
        duration = duration_for_observed_width(width, params.smoothing_window);
        lead = observed_half_rise(duration, params.smoothing_window);
      }
      const double centre = rise >= 0 && fall >= 0 ? (rise + fall) / 2 : tt;
      const double start = rise >= 0 ? rise - lead : centre - duration / 2;
      const double end = fall >= 0 ? fall + lead : centre + duration / 2;
      w.start = std::clamp(start, static_cast<double>(base_left), tt);
      w.end = std::clamp(end, tt, static_cast<double>(base_right));
    }
    out.push_back(w);
  }
  return out;
}

bool passes_mdpp(const BellWaveform& w, const SegmentationParams& params, double rate_hz) {
  const bool short_one = w.duration_frames() / rate_hz < params.min_duration_s;
  const bool slow_one = w.peak_speed < params.min_peak_speed;
  return params.rule == MdppRule::kAnd ? !(short_one && slow_one) : !(short_one || slow_one);
}

namespace {

// A moving primitive shorter than min_frames grows into the rest beside it: it takes
// frames from the rest after it, then from the rest before it (a rest used up entirely
// is absorbed). A stroke's onset and its
// settling are rest-like, so the travel distance of its objective stays monotonic.
// Only where no rest is beside it, or the rests are too short, it merges with the
// shorter moving neighbour (the merged one is defined by the faster waveform): two
// strokes in one primitive, whose objective may no longer be monotonic, but one that
// can be fitted. Shortest first, until none is short or one primitive is left.
void lengthen_short_primitives(Segmentation& seg, std::size_t min_frames) {
  const auto length = [](const Primitive& p) { return p.end - p.start; };
  const auto rebuild_split_points = [&]() {
    seg.split_points.clear();
    for (std::size_t k = 1; k < seg.primitives.size(); ++k) seg.split_points.push_back(seg.primitives[k].start);
  };
  while (seg.primitives.size() > 1) {
    std::size_t i = seg.primitives.size();
    for (std::size_t k = 0; k < seg.primitives.size(); ++k) {
      const Primitive& p = seg.primitives[k];
      if (p.moving && length(p) < min_frames && (i == seg.primitives.size() || length(p) < length(seg.primitives[i]))) {
        i = k;
      }
    }
    if (i == seg.primitives.size()) break;
    Primitive& p = seg.primitives[i];
    std::size_t deficit = min_frames - length(p);
    if (i + 1 < seg.primitives.size() && !seg.primitives[i + 1].moving) {
      Primitive& rest = seg.primitives[i + 1];
      const std::size_t take = std::min(deficit, length(rest));
      p.end += take;
      rest.start += take;
      deficit -= take;
    }
    if (deficit > 0 && i > 0 && !seg.primitives[i - 1].moving) {
      Primitive& rest = seg.primitives[i - 1];
      const std::size_t take = std::min(deficit, length(rest));
      p.start -= take;
      rest.end -= take;
      deficit -= take;
    }
    const std::size_t grown_start = p.start;
    std::erase_if(seg.primitives, [&](const Primitive& q) { return length(q) == 0; });
    if (deficit == 0) continue;
    // Still short: the rests beside it are used up. Merge with a moving neighbour; with
    // none (two rests in a row), the next round grows it into the rest now beside it.
    // Every round lengthens a primitive or removes one, so this ends.
    std::size_t j = 0;
    while (seg.primitives[j].start != grown_start) ++j;
    const bool left = j > 0 && seg.primitives[j - 1].moving;
    const bool right = j + 1 < seg.primitives.size() && seg.primitives[j + 1].moving;
    if (!left && !right) continue;
    const std::size_t other = left && right
                                  ? (length(seg.primitives[j - 1]) <= length(seg.primitives[j + 1]) ? j - 1 : j + 1)
                              : left ? j - 1
                                     : j + 1;
    const std::size_t first = std::min(j, other);
    Primitive& a = seg.primitives[first];
    const Primitive& b = seg.primitives[first + 1];
    if (b.peak_speed > a.peak_speed) {
      a.group = b.group;
      a.peak_speed = b.peak_speed;
    }
    a.end = b.end;
    seg.primitives.erase(seg.primitives.begin() + static_cast<std::ptrdiff_t>(first + 1));
  }
  rebuild_split_points();
}

}  // namespace

Segmentation segment(const Recording& recording, const ResolvedGroups& groups, const SegmentationParams& params) {
  if (params.smoothing_window < 1 || params.smoothing_window % 2 == 0) {
    throw std::invalid_argument("smoothing window must be an odd number of frames >= 1");
  }
  if (!(params.min_duration_s >= 0) || !(params.min_peak_speed >= 0) || !(params.merge_distance_s >= 0) ||
      !(params.min_relative_peak >= 0 && params.min_relative_peak <= 1) || !(params.min_primitive_s >= 0)) {
    throw std::invalid_argument("segmentation thresholds must be >= 0");
  }
  const std::size_t n = recording.frame_count();
  const auto needed = static_cast<std::size_t>(3 * params.smoothing_window);
  if (n < std::max<std::size_t>(needed, 5)) {
    throw std::invalid_argument("recording too short to segment: " + std::to_string(n) + " frames, at least " +
                                std::to_string(std::max<std::size_t>(needed, 5)) + " needed");
  }
  Segmentation seg;
  seg.rate_hz = recording.rate_hz();
  seg.frames = n;
  seg.series = group_series(recording, groups, params.smoothing_window);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (BellWaveform w : detect_waveforms(seg.series.speed[g], static_cast<int>(g), params)) {
      w.survives = passes_mdpp(w, params, seg.rate_hz);
      seg.waveforms.push_back(w);
    }
  }

  // Recursive splitting (method 4), iteratively: in each interval take the surviving
  // waveform with the largest peak whose peak lies inside (clipped to the interval:
  // our reading of "inside", so that a stroke overlapping its neighbour's rest point
  // is not lost), cut at its rest points, and go on with what lies before and after.
  // Our addition: inside an interval cut from a waveform of peak p, only waveforms of
  // at least min_relative_peak x p are split off, so that the small movements that
  // follow a big one (a follow-through, a settling step) stay with it instead of
  // becoming primitives of their own.
  struct Interval {
    double start, end, parent_peak;
  };
  std::vector<BellWaveform> chosen;
  std::vector<Interval> todo{{0.0, static_cast<double>(n - 1), 0.0}};
  while (!todo.empty()) {
    const Interval in = todo.back();
    todo.pop_back();
    const BellWaveform* best = nullptr;
    for (const BellWaveform& w : seg.waveforms) {
      if (!w.survives || w.peak_time <= in.start || w.peak_time >= in.end) continue;
      if (w.peak_speed < params.min_relative_peak * in.parent_peak) continue;
      if (best == nullptr || w.peak_speed > best->peak_speed) best = &w;
    }
    if (best == nullptr) continue;
    BellWaveform cut = *best;
    cut.start = std::max(cut.start, in.start);
    cut.end = std::min(cut.end, in.end);
    chosen.push_back(cut);
    todo.push_back({in.start, cut.start, cut.peak_speed});
    todo.push_back({cut.end, in.end, cut.peak_speed});
  }

  // Merge close candidates: weighted by the peaks of the waveforms they came from.
  std::vector<std::pair<double, double>> candidates;  // (frame, weight)
  for (const BellWaveform& w : chosen) {
    candidates.emplace_back(w.start, w.peak_speed);
    candidates.emplace_back(w.end, w.peak_speed);
  }
  std::sort(candidates.begin(), candidates.end());
  const double merge_frames = params.merge_distance_s * seg.rate_hz;
  for (std::size_t i = 0; i < candidates.size();) {
    std::size_t j = i + 1;
    double sum = candidates[i].first * candidates[i].second, weight = candidates[i].second;
    while (j < candidates.size() && candidates[j].first - candidates[j - 1].first <= merge_frames) {
      sum += candidates[j].first * candidates[j].second;
      weight += candidates[j].second;
      ++j;
    }
    const auto point = static_cast<long long>(std::llround(weight > 0 ? sum / weight : candidates[i].first));
    if (point > 0 && point < static_cast<long long>(n) - 1 &&
        (seg.split_points.empty() || static_cast<std::size_t>(point) > seg.split_points.back())) {
      seg.split_points.push_back(static_cast<std::size_t>(point));
    }
    i = j;
  }

  std::vector<std::size_t> bounds{0};
  bounds.insert(bounds.end(), seg.split_points.begin(), seg.split_points.end());
  bounds.push_back(n);
  for (std::size_t k = 0; k + 1 < bounds.size(); ++k) {
    Primitive p;
    p.start = bounds[k];
    p.end = bounds[k + 1];
    for (const BellWaveform& w : chosen) {
      if (w.peak_time >= static_cast<double>(p.start) && w.peak_time < static_cast<double>(p.end) &&
          w.peak_speed > p.peak_speed) {
        p.moving = true;
        p.group = w.group;
        p.peak_speed = w.peak_speed;
      }
    }
    seg.primitives.push_back(p);
  }
  lengthen_short_primitives(seg, static_cast<std::size_t>(std::ceil(params.min_primitive_s * seg.rate_hz - 1e-9)));
  return seg;
}

}  // namespace kata
