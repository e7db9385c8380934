#pragma once
// Acclaim ASF (skeleton) and AMC (motion) reader, as written by the CMU and HDM05
// databases, with forward kinematics to one virtual marker per bone: the world position
// of the bone's end (and the root), named by bone.
//
// Units: ASF lengths and AMC root translations are in inches scaled by the ASF's
// `:units length` (CMU FAQ: "length 0.45" means one unit = (1/0.45) inch), so
// mm = value / length * 25.4. Angles in degrees (or radians when `:units angle rad`).
// ASF/AMC are Y up; output is in kata's axes (Z up).
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "engine/core/recording.hpp"
#include "engine/kinematics/skeleton.hpp"

namespace kata {

struct AsfBone {
  std::string name;
  int parent = -1;                                         // index into AsfSkeleton::bones, -1 for the root
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();     // unit vector, ASF global axes
  double length = 0.0;                                     // ASF units
  Eigen::Vector3d axis_degrees = Eigen::Vector3d::Zero();  // `axis` angles about x, y, z
  std::vector<char> axis_order{'x', 'y', 'z'};             // the order they are applied in
  Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();      // C: the bone's local frame
  std::vector<char> dof;  // 'x','y','z' rotations, 'X','Y','Z' translations, 'l' length
};

struct AsfSkeleton {
  std::string name;
  double length_unit = 1.0;  // `:units length`
  bool angles_in_degrees = true;
  // bones[0] is the root (position + orientation from `:root`); the others in the
  // order of :bonedata, reordered so that parents come first.
  std::vector<AsfBone> bones;
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();
  std::vector<char> root_order;  // AMC root channel order, e.g. TX TY TZ RX RY RZ as 'X','Y','Z','x','y','z'

  double mm_per_unit() const { return 25.4 / length_unit; }
  int index_of(std::string_view bone) const;
};

// Deliberately wrong variants of the kinematics, for the test that shows the marker
// comparison on real data detects a wrong forward kinematics. Never used otherwise.
struct AsfKinematicsVariant {
  bool reverse_rotation_order = false;  // compose dof/axis Euler angles in the opposite order
  bool axis_on_wrong_side = false;      // C^-1 M C instead of C M C^-1
};

// C of a bone from its axis angles, composed as stated (Acclaim: first listed applied first).
Eigen::Matrix3d asf_axis_matrix(const AsfBone& bone, EulerComposition composition);

AsfSkeleton parse_asf(std::string_view text, const std::string& file);
AsfSkeleton read_asf(const std::string& path);

// Parses AMC motion for `skeleton` and runs forward kinematics. AMC has no rate of its
// own: `rate_hz` comes from the caller (CMU and HDM05 _120 files: 120 Hz).
Recording parse_amc(std::string_view text, const std::string& file, const AsfSkeleton& skeleton, double rate_hz,
                    const AsfKinematicsVariant& variant = {});
Recording read_amc(const std::string& path, const AsfSkeleton& skeleton, double rate_hz,
                   const AsfKinematicsVariant& variant = {});

// AMC files state no rate; the CMU and HDM05 recordings are 120 Hz.
inline constexpr double kDefaultAmcRateHz = 120.0;

}  // namespace kata
