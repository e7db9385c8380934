#pragma once
// Constructed tables with a known answer, for the frame step's and the retrievers'
// tests and for its benchmark: every primitive is a phase s in [0, 1] that the user's
// pose and the actor's pose both follow linearly, so the regression of every subset of
// variables is exact and the actor frame a user pose stands for is known.
//
// Motion m, primitive p (of P), L actor frames per primitive, back to back:
//  - actor frame actor_start + k has phase k / (L - 1); actor marker a is at
//    (60 a + 400 s, 20 m, 15 a) mm (it sweeps 400 mm along x over the primitive);
//  - objective y of that frame = objective_step_mm * k (ascending, by_objective = order);
//  - user marker 0 is the root; user marker u > 0, root-relative, at phase s:
//    x = 40 u + 200 c_u s, y = a pattern of its own per (m, p), z = 0 (c_u = 1 + 0.1 u);
//  - variables: user markers 1..V, axis x; every subset regression averages the visible
//    ones' phase estimates: y = objective_range * mean over the subset of (x_u - 40 u) / (200 c_u).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/frame.hpp"
#include "engine/tables/tables.hpp"

namespace kata::test {

struct StepTablesShape {
  std::size_t motions = 2;
  std::size_t primitives = 2;
  std::uint32_t frames = 40;  // actor frames = reference frames per primitive
  std::size_t markers = 8;    // user markers, and actor markers
  std::size_t variables = 3;  // selected variables per primitive, <= markers - 1
  double objective_step_mm = 10.0;
};

inline double user_marker_gain(std::size_t u) { return 1.0 + 0.1 * static_cast<double>(u); }

// The root-relative user pose of primitive (m, p) at phase s: [3 u + axis].
inline std::vector<double> step_user_pose(const StepTablesShape& shape, std::size_t m, std::size_t p, double s) {
  std::vector<double> pose(3 * shape.markers, 0.0);
  const double which = static_cast<double>(m * shape.primitives + p + 1);
  for (std::size_t u = 1; u < shape.markers; ++u) {
    const double du = static_cast<double>(u);
    pose[3 * u] = 40.0 * du + 200.0 * user_marker_gain(u) * s;
    // Different for each primitive, also at rest, so the recognisers can tell them apart.
    pose[3 * u + 1] = 150.0 * std::sin(0.7 * which * du + 2.0 * s) + 30.0 * which;
    pose[3 * u + 2] = 0.0;
  }
  return pose;
}

inline Tables step_tables(const StepTablesShape& shape) {
  Tables t;
  t.rate_hz = 30.0;
  for (std::size_t u = 0; u < shape.markers; ++u) t.user_markers.push_back("U" + std::to_string(u));
  t.user_root_markers = {0};
  // A body-size measure (tables v2): the frame step's scale is set directly in tests.
  t.user_reference_size_mm = 1000.0f;
  t.user_size_pairs = {SizePair{0, 1, 500.0f}};
  for (std::size_t a = 0; a < shape.markers; ++a) t.actor_markers.push_back("A" + std::to_string(a));
  t.actor_groups = {"body"};
  t.actor_group_markers.emplace_back();
  for (std::size_t a = 0; a < shape.markers; ++a) t.actor_group_markers[0].push_back(static_cast<std::uint16_t>(a));
  const std::uint32_t L = shape.frames;
  const double range = shape.objective_step_mm * (L - 1);
  for (std::size_t m = 0; m < shape.motions; ++m) {
    MotionTable motion;
    motion.name = "motion" + std::to_string(m);
    motion.actor_frames = static_cast<std::uint32_t>(shape.primitives) * L;
    motion.actor_positions.resize(std::size_t{motion.actor_frames} * shape.markers * 3);
    for (std::size_t p = 0; p < shape.primitives; ++p) {
      PrimitiveTable prim;
      prim.name = "primitive" + std::to_string(p);
      prim.actor_start = static_cast<std::uint32_t>(p) * L;
      prim.actor_end = prim.actor_start + L;
      prim.objective_group = 0;
      for (std::size_t i = 0; i < shape.variables; ++i)
        prim.variables.push_back({static_cast<std::uint16_t>(i + 1), 0});
      const std::size_t V = shape.variables;
      for (unsigned mask = 1; mask < (1u << V); ++mask) {
        SubsetRegression r;
        int visible = 0;
        for (std::size_t i = 0; i < V; ++i) visible += (mask >> i) & 1u;
        for (std::size_t i = 0; i < V; ++i) {
          if (((mask >> i) & 1u) == 0) continue;
          const std::size_t u = i + 1;
          const double w = range / (200.0 * user_marker_gain(u) * visible);
          r.coefficient[i] = w;
          r.intercept -= w * 40.0 * static_cast<double>(u);
        }
        r.r2 = 1.0f;
        prim.subsets.push_back(r);
      }
      for (std::uint32_t k = 0; k < L; ++k) {
        const double s = L > 1 ? static_cast<double>(k) / (L - 1) : 0.0;
        prim.objective.push_back(static_cast<float>(shape.objective_step_mm * k));
        prim.by_objective.push_back(prim.actor_start + k);
        for (std::size_t a = 0; a < shape.markers; ++a) {
          float* pos = &motion.actor_positions[(std::size_t{prim.actor_start + k} * shape.markers + a) * 3];
          pos[0] = static_cast<float>(60.0 * static_cast<double>(a) + 400.0 * s);
          pos[1] = static_cast<float>(20.0 * static_cast<double>(m));
          pos[2] = static_cast<float>(15.0 * static_cast<double>(a));
        }
        for (double v : step_user_pose(shape, m, p, s)) prim.reference.push_back(static_cast<float>(v));
        prim.reference_actor_frames.push_back(prim.actor_start + k);
      }
      prim.reference_frames = L;
      prim.r2 = prim.adjusted_r2 = 1.0f;
      prim.predictive_r2 = std::nanf("");
      motion.primitives.push_back(std::move(prim));
    }
    t.motions.push_back(std::move(motion));
  }
  return t;
}

// A live frame of primitive (m, p) at phase s, the root standing at `root` (mm).
inline Frame step_user_frame(const StepTablesShape& shape, std::size_t m, std::size_t p, double s,
                             const Vec3f& root = Vec3f(1000.0f, 2000.0f, 900.0f)) {
  const std::vector<double> pose = step_user_pose(shape, m, p, s);
  Frame f;
  f.marker_count = static_cast<std::uint16_t>(shape.markers);
  for (std::size_t u = 0; u < shape.markers; ++u) {
    f.set_marker(u, root + Vec3f(static_cast<float>(pose[3 * u]), static_cast<float>(pose[3 * u + 1]),
                                 static_cast<float>(pose[3 * u + 2])));
  }
  return f;
}

}  // namespace kata::test
