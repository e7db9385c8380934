#pragma once
// Automatic segmentation of a motion into simple motions (method sections 2-4):
// marker-group trajectories, moving-average smoothing, group speeds, bell-shaped
// waveforms with their rest points, the MDPP rule, recursive splitting at the largest
// peak and merging of close split points. Offline: allocation is fine here.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/recording.hpp"
#include "engine/method/marker_groups.hpp"

namespace kata {

enum class MdppRule {
  kAnd,  // as printed: discard when short AND slow (long slow drifts survive)
  kOr,   // discard when short OR slow (kata's default; see docs/method.md)
};

struct SegmentationParams {
  int smoothing_window = 3;        // moving average, frames at the analysis rate (odd, >= 1)
  double min_duration_s = 0.15;    // D of MDPP
  double min_peak_speed = 1500.0;  // P of MDPP, mm/s
  MdppRule rule = MdppRule::kOr;
  double merge_distance_s = 0.15;  // split points closer than this merge
  // Inside an interval cut from a waveform of peak p, split off only waveforms whose
  // peak is at least this fraction of p (kata's addition; 0 disables it).
  double min_relative_peak = 0.35;
  // Undo the widening of every bell by smoothing and differencing (observed_half_width).
  bool compensate_widening = true;
  // A moving primitive shorter than this grows into the rest beside it, or merges with a
  // moving neighbour where there is no rest (kata's addition, docs/method.md section
  // 4): a primitive needs enough frames to fit a regression on. Rounded up to whole
  // frames at the recording's rate; 0 disables.
  double min_primitive_s = 0.25;
};

// Smoothed group positions (mm) and speeds (mm/s), one series per group.
struct GroupSeries {
  double rate_hz = 0;
  std::vector<std::string> names;
  std::vector<std::vector<Eigen::Vector3d>> position;  // [group][frame]
  std::vector<std::vector<double>> speed;              // [group][frame]
  std::size_t frames() const { return speed.empty() ? 0 : speed.front().size(); }
};

// Mean of each group's valid markers per frame (gaps bridged linearly, ends held),
// smoothed with a centred moving average of `window` frames, and the speed by central
// differences. Throws std::invalid_argument when a group has no valid sample at all.
GroupSeries group_series(const Recording& recording, const ResolvedGroups& groups, int window);

// One bell-shaped waveform of a group's speed: rest point ts, peak tM, rest point te,
// in (fractional) frames.
struct BellWaveform {
  int group = -1;
  double start = 0, peak_time = 0, end = 0;
  double peak_speed = 0;  // mm/s
  bool survives = false;  // passed MDPP
  double duration_frames() const { return end - start; }
};

// Every waveform of one speed series (before MDPP): one per local maximum, bounded by
// the lowest points towards the nearest higher maxima on each side.
std::vector<BellWaveform> detect_waveforms(const std::vector<double>& speed, int group,
                                           const SegmentationParams& params);

// True when the waveform passes MDPP at `rate_hz`.
bool passes_mdpp(const BellWaveform& w, const SegmentationParams& params, double rate_hz);

struct Primitive {
  std::size_t start = 0, end = 0;  // frames, inclusive start, exclusive end
  bool moving = false;             // false: rest (no surviving waveform inside)
  int group = -1;                  // defining group (moving only)
  double peak_speed = 0;           // of the defining waveform, mm/s
};

struct Segmentation {
  double rate_hz = 0;
  std::size_t frames = 0;
  std::vector<std::size_t> split_points;  // frames, ascending
  std::vector<Primitive> primitives;      // cover [0, frames)
  std::vector<BellWaveform> waveforms;    // every waveform found, with its MDPP verdict
  GroupSeries series;
  std::size_t moving_count() const;
};

// Throws std::invalid_argument for a recording too short to segment (fewer frames than
// three smoothing windows) or a bad parameter. No moving primitive is shorter than
// min_primitive_s unless the recording itself is.
Segmentation segment(const Recording& recording, const ResolvedGroups& groups, const SegmentationParams& params);

// Half-maximum width (frames) that a minimum-jerk bell of `duration` frames shows after
// a centred moving average of `window` frames and central differencing; used to undo
// the widening. Exposed for tests.
double observed_half_width(double duration, int window);

}  // namespace kata
