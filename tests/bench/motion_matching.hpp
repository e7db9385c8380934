#pragma once
// The peer a user of kata would otherwise pick to choose the actor frame to show:
// motion matching (Chai & Hodgins 2005; Clavet 2016), a nearest-neighbour search of
// the pose over every actor frame of every motion. It is a baseline for the benchmarks
//, not part of the engine.
//
// What is compared, honestly:
//  - the database is every actor frame of every motion of a Tables (its
//    actor_positions), one feature vector per frame;
//  - a query is the pose the actor would be in: the actor marker positions of a frame,
//    as a user's pose perfectly retargeted into the actor's space would give them (kata
//    never needs that retargeting; a motion-matching system does, and its cost is not
//    counted here, which favours the peer);
//  - features are root-relative (the root: the mean of the selected pelvis markers) so
//    that where the actor stands does not matter; facing is not normalised (every take
//    faces +Y).
// Two kinds of feature set: the whole pose (every actor marker, 3 coordinates each, mm)
// and the reduced sets motion-matching systems use (a few key markers' positions, mm,
// and velocities, mm per actor frame at the tables' rate, all weighted 1). Per-dimension
// standardisation was tried and dropped: markers that barely move in a punch (the heels)
// then weigh their noise as much as the wrists' travel, and the search finds the true
// frame about 5x less often.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/tables/tables.hpp"

namespace kata::bench {

struct PoseFeatureSpec {
  std::vector<std::uint16_t> root_markers;     // actor markers whose mean is the root
  std::vector<std::uint16_t> feature_markers;  // actor markers whose root-relative position is a feature
  bool velocities = false;                     // also each feature marker's velocity (mm per actor frame)
};

// The whole pose: every actor marker of the tables. Root: the actor markers labelled
// LFWT/RFWT/LBWT/RBWT that the tables have (all markers when none).
PoseFeatureSpec whole_pose_features(const Tables& tables);

// A reduced set: the root-relative positions and the velocities of the actor markers
// labelled `key_markers` (6 values each). The benchmarks use wrists and heels (LWRA,
// RWRA, LHEE, RHEE: 24 dimensions) and wrists alone (12). Throws
// std::invalid_argument naming a key marker the tables lack.
PoseFeatureSpec key_marker_features(const Tables& tables, const std::vector<std::string>& key_markers);
inline const std::vector<std::string> kWristsAndHeels{"LWRA", "RWRA", "LHEE", "RHEE"};
inline const std::vector<std::string> kWrists{"LWRA", "RWRA"};

// Every actor frame of every motion as a feature vector (row-major, float), plus which
// motion and frame each row is. Also the nanoflann dataset adaptor of its rows.
class PoseDatabase {
 public:
  // Throws std::invalid_argument when the spec names a marker the tables lack or an
  // actor position is invalid (NaN): a pose search needs complete poses.
  PoseDatabase(const Tables& tables, PoseFeatureSpec spec);

  std::size_t size() const { return motion_.size(); }
  std::size_t dimensions() const { return dimensions_; }
  const float* row(std::size_t entry) const { return &rows_[entry * dimensions_]; }
  std::uint16_t motion(std::size_t entry) const { return motion_[entry]; }
  std::uint32_t actor_frame(std::size_t entry) const { return actor_frame_[entry]; }

  // The feature vector of a pose given as actor marker positions [marker][axis] (mm)
  // of the frame and of the one before it (for velocities; pass the frame itself when
  // there is none). out has dimensions() values.
  void features(const float* positions, const float* previous_positions, float* out) const;

  // nanoflann's dataset interface.
  std::size_t kdtree_get_point_count() const { return size(); }
  float kdtree_get_pt(std::size_t entry, std::size_t dimension) const { return rows_[entry * dimensions_ + dimension]; }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;  // let nanoflann compute it
  }

 private:
  PoseFeatureSpec spec_;
  std::size_t actor_markers_ = 0;
  std::size_t dimensions_ = 0;
  std::vector<float> rows_;
  std::vector<std::uint16_t> motion_;
  std::vector<std::uint32_t> actor_frame_;
};

struct PoseMatch {
  std::size_t entry = 0;          // row of the database
  float squared_distance = 0.0f;  // in the database's feature scale
};

// The exact nearest row by exhaustive search: O(rows x dimensions).
PoseMatch nearest_by_brute_force(const PoseDatabase& database, const float* query);

// The exact nearest row by a k-d tree (nanoflann, built once): O(log rows) at low
// dimension, degrading towards exhaustive search as the dimension grows.
class PoseKdTree {
 public:
  explicit PoseKdTree(const PoseDatabase& database, std::size_t leaf_size = 10);
  ~PoseKdTree();
  PoseKdTree(const PoseKdTree&) = delete;
  PoseKdTree& operator=(const PoseKdTree&) = delete;

  PoseMatch nearest(const float* query) const;

 private:
  struct Index;
  std::unique_ptr<Index> index_;
};

}  // namespace kata::bench
