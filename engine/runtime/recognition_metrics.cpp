#include "engine/runtime/recognition_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace kata {

namespace {

// The largest 3-D distance of any marker valid in both frames; 0 when none is.
double max_marker_distance(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i + 2 < std::min(a.size(), b.size()); i += 3) {
    const double dx = a[i] - b[i], dy = a[i + 1] - b[i + 1], dz = a[i + 2] - b[i + 2];
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (std::isfinite(d)) worst = std::max(worst, d);
  }
  return worst;
}

}  // namespace

RecognitionTruth recognition_truth(std::span<const int> true_motion,
                                   const std::vector<std::vector<double>>& coordinates, double rest_threshold_mm) {
  if (true_motion.size() != coordinates.size()) {
    throw std::invalid_argument("recognition truth: " + std::to_string(true_motion.size()) + " true motions for " +
                                std::to_string(coordinates.size()) + " frames of coordinates");
  }
  RecognitionTruth truth;
  truth.motion.assign(true_motion.begin(), true_motion.end());
  for (std::size_t f = 0; f < true_motion.size(); ++f) {
    if (true_motion[f] < 0) {
      throw std::invalid_argument("recognition truth: frame " + std::to_string(f) + " has motion " +
                                  std::to_string(true_motion[f]));
    }
  }
  std::size_t segment_start = 0;
  for (std::size_t f = 1; f < true_motion.size(); ++f) {
    if (true_motion[f] == true_motion[f - 1]) continue;
    SwitchWindow w;
    w.frame = f;
    // Back from the switch while the old motion's frames look like the new motion's
    // first pose, and on from it while the new motion's frames look like the old one's
    // last pose: there either motion explains the frame.
    w.ambiguous_from = f;
    while (w.ambiguous_from > segment_start + 1 &&
           max_marker_distance(coordinates[w.ambiguous_from - 1], coordinates[f]) <= rest_threshold_mm) {
      --w.ambiguous_from;
    }
    std::size_t next = f + 1;
    while (next < true_motion.size() && true_motion[next] == true_motion[f]) ++next;
    w.onset = f;
    while (w.onset + 1 < next && max_marker_distance(coordinates[w.onset], coordinates[f - 1]) <= rest_threshold_mm) {
      ++w.onset;
    }
    truth.switches.push_back(w);
    segment_start = f;
  }
  return truth;
}

RecognitionScore score_recognition(const RecognitionTruth& truth, std::span<const int> recognised) {
  if (recognised.size() != truth.motion.size()) {
    throw std::invalid_argument("recognition score: " + std::to_string(recognised.size()) +
                                " recognised frames against " + std::to_string(truth.motion.size()) + " true ones");
  }
  RecognitionScore s;
  s.frames = recognised.size();
  s.switches = truth.switches.size();

  std::vector<bool> ambiguous(s.frames, false);
  for (const SwitchWindow& w : truth.switches) {
    for (std::size_t f = w.ambiguous_from; f < w.onset && f < s.frames; ++f) ambiguous[f] = true;
  }
  std::size_t correct = 0;
  for (std::size_t f = 0; f < s.frames; ++f) {
    if (ambiguous[f]) continue;
    ++s.scored_frames;
    if (recognised[f] == truth.motion[f]) ++correct;
  }
  s.accuracy = s.scored_frames > 0 ? static_cast<double>(correct) / static_cast<double>(s.scored_frames) : 0.0;

  std::size_t changes = 0;
  for (std::size_t f = 1; f < s.frames; ++f) {
    if (recognised[f - 1] >= 0 && recognised[f] >= 0 && recognised[f] != recognised[f - 1]) ++changes;
  }
  std::size_t expected = 0;
  for (std::size_t k = 0; k < truth.switches.size(); ++k) {
    const SwitchWindow& w = truth.switches[k];
    const std::size_t end = k + 1 < truth.switches.size() ? truth.switches[k + 1].ambiguous_from : s.frames;
    const int target = truth.motion[w.frame];
    for (std::size_t f = std::max<std::size_t>(w.ambiguous_from, 1); f < end; ++f) {
      if (recognised[f] == target && recognised[f - 1] >= 0 && recognised[f - 1] != target) {
        ++expected;
        break;
      }
    }
    std::size_t seen = end;
    for (std::size_t f = w.onset; f < end; ++f) {
      if (recognised[f] == target) {
        seen = f;
        break;
      }
    }
    if (seen == end) ++s.missed_switches;
    s.delays.push_back(seen - w.onset);
  }
  s.spurious_switches = changes - expected;
  if (!s.delays.empty()) {
    std::vector<std::size_t> sorted = s.delays;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t n = sorted.size();
    s.median_delay_frames =
        n % 2 == 1 ? static_cast<double>(sorted[n / 2]) : 0.5 * static_cast<double>(sorted[n / 2 - 1] + sorted[n / 2]);
    s.max_delay_frames = static_cast<double>(sorted.back());
  }
  return s;
}

}  // namespace kata
