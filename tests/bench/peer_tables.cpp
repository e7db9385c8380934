#include "tests/bench/peer_tables.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "engine/core/resample.hpp"
#include "engine/method/marker_groups.hpp"
#include "engine/synth/minimum_jerk_actor.hpp"
#include "engine/synth/synthetic_user.hpp"
#include "tests/engine/runtime/step_tables.hpp"

namespace kata::bench {

std::vector<std::string> marker_preference_order(const MarkerLayout& layout) {
  const GroupSet set = *builtin_group_set("cmu41");
  std::vector<std::string> order;
  for (std::size_t round = 0;; ++round) {
    bool any = false;
    for (const MarkerGroup& group : set.groups) {
      if (round >= group.members.size()) continue;
      any = true;
      if (layout.index_of(group.members[round]) >= 0) order.push_back(group.members[round]);
    }
    if (!any) break;
  }
  for (const std::string& label : layout.labels) {
    if (std::find(order.begin(), order.end(), label) == order.end()) order.push_back(label);
  }
  return order;
}

Tables peer_tables(const PeerShape& shape) {
  if (shape.markers < 15 || shape.markers > 41) {
    throw std::invalid_argument("peer_tables: markers must be 15..41 (the synthetic actor wears 41), got " +
                                std::to_string(shape.markers));
  }
  if (shape.motions < 1 || shape.motions > kMaxMotions) {
    throw std::invalid_argument("peer_tables: motions must be 1.." + std::to_string(kMaxMotions) + ", got " +
                                std::to_string(shape.motions));
  }
  test::StepTablesShape step;
  step.motions = shape.motions;
  step.primitives = kPeerPrimitives;
  step.frames = shape.ref_frames;
  step.markers = shape.markers;
  step.variables = 3;
  Tables tables = test::step_tables(step);

  const std::size_t actor_frames = kPeerPrimitives * shape.ref_frames;
  SynthActorOptions options;
  options.rate_hz = tables.rate_hz;
  const double needed_s = static_cast<double>(actor_frames) / options.rate_hz + 1.0;  // + the performer's lag
  options.repetitions = 1;
  while (punch_duration_s(options) < needed_s) ++options.repetitions;
  const Recording actor = synthesize_punch_actor(options);
  const ResolvedGroups groups = resolve_groups(*builtin_group_set("cmu41"), actor.layout());
  std::vector<std::string> labels = marker_preference_order(actor.layout());
  labels.resize(shape.markers);
  tables.actor_markers = labels;

  for (std::size_t m = 0; m < shape.motions; ++m) {
    SyntheticUserParams performer;
    performer.seed = static_cast<std::uint32_t>(m + 1);
    performer.range_of_motion = 0.6 + 0.04 * static_cast<double>(m % 10);  // each reaches its own way
    const Recording take = select_markers(synthesize_user(actor, groups, performer).user, labels);
    if (take.frame_count() < actor_frames) {
      throw std::logic_error("peer_tables: the synthetic take is shorter than the actor frames it must fill");
    }
    MotionTable& motion = tables.motions[m];
    for (std::size_t f = 0; f < actor_frames; ++f) {
      for (std::size_t a = 0; a < shape.markers; ++a) {
        const Vec3f& p = take.position(f, a);
        for (int axis = 0; axis < 3; ++axis) {
          motion.actor_positions[(f * shape.markers + a) * 3 + static_cast<std::size_t>(axis)] =
              take.valid(f, a) ? p[axis] : std::nanf("");
        }
      }
    }
  }
  const std::string problem = validate_tables(tables);
  if (!problem.empty()) throw std::logic_error("peer_tables: " + problem);
  return tables;
}

std::vector<PeerQuery> peer_query_walk(const Tables& tables, std::size_t count, std::uint32_t seed) {
  constexpr std::size_t kRun = 90;
  std::mt19937 rng(seed);
  std::normal_distribution<float> pose_noise(0.0f, 10.0f);
  std::normal_distribution<double> objective_noise(0.0, 15.0);
  const std::size_t markers = tables.actor_markers.size();
  std::vector<PeerQuery> queries;
  queries.reserve(count);
  std::size_t motion = 0, frame = 0, run = kRun;
  for (std::size_t i = 0; i < count; ++i) {
    const MotionTable* table = &tables.motions[motion];
    if (run == kRun || frame + 1 >= table->actor_frames) {
      motion = rng() % tables.motions.size();
      table = &tables.motions[motion];
      frame = rng() % table->actor_frames;
      run = 0;
    } else {
      ++frame;
      ++run;
    }
    PeerQuery q;
    q.motion = static_cast<std::uint16_t>(motion);
    q.actor_frame = static_cast<std::uint32_t>(frame);
    for (std::size_t p = 0; p < table->primitives.size(); ++p) {
      const PrimitiveTable& prim = table->primitives[p];
      if (frame >= prim.actor_start && frame < prim.actor_end) {
        q.primitive = static_cast<std::uint16_t>(p);
        q.objective_mm = prim.objective[frame - prim.actor_start] + objective_noise(rng);
      }
    }
    const auto noisy = [&](std::size_t f) {
      std::vector<float> pose(table->actor_positions.begin() + static_cast<std::ptrdiff_t>(f * markers * 3),
                              table->actor_positions.begin() + static_cast<std::ptrdiff_t>((f + 1) * markers * 3));
      for (float& v : pose) v += pose_noise(rng);
      return pose;
    };
    q.positions = noisy(frame);
    q.previous_positions = frame == 0 ? q.positions : noisy(frame - 1);
    queries.push_back(std::move(q));
  }
  return queries;
}

}  // namespace kata::bench
