#pragma once
// The shared input of the peer benchmarks: tables whose regression index (the
// primitives' objective arrays, tests/engine/runtime/step_tables.hpp) and whose actor
// frames (a pose database) describe the same motions, and one walk of queries that
// both the regression index and the pose search answer.
//
// The actor frames are not step_tables' straight sweeps (poses on a line make a k-d
// tree look better than it is on real motion): motion m's 3 x ref_frames actor frames
// are the takes of a synthetic performer (engine/synth, seed m + 1: its own body, tempo
// and noise) punching again and again as the embedded minimum-jerk actor does, at
// 30 Hz. Markers: the first `markers` of the CMU 41 in group round-robin order
// (marker_preference_order), so every body part keeps a marker as the count shrinks.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/tables/tables.hpp"

namespace kata::bench {

struct PeerShape {
  std::size_t motions = 10;
  std::uint32_t ref_frames = 100;  // per primitive; 3 primitives per motion
  std::size_t markers = 30;        // 15..41
};

inline constexpr std::size_t kPeerPrimitives = 3;

// The layout's labels ordered by rounds over the cmu41 groups: the first member of every
// group, then the second of every group that has one, ... Labels of no group come last.
std::vector<std::string> marker_preference_order(const MarkerLayout& layout);

// Throws std::invalid_argument when markers is outside 15..41 or motions outside
// 1..kMaxMotions. The result passes validate_tables.
Tables peer_tables(const PeerShape& shape);

struct PeerQuery {
  std::uint16_t motion = 0;
  std::uint16_t primitive = 0;
  std::uint32_t actor_frame = 0;          // the truth: the frame the user is at
  double objective_mm = 0.0;              // the regression's estimate for it (truth + noise)
  std::vector<float> positions;           // the actor's pose at actor_frame plus noise, [marker][axis] mm
  std::vector<float> previous_positions;  // the same at the frame before (the frame itself at 0)
};

// `count` queries walking through the motions as a live user would: runs of 90
// consecutive frames of one motion, then a jump to another. Noise: Gaussian, 10 mm on
// every coordinate, 15 mm on the objective. Seeded, reproducible.
std::vector<PeerQuery> peer_query_walk(const Tables& tables, std::size_t count, std::uint32_t seed = 7);

}  // namespace kata::bench
