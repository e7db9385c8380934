#include "engine/kinematics/skeleton.hpp"

#include <cassert>
#include <cctype>
#include <numbers>

namespace kata {

Eigen::Matrix3d axis_rotation(char axis, double degrees) {
  const double radians = degrees * std::numbers::pi / 180.0;
  switch (std::tolower(static_cast<unsigned char>(axis))) {
    case 'x': return Eigen::AngleAxisd(radians, Eigen::Vector3d::UnitX()).toRotationMatrix();
    case 'y': return Eigen::AngleAxisd(radians, Eigen::Vector3d::UnitY()).toRotationMatrix();
    default: return Eigen::AngleAxisd(radians, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
}

Eigen::Matrix3d compose_euler(std::span<const char> axes, std::span<const double> degrees,
                              EulerComposition composition) {
  assert(axes.size() == degrees.size());
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const Eigen::Matrix3d step = axis_rotation(axes[i], degrees[i]);
    r = composition == EulerComposition::kFirstListedOutermost ? Eigen::Matrix3d(r * step) : Eigen::Matrix3d(step * r);
  }
  return r;
}

void forward_kinematics(const JointTree& tree, std::span<const Eigen::Matrix3d> local_rotation,
                        std::span<const Eigen::Vector3d> local_offset, std::span<Eigen::Vector3d> world_position,
                        std::span<Eigen::Matrix3d> world_rotation) {
  for (std::size_t j = 0; j < tree.size(); ++j) {
    const int p = tree.parent[j];
    if (p < 0) {
      world_rotation[j] = local_rotation[j];
      world_position[j] = local_offset[j];
    } else {
      const auto parent = static_cast<std::size_t>(p);
      world_position[j] = world_position[parent] + world_rotation[parent] * local_offset[j];
      world_rotation[j] = world_rotation[parent] * local_rotation[j];
    }
  }
}

}  // namespace kata
