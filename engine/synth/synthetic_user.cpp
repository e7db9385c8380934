#include "engine/synth/synthetic_user.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "engine/method/segmentation.hpp"
#include "engine/synth/ordered_draws.hpp"

namespace kata {

namespace {

using Vec3d = Eigen::Vector3d;

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("synthetic user: ") + what);
}

void check(const SyntheticUserParams& p) {
  require(std::isfinite(p.body_scale) && p.body_scale >= 0.1 && p.body_scale <= 10, "body_scale must be in [0.1, 10]");
  require(p.segment_scale_jitter >= 0 && p.segment_scale_jitter <= 0.9, "segment_scale_jitter must be in [0, 0.9]");
  require(p.range_of_motion >= 0 && p.range_of_motion <= 1, "range_of_motion must be in [0, 1]");
  require(p.time_warp >= 0 && p.time_warp <= 0.9, "time_warp must be in [0, 0.9]");
  require(p.reaction_lag_s >= 0 && p.reaction_lag_s <= 60, "reaction_lag_s must be in [0, 60] s");
  require(p.noise_mm >= 0 && p.noise_mm <= 1000, "noise_mm must be in [0, 1000]");
  require(p.occlusion_rate >= 0 && p.occlusion_rate <= 0.9, "occlusion_rate must be in [0, 0.9]");
}

// The retargeting plan: every group's parent (the root has none) in an order where
// parents come first, and the group each marker belongs to.
struct BodyPlan {
  std::size_t root = 0;
  std::vector<int> parent;         // per group, -1 for the root
  std::vector<std::size_t> order;  // groups, parents first
  std::vector<int> marker_group;   // per marker, -1: in no group (moves with the root)
};

BodyPlan plan_body(const ResolvedGroups& groups, std::size_t markers) {
  BodyPlan plan;
  const int pelvis = groups.index_of("pelvis");
  plan.root = pelvis >= 0 ? static_cast<std::size_t>(pelvis) : 0;
  plan.parent.assign(groups.size(), static_cast<int>(plan.root));
  plan.parent[plan.root] = -1;
  plan.order.push_back(plan.root);
  for (const GroupSegment& s : group_segment_tree()) {
    const int parent = groups.index_of(s.parent), child = groups.index_of(s.child);
    if (child < 0 || static_cast<std::size_t>(child) == plan.root) continue;
    // A child whose tree parent is missing hangs from the root.
    if (parent >= 0) plan.parent[static_cast<std::size_t>(child)] = parent;
    plan.order.push_back(static_cast<std::size_t>(child));
  }
  for (std::size_t g = 0; g < groups.size(); ++g) {
    if (std::find(plan.order.begin(), plan.order.end(), g) == plan.order.end()) plan.order.push_back(g);
  }
  plan.marker_group.assign(markers, -1);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (std::size_t m : groups.markers[g]) {
      if (m < markers && plan.marker_group[m] < 0) plan.marker_group[m] = static_cast<int>(g);
    }
  }
  return plan;
}

// The actor's motion on the user's body, in the actor's time (step 1 and 2 of the header).
struct Retargeted {
  std::vector<Vec3d> position;  // [frame * markers + marker]
  std::vector<char> valid;
};

Retargeted retarget(const Recording& actor, const GroupSeries& centres, const BodyPlan& plan,
                    const std::vector<double>& scale, const SyntheticUserParams& p) {
  const std::size_t n = actor.frame_count(), markers = actor.marker_count(), groups = plan.parent.size();
  const double rom = p.range_of_motion;
  const auto c = [&](std::size_t g, std::size_t f) -> const Vec3d& { return centres.position[g][f]; };
  const Vec3d floor_point(c(plan.root, 0).x(), c(plan.root, 0).y(), 0.0);

  Retargeted out;
  out.position.resize(n * markers);
  out.valid.resize(n * markers);
  std::vector<Vec3d> user_centre(groups);
  std::vector<Eigen::Quaterniond> turn(groups, Eigen::Quaterniond::Identity());
  for (std::size_t f = 0; f < n; ++f) {
    for (std::size_t g : plan.order) {
      if (plan.parent[g] < 0) {
        user_centre[g] = floor_point + p.body_scale * ((c(g, 0) - floor_point) + rom * (c(g, f) - c(g, 0)));
        continue;
      }
      const auto parent = static_cast<std::size_t>(plan.parent[g]);
      const Vec3d v = c(g, f) - c(parent, f), v0 = c(g, 0) - c(parent, 0);
      Vec3d reduced = v;
      turn[g] = Eigen::Quaterniond::Identity();
      if (v.norm() > 1e-9 && v0.norm() > 1e-9) {
        // q turns the rest direction into the actor's; the user turns only rom of the way.
        const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(v0, v);
        const Eigen::Quaterniond partial = Eigen::Quaterniond::Identity().slerp(rom, q);
        reduced = v.norm() * (partial * v0.normalized());
        turn[g] = partial * q.inverse();  // from the actor's direction to the user's
      }
      user_centre[g] = user_centre[parent] + scale[g] * reduced;
    }
    for (std::size_t m = 0; m < markers; ++m) {
      const int group = plan.marker_group[m];
      const std::size_t g = group < 0 ? plan.root : static_cast<std::size_t>(group);
      const Vec3d offset = actor.position(f, m).cast<double>() - c(g, f);
      out.position[f * markers + m] = user_centre[g] + scale[g] * (turn[g] * offset);
      out.valid[f * markers + m] = actor.valid(f, m) ? 1 : 0;
    }
  }
  return out;
}

}  // namespace

SyntheticUser synthesize_user(const Recording& actor, const ResolvedGroups& groups, const SyntheticUserParams& p) {
  check(p);
  const std::size_t n = actor.frame_count(), markers = actor.marker_count();
  require(n >= 2 && actor.rate_hz() > 0, "the actor recording needs at least two frames and a rate");
  require(groups.size() > 0, "no marker groups");
  const double rate = actor.rate_hz();

  std::mt19937 rng(p.seed);
  std::uniform_real_distribution<double> symmetric(-1.0, 1.0), unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);

  const BodyPlan plan = plan_body(groups, markers);
  SyntheticUser out;
  out.segment_scale.resize(groups.size());
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const double jitter = symmetric(rng);  // drawn for the root too, so the sequence never depends on it
    out.segment_scale[g] = g == plan.root ? p.body_scale : p.body_scale * (1 + p.segment_scale_jitter * jitter);
  }
  const double phase = 2 * std::numbers::pi * unit(rng);

  const GroupSeries centres = group_series(actor, groups, 1);
  const Retargeted body = retarget(actor, centres, plan, out.segment_scale, p);

  // Time: user time t -> actor time s + A T / (2 pi) (sin(2 pi s / T + phase) - sin(phase)),
  // s = t - lag: its slope 1 + A cos(...) stays in [1 - A, 1 + A], so it is monotone,
  // and it maps 0 to 0 and T to T.
  const double duration = static_cast<double>(n - 1) / rate;
  const auto user_frames = static_cast<std::size_t>(std::floor((p.reaction_lag_s + duration) * rate + 1e-9)) + 1;
  const double amplitude = p.time_warp * duration / (2 * std::numbers::pi);

  // Occlusion: per marker a two-state chain. A burst ends with probability `end` per
  // frame (mean kOcclusionBurstS) and starts with `start`, so that the occluded fraction
  // is start / (start + end) = occlusion_rate.
  const double rate_occ = p.occlusion_rate;
  const double end =
      std::min({1.0, 1.0 / std::max(1.0, kOcclusionBurstS * rate), (1 - rate_occ) / std::max(rate_occ, 1e-12)});
  const double start = rate_occ > 0 ? rate_occ * end / (1 - rate_occ) : 0.0;
  std::vector<char> occluded(markers);
  for (std::size_t m = 0; m < markers; ++m) occluded[m] = unit(rng) < rate_occ ? 1 : 0;

  Recording user(actor.layout(), rate);
  user.source.format = "synth";
  user.source.path =
      "(synthetic user of " + (actor.source.path.empty() ? std::string("an actor") : actor.source.path) + ")";
  user.source.units = "mm";
  user.source.up_axis = UpAxis::Z;
  user.source.notes = "synthetic user, seed " + std::to_string(p.seed);
  user.reserve_frames(user_frames);
  out.actor_frame.resize(user_frames);
  std::vector<Vec3f> positions(markers);
  std::vector<bool> valid(markers);
  for (std::size_t k = 0; k < user_frames; ++k) {
    const double t = static_cast<double>(k) / rate;
    double actor_frame = 0;
    if (t < p.reaction_lag_s) {
      out.actor_frame[k] = -1;
    } else {
      const double s = t - p.reaction_lag_s;
      const double warped = s + amplitude * (std::sin(2 * std::numbers::pi * s / duration + phase) - std::sin(phase));
      actor_frame = std::clamp(warped * rate, 0.0, static_cast<double>(n - 1));
      out.actor_frame[k] = actor_frame;
    }
    const auto f0 = static_cast<std::size_t>(std::floor(actor_frame));
    const std::size_t f1 = std::min(n - 1, f0 + 1);
    const double w = actor_frame - static_cast<double>(f0);
    for (std::size_t m = 0; m < markers; ++m) {
      const std::size_t a = f0 * markers + m, b = f1 * markers + m;
      const Vec3d noise = draw_vector3<Vec3d>(gauss, rng);
      const double u = unit(rng);
      occluded[m] = occluded[m] ? (u >= end ? 1 : 0) : (u < start ? 1 : 0);
      const bool seen = body.valid[a] && (w == 0 || body.valid[b]) && !occluded[m];
      positions[m] = ((1 - w) * body.position[a] + w * body.position[b] + p.noise_mm * noise).cast<float>();
      valid[m] = seen;
    }
    user.append_frame(positions, valid);
  }
  out.user = std::move(user);
  return out;
}

}  // namespace kata
