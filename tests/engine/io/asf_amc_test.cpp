// ASF/AMC on small hand-written skeletons whose forward kinematics is worked out by
// hand in the comments, and the errors of malformed files.
#include <functional>

#include <gtest/gtest.h>

#include "engine/io/asf_amc.hpp"
#include "engine/io/input_error.hpp"

namespace kata {
namespace {

// Units: length 1.0, so one ASF unit is one inch (25.4 mm).
// root -> a: direction +x, length 10, dof rz
//      -> b (child of a): direction +z, length 5, axis 0 0 90 (C = Rz90), dof rx
//   root -> c: direction +y, length 1, dof rx rz
const char* kSkeleton = R"(# test skeleton
:version 1.10
:name test
:units
  mass 1.0
  length 1.0
  angle deg
:documentation
  hand-made
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name a
     direction 1 0 0
     length 10
     axis 0 0 0 XYZ
     dof rz
     limits (-180 180)
  end
  begin
     id 2
     name b
     direction 0 0 1
     length 5
     axis 0 0 90 XYZ
     dof rx
     limits (-180 180)
  end
  begin
     id 3
     name c
     direction 0 1 0
     length 1
     axis 0 0 0 XYZ
     dof rx rz
     limits (-180 180)
            (-180 180)
  end
:hierarchy
  begin
    root a c
    a b
  end
)";

const char* kMotion = R"(:FULLY-SPECIFIED
:DEGREES
1
root 0 0 0 0 0 0
a 90
b 90
c 90 90
2
root 1 2 3 0 0 0
a 0
b 0
c 0 0
)";

constexpr double kInch = 25.4;

Eigen::Vector3f at(const Recording& r, std::size_t frame, const AsfSkeleton& s, const char* bone) {
  return r.position(frame, static_cast<std::size_t>(s.index_of(bone)));
}

// Y-up (x, y, z) inches -> kata's Z-up (x, -z, y) mm.
Eigen::Vector3f z_up_mm(double x, double y, double z) {
  return Eigen::Vector3f(static_cast<float>(x * kInch), static_cast<float>(-z * kInch), static_cast<float>(y * kInch));
}

void expect_near(const Eigen::Vector3f& actual, const Eigen::Vector3f& expected) {
  EXPECT_NEAR(actual.x(), expected.x(), 1e-3) << actual.transpose();
  EXPECT_NEAR(actual.y(), expected.y(), 1e-3) << actual.transpose();
  EXPECT_NEAR(actual.z(), expected.z(), 1e-3) << actual.transpose();
}

TEST(AsfAmc, ParsesSkeletonStructureAndUnits) {
  const AsfSkeleton s = parse_asf(kSkeleton, "test.asf");
  ASSERT_EQ(s.bones.size(), 4u);
  EXPECT_EQ(s.bones[0].name, "root");
  EXPECT_EQ(s.bones[s.index_of("b")].parent, s.index_of("a"));
  EXPECT_EQ(s.bones[s.index_of("a")].parent, 0);
  EXPECT_DOUBLE_EQ(s.mm_per_unit(), 25.4);
  EXPECT_EQ(s.bones[s.index_of("c")].dof, (std::vector<char>{'x', 'z'}));
}

TEST(AsfAmc, CmuLengthUnitConvertsToMillimetres) {
  std::string text = kSkeleton;
  text.replace(text.find("length 1.0"), 10, "length 0.45");
  const AsfSkeleton s = parse_asf(text, "cmu.asf");
  // CMU FAQ: 1 unit = (1/0.45) x 2.54 cm = 56.444 mm.
  EXPECT_NEAR(s.mm_per_unit(), 56.4444, 1e-3);
}

TEST(AsfAmc, ForwardKinematicsMatchesHandComputation) {
  const AsfSkeleton s = parse_asf(kSkeleton, "test.asf");
  const Recording r = parse_amc(kMotion, "test.amc", s, 120.0);
  ASSERT_EQ(r.frame_count(), 2u);
  // Frame 1: a = Rz90 (10,0,0) = (0,10,0).
  expect_near(at(r, 0, s, "a"), z_up_mm(0, 10, 0));
  // b: C M C^-1 = Rz90 Rx90 Rz-90 = Ry90; G_b = Rz90 Ry90; G_b (0,0,5) = Rz90 (5,0,0) = (0,5,0).
  expect_near(at(r, 0, s, "b"), z_up_mm(0, 15, 0));
  // c: dof rx rz applied x first: M = Rz90 Rx90; M (0,1,0) = Rz90 (0,0,1) = (0,0,1).
  expect_near(at(r, 0, s, "c"), z_up_mm(0, 0, 1));
  // Frame 2: rest pose translated by (1,2,3).
  expect_near(at(r, 1, s, "root"), z_up_mm(1, 2, 3));
  expect_near(at(r, 1, s, "a"), z_up_mm(11, 2, 3));
  expect_near(at(r, 1, s, "b"), z_up_mm(11, 2, 8));
  expect_near(at(r, 1, s, "c"), z_up_mm(1, 3, 3));
  EXPECT_EQ(r.source.up_axis, UpAxis::Y);
}

TEST(AsfAmc, WrongVariantsGiveDifferentPositions) {
  const AsfSkeleton s = parse_asf(kSkeleton, "test.asf");
  AsfKinematicsVariant wrong_side;
  wrong_side.axis_on_wrong_side = true;
  // C^-1 M C = Ry(-90): (0,0,5) -> (-5,0,0) -> Rz90 -> (0,-5,0).
  expect_near(at(parse_amc(kMotion, "t.amc", s, 120.0, wrong_side), 0, s, "b"), z_up_mm(0, 5, 0));
  AsfKinematicsVariant reversed;
  reversed.reverse_rotation_order = true;
  // M = Rx90 Rz90: (0,1,0) -> (-1,0,0) -> (-1,0,0).
  expect_near(at(parse_amc(kMotion, "t.amc", s, 120.0, reversed), 0, s, "c"), z_up_mm(-1, 0, 0));
}

TEST(AsfAmc, RadiansInTheMotionFile) {
  const AsfSkeleton s = parse_asf(kSkeleton, "test.asf");
  const Recording r = parse_amc(":RADIANS\n1\nroot 0 0 0 0 0 0\na 1.5707963267948966\nb 0\nc 0 0\n", "r.amc", s, 30);
  expect_near(at(r, 0, s, "a"), z_up_mm(0, 10, 0));
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(AsfAmc, MalformedSkeletonsAreRefusedWithFileAndLine) {
  EXPECT_EQ(error_of([] { parse_asf(":root\n order TX\n", "x.asf"); }), "x.asf: no :bonedata section");
  std::string unknown_parent = kSkeleton;
  unknown_parent.replace(unknown_parent.find("    a b"), 7, "    q b");
  EXPECT_NE(error_of([&] { parse_asf(unknown_parent, "p.asf"); }).find("unknown parent 'q'"), std::string::npos);
  std::string orphan = kSkeleton;
  orphan.replace(orphan.find("    a b\n"), 8, "");
  EXPECT_NE(error_of([&] { parse_asf(orphan, "o.asf"); }).find("'b' is not connected to the root"), std::string::npos);
  std::string bad_number = kSkeleton;
  bad_number.replace(bad_number.find("length 10"), 9, "length 1x");
  EXPECT_NE(error_of([&] { parse_asf(bad_number, "n.asf"); }).find("n.asf:20: expected a number for bone length"),
            std::string::npos)
      << error_of([&] { parse_asf(bad_number, "n.asf"); });
  std::string unknown_dof = kSkeleton;
  unknown_dof.replace(unknown_dof.find("dof rz"), 6, "dof rw");
  EXPECT_NE(error_of([&] { parse_asf(unknown_dof, "d.asf"); }).find("unknown degree of freedom 'rw'"),
            std::string::npos);
  std::string no_end = kSkeleton;
  no_end.replace(no_end.find("  end\n  begin\n     id 2"), 6, "");
  EXPECT_NE(error_of([&] { parse_asf(no_end, "e.asf"); }).find("'begin' inside a bone"), std::string::npos);
}

TEST(AsfAmc, MalformedMotionIsRefusedWithFileAndLine) {
  const AsfSkeleton s = parse_asf(kSkeleton, "t.asf");
  EXPECT_EQ(error_of([&] { parse_amc("1\nroot 0 0 0 0 0 0\na 1 2\nb 0\nc 0 0\n", "m.amc", s, 120); }),
            "m.amc:3: bone 'a' has 2 values, the skeleton gives it 1");
  EXPECT_EQ(error_of([&] { parse_amc("1\nroot 0 0 0 0 0 0\na 0\nb 0\n", "m.amc", s, 120); }),
            "m.amc:1: frame 1 has no line for bone 'c'");
  EXPECT_EQ(error_of([&] { parse_amc("1\nroot 0 0 0 0 0 0\na 0\nb 0\nc 0 0\n3\n", "m.amc", s, 120); }),
            "m.amc:6: frame 3 follows frame 1 (frames must be consecutive)");
  EXPECT_EQ(error_of([&] { parse_amc("1\nroot 0 0 0 0 0 0\nzz 0\n", "m.amc", s, 120); }),
            "m.amc:3: bone 'zz' is not in the skeleton");
  EXPECT_EQ(error_of([&] { parse_amc("1\nroot 0 0 0 0 0 nan\n", "m.amc", s, 120); }),
            "m.amc:2: motion value is not finite");
  EXPECT_EQ(error_of([&] { parse_amc(":FULLY-SPECIFIED\n", "m.amc", s, 120); }), "m.amc: no motion frames");
  EXPECT_EQ(error_of([&] { parse_amc("root 0 0 0 0 0 0\n", "m.amc", s, 120); }),
            "m.amc:1: motion line before the first frame number");
}

}  // namespace
}  // namespace kata
