#pragma once
// The kiosk tests' installation: two motions of the embedded minimum-jerk actor at
// 30 Hz, a right straight punch and its mirror image (a left punch: x negated, L/R
// labels swapped), trained by kata::train (DTW pairing, as `kata train` does) on two
// default synthetic users each (engine/synth: body 0.85 of the actor's). These are the
// "installation's default tables" a visitor falls back to. Built once per binary.
//
// The visitor (kiosk_visitor) is another synthetic user with a body clearly unlike the
// actor's (0.8, the same bones for every motion and take), imitating a motion once.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/resample.hpp"
#include "engine/method/marker_groups.hpp"
#include "engine/method/training.hpp"
#include "engine/synth/minimum_jerk_actor.hpp"
#include "engine/synth/synthetic_user.hpp"

namespace kata::test {

// The actor mirrored across the sagittal plane (x -> -x), L* and R* labels swapped so
// that every label still names the same body part.
inline Recording mirrored(const Recording& actor) {
  const MarkerLayout& layout = actor.layout();
  std::vector<std::size_t> source(layout.count());
  for (std::size_t m = 0; m < layout.count(); ++m) {
    std::string twin = layout.labels[m];
    if (!twin.empty() && (twin[0] == 'L' || twin[0] == 'R')) twin[0] = twin[0] == 'L' ? 'R' : 'L';
    const int t = layout.index_of(twin);
    source[m] = t >= 0 ? static_cast<std::size_t>(t) : m;
  }
  Recording out(layout, actor.rate_hz());
  out.source = actor.source;
  out.source.path += " (mirrored)";
  std::vector<Vec3f> p(layout.count());
  std::vector<bool> valid(layout.count());
  for (std::size_t f = 0; f < actor.frame_count(); ++f) {
    for (std::size_t m = 0; m < layout.count(); ++m) {
      const Vec3f& q = actor.position(f, source[m]);
      p[m] = Vec3f(-q.x(), q.y(), q.z());
      valid[m] = actor.valid(f, source[m]);
    }
    out.append_frame(p, valid);
  }
  return out;
}

struct KioskInstallation {
  std::vector<Recording> actors;  // per motion, 30 Hz
  ResolvedGroups groups;
  Tables tables;
};

// The installation with each punch performed `repetitions` times (1 punch: 2.2 s, 66
// frames at 30 Hz; 2: 3.8 s, 115 frames).
inline KioskInstallation build_kiosk_installation(int repetitions) {
  KioskInstallation k;
  SynthActorOptions actor;
  actor.repetitions = repetitions;
  const Recording right = resample(synthesize_punch_actor(actor), 30.0);
  k.actors = {right, mirrored(right)};
  k.groups = resolve_groups(*builtin_group_set("cmu41"), right.layout());
  std::vector<TrainingMotion> motions;
  const char* names[] = {"right-punch", "left-punch"};
  for (std::size_t m = 0; m < k.actors.size(); ++m) {
    TrainingMotion motion{names[m], k.actors[m], {}};
    for (std::uint32_t seed : {1u, 2u}) {
      SyntheticUserParams user;
      user.seed = seed + 10 * static_cast<std::uint32_t>(m);
      motion.users.push_back(synthesize_user(k.actors[m], k.groups, user).user);
    }
    motions.push_back(std::move(motion));
  }
  k.tables = train(motions, TrainingParams{}).tables;
  return k;
}

// One punch per motion; built once.
inline const KioskInstallation& kiosk_installation() {
  static const KioskInstallation built = build_kiosk_installation(1);
  return built;
}

// The visitor imitating motion `motion` of `k` once (seeded take; the same body, 0.8 of
// the actor's, for every seed).
inline SyntheticUser kiosk_visitor(const KioskInstallation& k, std::size_t motion, std::uint32_t seed) {
  SyntheticUserParams p;
  p.seed = seed;
  p.body_scale = 0.8;
  p.segment_scale_jitter = 0.0;
  p.reaction_lag_s = 0.25;
  p.time_warp = 0.05;
  return synthesize_user(k.actors[motion], k.groups, p);
}

inline SyntheticUser kiosk_visitor(std::size_t motion, std::uint32_t seed) {
  return kiosk_visitor(kiosk_installation(), motion, seed);
}

}  // namespace kata::test
