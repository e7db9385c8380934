#include "engine/method/alignment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <span>

#include <Eigen/Geometry>

namespace kata {

namespace {

int group_index(const GroupSeries& series, const char* name) {
  const auto it = std::find(series.names.begin(), series.names.end(), name);
  return it == series.names.end() ? -1 : static_cast<int>(it - series.names.begin());
}

const Eigen::Vector3d& centre(const GroupSeries& series, int group, std::size_t frame) {
  return series.position[static_cast<std::size_t>(group)][frame];
}

double wrap_angle(double a) { return std::remainder(a, 2 * std::numbers::pi); }

// Circular median of the per-frame yaw of the left-to-right vector (see the header),
// over the first `frames` frames (0: all).
double recording_heading(const GroupSeries& series, std::size_t frames = 0) {
  // The thighs and upper arms sit square to the heading whatever the limbs do; a sparse
  // set without them falls back on the feet and hands, which stand square at rest and
  // leave it only while they move (the circular median outvotes those frames).
  const std::pair<const char*, const char*> square[] = {{"left_thigh", "right_thigh"},
                                                        {"left_upper_arm", "right_upper_arm"}};
  const std::pair<const char*, const char*> ends[] = {{"left_foot", "right_foot"}, {"left_hand", "right_hand"}};
  std::vector<std::pair<int, int>> pairs;
  for (const auto& sides : {std::span(square), std::span(ends)}) {
    for (const auto& [left, right] : sides) {
      const int l = group_index(series, left), r = group_index(series, right);
      if (l >= 0 && r >= 0) pairs.emplace_back(l, r);
    }
    if (!pairs.empty()) break;
  }
  if (pairs.empty()) {
    throw AlignmentError(
        "alignment needs a left and a right group (thighs, upper arms, feet or hands) to find the heading");
  }
  const std::size_t counted = frames == 0 ? series.frames() : std::min(frames, series.frames());
  std::vector<double> yaw;
  yaw.reserve(counted);
  double sum_cos = 0, sum_sin = 0;
  for (std::size_t f = 0; f < counted; ++f) {
    Eigen::Vector3d right = Eigen::Vector3d::Zero();
    for (const auto& [l, r] : pairs) right += centre(series, r, f) - centre(series, l, f);
    if (std::hypot(right.x(), right.y()) < 1e-6) continue;
    yaw.push_back(std::atan2(right.y(), right.x()));
    sum_cos += std::cos(yaw.back());
    sum_sin += std::sin(yaw.back());
  }
  if (yaw.empty()) throw AlignmentError("alignment: the left and right groups coincide in every frame: no heading");
  const double mean = std::atan2(sum_sin, sum_cos);
  for (double& a : yaw) a = wrap_angle(a - mean);
  const auto middle = yaw.begin() + static_cast<std::ptrdiff_t>(yaw.size() / 2);
  std::nth_element(yaw.begin(), middle, yaw.end());
  return wrap_angle(mean + *middle);
}

void require_length(const GroupSeries& series, const char* which) {
  if (series.frames() < kMinAlignmentFrames) {
    throw AlignmentError(std::string("alignment: the ") + which +
                         " recording is too short: " + std::to_string(series.frames()) + " frames, at least " +
                         std::to_string(kMinAlignmentFrames) + " needed");
  }
}

struct FeaturePair {
  AlignmentFeatures user, actor;
  std::vector<double> weights;
};

FeaturePair features_of(const GroupSeries& user, const GroupSeries& actor) {
  require_length(user, "user");
  require_length(actor, "actor");
  const std::vector<GroupSegment> segments = shared_segments(user, actor);
  // Without the trunk and at least one limb chain the features say little.
  if (segments.size() < 4) {
    throw AlignmentError("alignment: the recordings share only " + std::to_string(segments.size()) +
                         " body segments between the standard groups (pelvis, torso, head, limbs); at least 4 needed");
  }
  FeaturePair f{alignment_features(user, segments), alignment_features(actor, segments), {}};
  f.weights = segment_weights(f.user, f.actor);
  return f;
}

std::string format_cost(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", value);
  return text;
}

double cosine(const std::vector<double>& a, const std::vector<double>& b) {
  double dot = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    dot += a[i] * b[i];
    aa += a[i] * a[i];
    bb += b[i] * b[i];
  }
  return aa > 0 && bb > 0 ? dot / std::sqrt(aa * bb) : 0.0;
}

// "left_thigh->left_shank 45 %, right_thigh->right_shank 20 %": the largest shares.
std::string largest_shares(const std::vector<double>& share, const std::vector<GroupSegment>& segments) {
  std::vector<std::size_t> order(share.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return share[a] > share[b]; });
  std::string out;
  for (std::size_t k = 0; k < std::min<std::size_t>(3, order.size()); ++k) {
    char text[96];
    std::snprintf(text, sizeof text, "%s%s->%s %.0f %%", k == 0 ? "" : ", ", segments[order[k]].parent,
                  segments[order[k]].child, 100.0 * share[order[k]]);
    out += text;
  }
  return out;
}

// A frame's distance from the first frame's pose at rest: feature_distance against a
// frame with no change and no rate, the same weighted terms.
double feature_magnitude(const AlignmentFeatures& a, std::size_t frame, const std::vector<double>& weights,
                         double velocity_weight_s) {
  const std::size_t s_count = a.segments.size();
  double sum = 0;
  for (std::size_t s = 0; s < s_count; ++s) {
    sum += weights[s] *
           (a.change[frame * s_count + s].norm() + velocity_weight_s * a.velocity[frame * s_count + s].norm());
  }
  return sum;
}

// The motion check (kMinEnergyAgreement): fills pair_cost, mean_cost and the evidence,
// and fails when the evidence says the recordings show different motions.
void score(FramePairs& pairs, const FeaturePair& f, const AlignmentCriteria& criteria, const char* protocol) {
  const double vw = criteria.velocity_weight_s;
  pairs.pair_cost.resize(pairs.size());
  std::vector<double> own(pairs.size());  // the two frames' change magnitudes, the denominator
  double sum = 0, sum_own = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::size_t i = pairs.user_frame[k], j = pairs.actor_frame[k];
    pairs.pair_cost[k] = feature_distance(f.user, i, f.actor, j, f.weights, vw);
    own[k] = feature_magnitude(f.user, i, f.weights, vw) + feature_magnitude(f.actor, j, f.weights, vw);
    sum += pairs.pair_cost[k];
    sum_own += own[k];
  }
  pairs.mean_cost = pairs.size() > 0 ? sum / static_cast<double>(pairs.size()) : 0.0;
  MotionEvidence& e = pairs.evidence;
  e.segments = f.user.segments;
  e.user_energy = energy_shares(f.user);
  e.actor_energy = energy_shares(f.actor);
  e.energy_agreement = cosine(e.user_energy, e.actor_energy);
  // Two recordings that never move agree perfectly; one that moves against one that
  // does not disagrees completely (own > 0, cost = own).
  e.path_disagreement = sum_own > 0 ? sum / sum_own : 0.0;
  const std::size_t window =
      std::min(pairs.size(), std::max<std::size_t>(3, static_cast<std::size_t>(std::lround(f.user.rate_hz / 3.0))));
  double cost_in = 0, own_in = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    cost_in += pairs.pair_cost[k];
    own_in += own[k];
    if (k >= window) {
      cost_in -= pairs.pair_cost[k - window];
      own_in -= own[k - window];
    }
    if (k + 1 < window) continue;
    const double d = own_in > 0 ? cost_in / own_in : 0.0;
    if (k + 1 == window || d > e.worst_path_disagreement) {
      e.worst_path_disagreement = d;
      e.worst_user_first = pairs.user_frame[k + 1 - window];
      e.worst_user_last = pairs.user_frame[k];
      e.worst_actor_first = pairs.actor_frame[k + 1 - window];
      e.worst_actor_last = pairs.actor_frame[k];
    }
  }
  const bool parts_differ = e.energy_agreement < criteria.min_energy_agreement;
  const bool path_differs = !(e.path_disagreement <= criteria.max_path_disagreement);
  if (!parts_differ && !path_differs) return;
  std::string why = std::string("alignment (") + protocol + "): the recordings do not show the same motion: ";
  why += "energy agreement " + format_cost(e.energy_agreement) + (parts_differ ? " is below the limit " : " (limit ") +
         format_cost(criteria.min_energy_agreement) + (parts_differ ? "" : ")") + " (the user moves " +
         largest_shares(e.user_energy, e.segments) + "; the actor " + largest_shares(e.actor_energy, e.segments) +
         "); path disagreement " + format_cost(e.path_disagreement) +
         (path_differs ? " is above the limit " : " (limit ") + format_cost(criteria.max_path_disagreement) +
         (path_differs ? "" : ")") + ", worst at user frames " + std::to_string(e.worst_user_first) + "-" +
         std::to_string(e.worst_user_last) + " against actor frames " + std::to_string(e.worst_actor_first) + "-" +
         std::to_string(e.worst_actor_last) + " (" + format_cost(e.worst_path_disagreement) + ")";
  throw AlignmentError(why, AlignmentError::Kind::kDifferentMotion);
}

}  // namespace

std::vector<GroupSegment> shared_segments(const GroupSeries& a, const GroupSeries& b) {
  std::vector<std::string> both;
  for (const std::string& name : a.names) {
    if (group_index(b, name.c_str()) >= 0) both.push_back(name);
  }
  return present_segment_tree(both);
}

AlignmentFeatures alignment_features(const GroupSeries& series, const std::vector<GroupSegment>& segments) {
  AlignmentFeatures out;
  out.rate_hz = series.rate_hz;
  out.segments = segments;
  out.heading_rad = recording_heading(series);
  // Rotating by -heading about Z takes the right direction to +X and the heading to +Y.
  const Eigen::Matrix3d to_heading = Eigen::AngleAxisd(-out.heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const std::size_t n = series.frames(), s_count = segments.size();
  std::vector<Eigen::Vector3d> direction(n * s_count);
  out.change.resize(n * s_count);
  out.velocity.assign(n * s_count, Eigen::Vector3d::Zero());
  out.length_share.assign(s_count, 0.0);
  out.motion.assign(s_count, 0.0);
  double total_length = 0;
  for (std::size_t s = 0; s < s_count; ++s) {
    const int parent = group_index(series, segments[s].parent), child = group_index(series, segments[s].child);
    if (parent < 0 || child < 0) {
      throw AlignmentError(std::string("alignment: no marker group '") +
                           (parent < 0 ? segments[s].parent : segments[s].child) + "' in the recording");
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t f = 0; f < n; ++f) {
      const Eigen::Vector3d v = centre(series, child, f) - centre(series, parent, f);
      const double length = v.norm();
      if (!(length > 1e-6)) {
        throw AlignmentError(std::string("alignment: segment ") + segments[s].parent + "->" + segments[s].child +
                             " has zero length at frame " + std::to_string(f));
      }
      if (f == 0) out.length_share[s] = length;
      direction[f * s_count + s] = to_heading * (v / length);
      mean += direction[f * s_count + s];
    }
    total_length += out.length_share[s];
    mean /= static_cast<double>(n);
    for (std::size_t f = 0; f < n; ++f) {
      out.change[f * s_count + s] = direction[f * s_count + s] - direction[s];
      out.motion[s] += (direction[f * s_count + s] - mean).squaredNorm() / static_cast<double>(n);
      const std::size_t a = f == 0 ? 0 : f - 1, b = std::min(n - 1, f + 1);
      if (b > a) {
        out.velocity[f * s_count + s] =
            (direction[b * s_count + s] - direction[a * s_count + s]) * (series.rate_hz / static_cast<double>(b - a));
      }
    }
  }
  for (double& share : out.length_share) share /= total_length;
  return out;
}

std::vector<double> energy_shares(const AlignmentFeatures& features) {
  const std::size_t s_count = features.segments.size(), frames = features.frames();
  std::vector<double> share(s_count, 0.0);
  double total = 0;
  for (std::size_t s = 0; s < s_count; ++s) {
    for (std::size_t f = 0; f < frames; ++f) share[s] += features.velocity[f * s_count + s].squaredNorm();
    share[s] *= features.length_share[s] * features.length_share[s];
    total += share[s];
  }
  if (total > 0) {
    for (double& x : share) x /= total;
  }
  return share;
}

std::vector<double> segment_weights(const AlignmentFeatures& user, const AlignmentFeatures& actor) {
  const std::size_t s_count = user.segments.size();
  std::vector<double> w(s_count);
  double sum = 0;
  for (std::size_t s = 0; s < s_count; ++s) {
    w[s] = 0.5 * (user.length_share[s] + actor.length_share[s]) * (kMotionFloor + user.motion[s] + actor.motion[s]);
    sum += w[s];
  }
  for (double& x : w) x /= sum;
  return w;
}

double feature_distance(const AlignmentFeatures& a, std::size_t fa, const AlignmentFeatures& b, std::size_t fb,
                        const std::vector<double>& weights, double velocity_weight_s) {
  const std::size_t s_count = a.segments.size();
  const Eigen::Vector3d* ca = &a.change[fa * s_count];
  const Eigen::Vector3d* cb = &b.change[fb * s_count];
  const Eigen::Vector3d* va = &a.velocity[fa * s_count];
  const Eigen::Vector3d* vb = &b.velocity[fb * s_count];
  double sum = 0;
  for (std::size_t s = 0; s < s_count; ++s) {
    sum += weights[s] * ((ca[s] - cb[s]).norm() + velocity_weight_s * (va[s] - vb[s]).norm());
  }
  return sum;
}

FramePairs align_sync(const GroupSeries& user, const GroupSeries& actor, int max_lag_frames,
                      const AlignmentCriteria& criteria) {
  if (max_lag_frames < 0) throw std::invalid_argument("align_sync: the largest lag must be >= 0 frames");
  if (!(std::abs(user.rate_hz - actor.rate_hz) <= 1e-9 * std::max(user.rate_hz, actor.rate_hz)) ||
      !(user.rate_hz > 0)) {
    throw std::invalid_argument("align_sync: user and actor must have the same rate (resample one of them)");
  }
  const FeaturePair f = features_of(user, actor);
  const std::size_t n = user.frames(), m = actor.frames();
  const std::size_t min_overlap = std::max(kMinAlignmentFrames, std::min(n, m) / 2);

  // Mean distance for every lag whose overlap is long enough.
  const auto lags = static_cast<std::size_t>(max_lag_frames) + 1;
  std::vector<double> cost(lags, std::numeric_limits<double>::infinity());
  for (std::size_t lag = 0; lag < lags && lag < n; ++lag) {
    const std::size_t end = std::min(n, m + lag);
    if (end - lag < min_overlap) continue;
    double sum = 0;
    for (std::size_t t = lag; t < end; ++t)
      sum += feature_distance(f.user, t, f.actor, t - lag, f.weights, criteria.velocity_weight_s);
    cost[lag] = sum / static_cast<double>(end - lag);
  }
  const auto best = static_cast<std::size_t>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  if (!std::isfinite(cost[best])) {
    throw AlignmentError("align_sync: no lag in 0.." + std::to_string(max_lag_frames) +
                         " frames leaves an overlap of " + std::to_string(min_overlap) + " frames");
  }

  FramePairs pairs;
  pairs.lag_frames = static_cast<double>(best);
  // Sub-frame refinement: the vertex of the parabola through the minimum and its two
  // neighbours (within half a frame of `best`, so rounding gives back the lag used).
  if (best > 0 && best + 1 < lags && std::isfinite(cost[best - 1]) && std::isfinite(cost[best + 1])) {
    const double c0 = cost[best - 1], c1 = cost[best], c2 = cost[best + 1];
    const double curvature = c0 - 2 * c1 + c2;
    if (curvature > 0) pairs.lag_frames += std::clamp(0.5 * (c0 - c2) / curvature, -0.5, 0.5);
  }
  const std::size_t end = std::min(n, m + best);
  for (std::size_t t = best; t < end; ++t) {
    pairs.user_frame.push_back(t);
    pairs.actor_frame.push_back(t - best);
  }
  score(pairs, f, criteria, "sync");
  return pairs;
}

namespace {

// The weighted RMS of a recording's direction changes over its frames.
double change_amplitude(const AlignmentFeatures& a, const std::vector<double>& weights) {
  const std::size_t segments = a.segments.size(), frames = a.frames();
  double sum = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t s = 0; s < segments; ++s) sum += weights[s] * a.change[f * segments + s].squaredNorm();
  }
  return frames > 0 ? std::sqrt(sum / static_cast<double>(frames)) : 0.0;
}

// The pose path's features (DtwPath::kPose): per frame, the centres of `groups`
// relative to the origin (the pelvis, else the groups' mean), turned by the facing of
// the first frames, over the first frame's height; [frame * 3 * groups + 3 * g + axis].
std::vector<double> pose_features(const GroupSeries& series, const std::vector<int>& groups, int pelvis) {
  const std::size_t n = series.frames(), width = 3 * groups.size();
  const auto heading_frames = static_cast<std::size_t>(std::max(1.0, std::round(kPoseHeadingSeconds * series.rate_hz)));
  const Eigen::Matrix3d to_heading =
      Eigen::AngleAxisd(-recording_heading(series, heading_frames), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  double lowest = std::numeric_limits<double>::infinity(), highest = -lowest;
  for (std::size_t g = 0; g < series.position.size(); ++g) {
    lowest = std::min(lowest, series.position[g][0].z());
    highest = std::max(highest, series.position[g][0].z());
  }
  const double height = highest - lowest;
  if (!(height > 1e-6)) throw AlignmentError("alignment: the body has no height in its first frame");
  std::vector<double> out(n * width);
  for (std::size_t f = 0; f < n; ++f) {
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    if (pelvis >= 0) {
      origin = centre(series, pelvis, f);
    } else {
      for (const int g : groups) origin += centre(series, g, f) / static_cast<double>(groups.size());
    }
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const Eigen::Vector3d v = to_heading * (centre(series, groups[g], f) - origin) / height;
      for (int axis = 0; axis < 3; ++axis) out[f * width + 3 * g + static_cast<std::size_t>(axis)] = v[axis];
    }
  }
  return out;
}

// The user's features scaled to the actor's amplitude (DtwParams::match_amplitude).
AlignmentFeatures amplitude_matched(const FeaturePair& f) {
  AlignmentFeatures out = f.user;
  const double user = change_amplitude(f.user, f.weights), actor = change_amplitude(f.actor, f.weights);
  if (!(user > 0) || !(actor > 0)) return out;
  const double factor = std::clamp(actor / user, 1.0 / 3.0, 3.0);
  for (Eigen::Vector3d& v : out.change) v *= factor;
  for (Eigen::Vector3d& v : out.velocity) v *= factor;
  return out;
}

}  // namespace

DtwBand dtw_band(std::size_t n, std::size_t m, double band_fraction) {
  if (n < 2 || m < 2) throw std::invalid_argument("dtw_band: both recordings need at least 2 frames");
  if (!(band_fraction > 0)) throw std::invalid_argument("dtw_band: the band fraction must be > 0");
  // Integer arithmetic, floor(c) and ceil(c) exactly. In floating point the aarch64
  // Release build stored lo = 8 for row 120 of a 121 x 41 band (c = 40 - 3e-15 after a
  // fused multiply-add) while the cost array had x86-64's size, from lo = 9: the row
  // ran one cell past the array's end, and glibc aborted (kata train on a user take
  // of another motion).
  const std::size_t rows_step = n - 1, columns_step = m - 1;
  // A half-width of m frames already covers every row; the clamp keeps a huge fraction
  // from overflowing the conversion.
  const auto fraction_frames = static_cast<std::size_t>(
      std::min(std::ceil(band_fraction * static_cast<double>(std::max(n, m))), static_cast<double>(m)));
  const std::size_t half_width =
      std::max({std::size_t{1}, (columns_step + rows_step - 1) / rows_step, fraction_frames});
  DtwBand band{std::vector<std::size_t>(n), std::vector<std::size_t>(n)};
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t centre_floor = i * columns_step / rows_step;
    const std::size_t centre_ceil = (i * columns_step + rows_step - 1) / rows_step;
    band.lo[i] = centre_floor > half_width ? centre_floor - half_width : 0;
    band.hi[i] = std::min(columns_step, centre_ceil + half_width);
  }
  return band;
}

FramePairs align_dtw(const GroupSeries& user, const GroupSeries& actor, const DtwParams& params) {
  if (!(params.band_fraction > 0)) throw std::invalid_argument("align_dtw: the band fraction must be > 0");
  const FeaturePair f = features_of(user, actor);
  const std::size_t n = user.frames(), m = actor.frames();
  const bool by_pose = params.path == DtwPath::kPose;
  const AlignmentFeatures user_path = !by_pose && params.match_amplitude ? amplitude_matched(f) : f.user;
  // The pose path compares the groups both recordings have, the pelvis as the origin
  // when both have it (and then not compared: it is always at zero).
  std::vector<int> user_groups, actor_groups;
  int user_pelvis = -1, actor_pelvis = -1;
  std::vector<double> user_pose, actor_pose;
  if (by_pose) {
    for (const std::string& name : user.names) {
      const int a = group_index(actor, name.c_str());
      if (a < 0) continue;
      if (name == "pelvis") {
        user_pelvis = group_index(user, "pelvis");
        actor_pelvis = a;
        continue;
      }
      user_groups.push_back(group_index(user, name.c_str()));
      actor_groups.push_back(a);
    }
    user_pose = pose_features(user, user_groups, user_pelvis);
    actor_pose = pose_features(actor, actor_groups, actor_pelvis);
  }
  const std::size_t width = 3 * user_groups.size();
  const auto distance = [&](std::size_t i, std::size_t j) {
    if (!by_pose) return feature_distance(user_path, i, f.actor, j, f.weights, params.criteria.velocity_weight_s);
    double sum = 0;
    for (std::size_t k = 0; k < width; ++k) {
      const double d = user_pose[i * width + k] - actor_pose[j * width + k];
      sum += d * d;
    }
    return std::sqrt(sum);
  };

  // The band, stored row after row in flat arrays sized once.
  const DtwBand band = dtw_band(n, m, params.band_fraction);
  const std::vector<std::size_t>& lo = band.lo;
  const std::vector<std::size_t>& hi = band.hi;
  std::vector<std::size_t> offset(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) offset[i + 1] = offset[i] + (hi[i] - lo[i] + 1);
  enum Step : std::uint8_t { kDiagonal, kFromPreviousUser, kFromPreviousActor };
  std::vector<double> total(offset[n], std::numeric_limits<double>::infinity());
  std::vector<std::uint8_t> step(offset[n], kDiagonal);
  const auto in_row = [&](std::size_t i, std::size_t j) { return j >= lo[i] && j <= hi[i]; };
  const auto at = [&](std::size_t i, std::size_t j) { return offset[i] + (j - lo[i]); };

  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = lo[i]; j <= hi[i]; ++j) {
      const double d = distance(i, j);
      if (i == 0 && j == 0) {
        total[at(i, j)] = d;
        continue;
      }
      double best = std::numeric_limits<double>::infinity();
      std::uint8_t from = kDiagonal;
      if (i > 0 && j > 0 && in_row(i - 1, j - 1)) best = total[at(i - 1, j - 1)];
      if (i > 0 && in_row(i - 1, j) && total[at(i - 1, j)] < best) {
        best = total[at(i - 1, j)];
        from = kFromPreviousUser;
      }
      if (j > lo[i] && total[at(i, j - 1)] < best) {
        best = total[at(i, j - 1)];
        from = kFromPreviousActor;
      }
      total[at(i, j)] = best + d;
      step[at(i, j)] = from;
    }
  }

  // Trace back from the last pair, keeping for each user frame the run of actor frames.
  std::vector<std::size_t> first_actor(n, m), last_actor(n, 0);
  std::size_t i = n - 1, j = m - 1;
  while (true) {
    first_actor[i] = std::min(first_actor[i], j);
    last_actor[i] = std::max(last_actor[i], j);
    if (i == 0 && j == 0) break;
    // Every stored step leads to a cell of the band, unless a cost was not a number (no
    // comparison then holds and the default, diagonal, stays): an error, never an
    // index outside the arrays.
    const std::uint8_t back = step[at(i, j)];
    const bool inside = back == kDiagonal           ? i > 0 && j > 0 && in_row(i - 1, j - 1)
                        : back == kFromPreviousUser ? i > 0 && in_row(i - 1, j)
                                                    : j > lo[i];
    if (!inside) {
      throw AlignmentError("alignment (dtw): the path leaves the band at user frame " + std::to_string(i) +
                           ", actor frame " + std::to_string(j) + " (a feature distance is not a number)");
    }
    switch (back) {
      case kDiagonal: --i, --j; break;
      case kFromPreviousUser: --i; break;
      case kFromPreviousActor: --j; break;
    }
  }
  FramePairs pairs;
  pairs.user_frame.resize(n);
  pairs.actor_frame.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    pairs.user_frame[k] = k;
    pairs.actor_frame[k] = (first_actor[k] + last_actor[k]) / 2;
  }
  score(pairs, f, params.criteria, "dtw");
  return pairs;
}

}  // namespace kata
