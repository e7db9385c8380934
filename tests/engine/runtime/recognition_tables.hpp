#pragma once
// Generated tables for the recognisers' tests and benchmarks: `motions` x `primitives`
// primitives, each with a reference pattern of `frames` frames of `markers` markers.
// Every pattern is a smooth trajectory of its own (a distinct phase, frequency and
// amplitude per primitive and marker), so no two primitives share a frame. The rest of
// the tables is minimal but valid (validate_tables passes).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "engine/tables/tables.hpp"

namespace kata::test {

inline Tables recognition_tables(std::size_t motions, std::size_t primitives, std::uint32_t frames, std::size_t markers,
                                 std::uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  Tables t;
  t.rate_hz = 30.0;
  for (std::size_t k = 0; k < markers; ++k) t.user_markers.push_back("M" + std::to_string(k));
  t.user_root_markers = {0};
  // A body-size measure (tables v2): recognition does not use it, validation needs it.
  t.user_reference_size_mm = 1000.0f;
  t.user_size_pairs = {SizePair{0, 1, 500.0f}};
  t.actor_markers = {"hand", "foot"};
  t.actor_groups = {"limbs"};
  t.actor_group_markers = {{0, 1}};
  // A body: each marker's rest position, shared by every primitive (as a real user's).
  std::vector<float> rest(markers * 3);
  for (float& v : rest) v = (uniform(rng) - 0.5f) * 1600.0f;
  for (std::size_t m = 0; m < motions; ++m) {
    MotionTable motion;
    motion.name = "motion-" + std::to_string(m);
    motion.actor_frames = static_cast<std::uint32_t>(primitives * frames);
    motion.actor_positions.assign(std::size_t{motion.actor_frames} * t.actor_markers.size() * 3, 0.0f);
    for (std::size_t p = 0; p < primitives; ++p) {
      PrimitiveTable prim;
      prim.name = "stroke-" + std::to_string(p);
      prim.actor_start = static_cast<std::uint32_t>(p * frames);
      prim.actor_end = prim.actor_start + frames;
      prim.variables = {{0, 0}, {0, 1}};
      prim.subsets.resize(3);
      for (std::uint32_t f = 0; f < frames; ++f) prim.objective.push_back(static_cast<float>(f));
      prim.by_objective.resize(frames);
      std::iota(prim.by_objective.begin(), prim.by_objective.end(), prim.actor_start);
      prim.reference_frames = frames;
      prim.reference_actor_frames = prim.by_objective;  // reference frame j stands for actor frame start + j
      std::vector<float> phase(markers * 3), amplitude(markers * 3), speed(markers * 3);
      for (std::size_t i = 0; i < markers * 3; ++i) {
        phase[i] = uniform(rng) * 6.2832f;
        amplitude[i] = 100.0f + uniform(rng) * 300.0f;
        speed[i] = 0.5f + uniform(rng) * 1.5f;
      }
      for (std::uint32_t j = 0; j < frames; ++j) {
        const float s = static_cast<float>(j) / static_cast<float>(frames);
        for (std::size_t i = 0; i < markers * 3; ++i) {
          prim.reference.push_back(rest[i] + amplitude[i] * std::sin(phase[i] + 6.2832f * speed[i] * s));
        }
      }
      motion.primitives.push_back(std::move(prim));
    }
    t.motions.push_back(std::move(motion));
  }
  return t;
}

// Reference frame j of candidate (motion, primitive) as a live frame (doubles).
inline std::vector<double> reference_frame(const Tables& t, std::size_t motion, std::size_t primitive, std::size_t j) {
  const PrimitiveTable& p = t.motions[motion].primitives[primitive];
  const std::size_t values = t.user_markers.size() * 3;
  return std::vector<double>(p.reference.begin() + static_cast<std::ptrdiff_t>(j * values),
                             p.reference.begin() + static_cast<std::ptrdiff_t>((j + 1) * values));
}

}  // namespace kata::test
