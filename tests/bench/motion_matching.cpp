#include "tests/bench/motion_matching.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>
#include <nanoflann.hpp>

namespace kata::bench {
namespace {

std::uint16_t marker_named(const Tables& tables, const std::string& label) {
  for (std::size_t a = 0; a < tables.actor_markers.size(); ++a) {
    if (tables.actor_markers[a] == label) return static_cast<std::uint16_t>(a);
  }
  throw std::invalid_argument("motion matching: the tables have no actor marker '" + label + "'");
}

std::vector<std::uint16_t> pelvis_root(const Tables& tables) {
  std::vector<std::uint16_t> root;
  for (const char* label : {"LFWT", "RFWT", "LBWT", "RBWT"}) {
    for (std::size_t a = 0; a < tables.actor_markers.size(); ++a) {
      if (tables.actor_markers[a] == label) root.push_back(static_cast<std::uint16_t>(a));
    }
  }
  if (root.empty()) {
    for (std::size_t a = 0; a < tables.actor_markers.size(); ++a) root.push_back(static_cast<std::uint16_t>(a));
  }
  return root;
}

}  // namespace

PoseFeatureSpec whole_pose_features(const Tables& tables) {
  PoseFeatureSpec spec;
  spec.root_markers = pelvis_root(tables);
  for (std::size_t a = 0; a < tables.actor_markers.size(); ++a)
    spec.feature_markers.push_back(static_cast<std::uint16_t>(a));
  return spec;
}

PoseFeatureSpec key_marker_features(const Tables& tables, const std::vector<std::string>& key_markers) {
  PoseFeatureSpec spec;
  spec.root_markers = pelvis_root(tables);
  for (const std::string& label : key_markers) spec.feature_markers.push_back(marker_named(tables, label));
  spec.velocities = true;
  return spec;
}

PoseDatabase::PoseDatabase(const Tables& tables, PoseFeatureSpec spec)
    : spec_(std::move(spec)), actor_markers_(tables.actor_markers.size()) {
  for (const auto* list : {&spec_.root_markers, &spec_.feature_markers}) {
    if (list->empty()) throw std::invalid_argument("motion matching: a feature spec needs root and feature markers");
    for (std::uint16_t a : *list) {
      if (a >= actor_markers_) {
        throw std::invalid_argument("motion matching: marker " + std::to_string(a) + " is beyond the tables' " +
                                    std::to_string(actor_markers_) + " actor markers");
      }
    }
  }
  dimensions_ = spec_.feature_markers.size() * 3 * (spec_.velocities ? 2 : 1);
  for (std::size_t m = 0; m < tables.motions.size(); ++m) {
    const MotionTable& motion = tables.motions[m];
    for (std::uint32_t f = 0; f < motion.actor_frames; ++f) {
      const float* pose = &motion.actor_positions[std::size_t{f} * actor_markers_ * 3];
      for (std::size_t v = 0; v < actor_markers_ * 3; ++v) {
        if (std::isnan(pose[v])) {
          throw std::invalid_argument("motion matching: motion " + std::to_string(m) + " '" + motion.name + "' frame " +
                                      std::to_string(f) + " has an invalid marker");
        }
      }
      const float* previous = f == 0 ? pose : pose - actor_markers_ * 3;
      rows_.resize(rows_.size() + dimensions_);
      features(pose, previous, &rows_[rows_.size() - dimensions_]);
      motion_.push_back(static_cast<std::uint16_t>(m));
      actor_frame_.push_back(f);
    }
  }
}

void PoseDatabase::features(const float* positions, const float* previous_positions, float* out) const {
  const auto root_of = [this](const float* pose, int axis) {
    float sum = 0.0f;
    for (std::uint16_t r : spec_.root_markers) sum += pose[r * 3 + axis];
    return sum / static_cast<float>(spec_.root_markers.size());
  };
  float root[3], previous_root[3];
  for (int axis = 0; axis < 3; ++axis) {
    root[axis] = root_of(positions, axis);
    previous_root[axis] = root_of(previous_positions, axis);
  }
  std::size_t d = 0;
  for (std::uint16_t a : spec_.feature_markers) {
    for (int axis = 0; axis < 3; ++axis, ++d) out[d] = positions[a * 3 + axis] - root[axis];
  }
  if (!spec_.velocities) return;
  for (std::uint16_t a : spec_.feature_markers) {
    for (int axis = 0; axis < 3; ++axis, ++d) {
      // The velocity of the marker in the root's frame, as motion matching takes it.
      const float now = positions[a * 3 + axis] - root[axis];
      const float before = previous_positions[a * 3 + axis] - previous_root[axis];
      out[d] = now - before;
    }
  }
}

PoseMatch nearest_by_brute_force(const PoseDatabase& database, const float* query) {
  // Each row's distance through Eigen, which vectorises the sum over the dimensions
  // (packets of 4 or 8 floats, several accumulators): as fair to this peer as kata's
  // own vectorised distance kernel is to kata. A plain loop stays scalar, since the
  // compiler may not reorder a float sum.
  using RowVector = Eigen::Map<const Eigen::Matrix<float, 1, Eigen::Dynamic>>;
  PoseMatch best{0, std::numeric_limits<float>::infinity()};
  const auto dims = static_cast<Eigen::Index>(database.dimensions());
  const RowVector q(query, dims);
  for (std::size_t e = 0; e < database.size(); ++e) {
    const float sum = (RowVector(database.row(e), dims) - q).squaredNorm();
    if (sum < best.squared_distance) best = {e, sum};
  }
  return best;
}

using KdTreeIndex = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Adaptor<float, PoseDatabase, float>, PoseDatabase,
                                                        -1, std::size_t>;

struct PoseKdTree::Index {
  Index(const PoseDatabase& database, std::size_t leaf_size)
      : tree(database.dimensions(), database, nanoflann::KDTreeSingleIndexAdaptorParams(leaf_size)) {}
  KdTreeIndex tree;
};

PoseKdTree::PoseKdTree(const PoseDatabase& database, std::size_t leaf_size)
    : index_(std::make_unique<Index>(database, leaf_size)) {}

PoseKdTree::~PoseKdTree() = default;

PoseMatch PoseKdTree::nearest(const float* query) const {
  std::size_t entry = 0;
  float squared_distance = std::numeric_limits<float>::infinity();
  nanoflann::KNNResultSet<float, std::size_t> result(1);
  result.init(&entry, &squared_distance);
  index_->tree.findNeighbors(result, query, nanoflann::SearchParams());
  return {entry, squared_distance};
}

}  // namespace kata::bench
