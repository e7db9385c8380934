#include <array>

#include <gtest/gtest.h>

#include "engine/kinematics/skeleton.hpp"

namespace kata {
namespace {

TEST(ComposeEuler, TheTwoConventionsMultiplyInOppositeOrders) {
  const std::array<char, 2> axes{'z', 'x'};
  const std::array<double, 2> degrees{90, 90};
  const Eigen::Matrix3d rz = axis_rotation('z', 90), rx = axis_rotation('x', 90);
  EXPECT_TRUE(compose_euler(axes, degrees, EulerComposition::kFirstListedOutermost).isApprox(rz * rx));
  EXPECT_TRUE(compose_euler(axes, degrees, EulerComposition::kFirstListedAppliedFirst).isApprox(rx * rz));
  // A quarter turn about z takes x to y (right-handed).
  EXPECT_TRUE((rz * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
}

TEST(ForwardKinematics, ChainOfTwoJoints) {
  JointTree tree;
  tree.names = {"root", "child", "grandchild"};
  tree.parent = {-1, 0, 1};
  const std::array<Eigen::Matrix3d, 3> rotation{axis_rotation('z', 90), axis_rotation('z', 90),
                                                Eigen::Matrix3d::Identity()};
  const std::array<Eigen::Vector3d, 3> offset{Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(10, 0, 0),
                                              Eigen::Vector3d(5, 0, 0)};
  std::array<Eigen::Vector3d, 3> position;
  std::array<Eigen::Matrix3d, 3> world;
  forward_kinematics(tree, rotation, offset, position, world);
  EXPECT_TRUE(position[0].isApprox(Eigen::Vector3d(1, 1, 1)));
  EXPECT_TRUE(position[1].isApprox(Eigen::Vector3d(1, 11, 1)));   // root turned x onto y
  EXPECT_TRUE(position[2].isApprox(Eigen::Vector3d(-4, 11, 1)));  // two quarter turns: x onto -x
}

}  // namespace
}  // namespace kata
