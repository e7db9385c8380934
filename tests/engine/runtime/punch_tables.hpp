#pragma once
// Tables trained by kata::train (the offline pipeline, as `kata train` runs it) on two
// synthetic users (seeds 1, 2) imitating one punch of the embedded actor at 30 Hz:
// the run-time tests on synthetic truth step other seeds through them. Built once.
#include <cstdint>
#include <vector>

#include "engine/core/resample.hpp"
#include "engine/method/marker_groups.hpp"
#include "engine/method/training.hpp"
#include "engine/synth/minimum_jerk_actor.hpp"
#include "engine/synth/synthetic_user.hpp"

namespace kata::test {

struct PunchTables {
  Tables tables;
  Recording actor;
};

inline const PunchTables& punch_tables() {
  static const PunchTables trained = [] {
    PunchTables t;
    t.actor = resample(synthesize_punch_actor({}), 30.0);
    const ResolvedGroups groups = resolve_groups(*builtin_group_set("cmu41"), t.actor.layout());
    TrainingMotion motion{"punch", t.actor, {}};
    for (std::uint32_t seed : {1u, 2u}) {
      SyntheticUserParams user;
      user.seed = seed;
      motion.users.push_back(synthesize_user(t.actor, groups, user).user);
    }
    // The synthetic users' truth is the phase of the punch (they reach 60 % as far), so
    // they are paired by phase (training's default pairs by pose; docs/method.md section 6).
    TrainingParams params;
    params.dtw.path = DtwPath::kPhase;
    t.tables = train({motion}, params).tables;
    return t;
  }();
  return trained;
}

}  // namespace kata::test
