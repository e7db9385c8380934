// ASF/AMC on the real CMU and HDM05 files: the README's counts, and forward kinematics
// checked against the markers of the same take (CMU 135_02 exists as C3D and AMC).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "engine/io/asf_amc.hpp"
#include "engine/io/c3d.hpp"
#include "tests/support/mocap_data.hpp"

namespace kata {
namespace {

using test::RealData;

class AsfAmcRealData : public RealData {};

TEST_F(AsfAmcRealData, CountsAndRatesMatchTheReadme) {
  struct Case {
    const char* asf;
    const char* amc;
    std::size_t frames;
  };
  const std::vector<Case> cases = {
      {"asfamc/cmu124/124.asf", "asfamc/cmu124/124_01.amc", 643},
      {"asfamc/cmu135/135.asf", "asfamc/cmu135/135_02.amc", 5202},
      {"asfamc/cmu135/135.asf", "asfamc/cmu135/135_04.amc", 1316},
      {"asfamc/cmu135/135.asf", "asfamc/cmu135/135_06.amc", 3261},
      {"asfamc/cmu135/135.asf", "asfamc/cmu135/135_09.amc", 2150},
      {"asfamc/cmu135/135.asf", "asfamc/cmu135/135_11.amc", 2446},
      {"asfamc/hdm05_kickLFront/HDM_bd.asf", "asfamc/hdm05_kickLFront/HDM_bd_kickLFront1Reps_001_120.amc", 161},
      {"asfamc/hdm05_kickLFront/HDM_bd.asf", "asfamc/hdm05_kickLFront/HDM_bd_kickLFront1Reps_002_120.amc", 236},
      {"asfamc/hdm05_kickLFront/HDM_bd.asf", "asfamc/hdm05_kickLFront/HDM_bd_kickLFront1Reps_003_120.amc", 151},
      {"asfamc/hdm05_kickLFront/HDM_bd.asf", "asfamc/hdm05_kickLFront/HDM_bd_kickLFront1Reps_004_120.amc", 214},
      {"asfamc/hdm05_kickLFront/HDM_bd.asf", "asfamc/hdm05_kickLFront/HDM_bd_kickLFront1Reps_005_120.amc", 196},
      {"asfamc/hdm05_kickLFront/HDM_bd.asf", "asfamc/hdm05_kickLFront/HDM_bd_kickLFront1Reps_006_120.amc", 223},
      {"asfamc/hdm05_kickLFront/HDM_bk.asf", "asfamc/hdm05_kickLFront/HDM_bk_kickLFront1Reps_007_120.amc", 293},
      {"asfamc/hdm05_kickLFront/HDM_bk.asf", "asfamc/hdm05_kickLFront/HDM_bk_kickLFront1Reps_008_120.amc", 220},
      {"asfamc/hdm05_kickLFront/HDM_bk.asf", "asfamc/hdm05_kickLFront/HDM_bk_kickLFront1Reps_009_120.amc", 238},
      {"asfamc/hdm05_kickLFront/HDM_bk.asf", "asfamc/hdm05_kickLFront/HDM_bk_kickLFront1Reps_010_120.amc", 241},
      {"asfamc/hdm05_kickLFront/HDM_bk.asf", "asfamc/hdm05_kickLFront/HDM_bk_kickLFront1Reps_011_120.amc", 167},
      {"asfamc/hdm05_kickLFront/HDM_bk.asf", "asfamc/hdm05_kickLFront/HDM_bk_kickLFront1Reps_012_120.amc", 204},
      {"asfamc/hdm05_kickLFront/HDM_dg.asf", "asfamc/hdm05_kickLFront/HDM_dg_kickLFront1Reps_013_120.amc", 359},
      {"asfamc/hdm05_kickLFront/HDM_dg.asf", "asfamc/hdm05_kickLFront/HDM_dg_kickLFront1Reps_014_120.amc", 216},
      {"asfamc/hdm05_kickLFront/HDM_dg.asf", "asfamc/hdm05_kickLFront/HDM_dg_kickLFront1Reps_015_120.amc", 197},
      {"asfamc/hdm05_kickLFront/HDM_dg.asf", "asfamc/hdm05_kickLFront/HDM_dg_kickLFront1Reps_016_120.amc", 238},
      {"asfamc/hdm05_kickLFront/HDM_dg.asf", "asfamc/hdm05_kickLFront/HDM_dg_kickLFront1Reps_017_120.amc", 129},
      {"asfamc/hdm05_kickLFront/HDM_dg.asf", "asfamc/hdm05_kickLFront/HDM_dg_kickLFront1Reps_018_120.amc", 221},
      {"asfamc/hdm05_throwBasketball/HDM_bd.asf", "asfamc/hdm05_throwBasketball/HDM_bd_throwBasketball_001_120.amc",
       281},
      {"asfamc/hdm05_throwBasketball/HDM_bd.asf", "asfamc/hdm05_throwBasketball/HDM_bd_throwBasketball_002_120.amc",
       301},
      {"asfamc/hdm05_throwBasketball/HDM_bd.asf", "asfamc/hdm05_throwBasketball/HDM_bd_throwBasketball_003_120.amc",
       281},
      {"asfamc/hdm05_throwBasketball/HDM_bk.asf", "asfamc/hdm05_throwBasketball/HDM_bk_throwBasketball_004_120.amc",
       481},
      {"asfamc/hdm05_throwBasketball/HDM_bk.asf", "asfamc/hdm05_throwBasketball/HDM_bk_throwBasketball_005_120.amc",
       412},
      {"asfamc/hdm05_throwBasketball/HDM_bk.asf", "asfamc/hdm05_throwBasketball/HDM_bk_throwBasketball_006_120.amc",
       481},
      {"asfamc/hdm05_throwBasketball/HDM_dg.asf", "asfamc/hdm05_throwBasketball/HDM_dg_throwBasketball_007_120.amc",
       321},
      {"asfamc/hdm05_throwBasketball/HDM_dg.asf", "asfamc/hdm05_throwBasketball/HDM_dg_throwBasketball_008_120.amc",
       341},
      {"asfamc/hdm05_throwBasketball/HDM_dg.asf", "asfamc/hdm05_throwBasketball/HDM_dg_throwBasketball_009_120.amc",
       355},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.amc);
    const AsfSkeleton skeleton = read_asf(path(c.asf));
    // README: 30 bones (62 DOF incl. root): 6 root values + 56 bone rotations.
    ASSERT_EQ(skeleton.bones.size(), 31u);
    std::size_t dof = skeleton.root_order.size();
    std::size_t moving_bones = 0;
    for (const AsfBone& b : skeleton.bones) {
      dof += b.dof.size();
      moving_bones += b.dof.empty() ? 0 : 1;
    }
    EXPECT_EQ(dof, 62u);
    EXPECT_EQ(moving_bones + 1, 29u);  // README: 29 bones per frame (root included)
    EXPECT_DOUBLE_EQ(skeleton.length_unit, 0.45);
    const Recording motion = read_amc(path(c.amc), skeleton, kDefaultAmcRateHz);
    EXPECT_EQ(motion.frame_count(), c.frames);
    EXPECT_EQ(motion.marker_count(), 31u);
    EXPECT_DOUBLE_EQ(motion.rate_hz(), 120.0);
    EXPECT_EQ(motion.invalid_sample_count(), 0u);
  }
}

// ---- Forward kinematics against the markers of the same take ---------------------

struct GroupFit {
  std::string group;
  std::string nearest_joint;
  double median_mm = 0;
  double max_mm = 0;
};

struct TakeComparison {
  double yaw_deg = 0;  // rotation about Z taking the AMC world onto the C3D world
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();
  std::vector<GroupFit> groups;
};

std::vector<std::size_t> markers_ending_with(const Recording& c3d, const std::vector<std::string>& names) {
  std::vector<std::size_t> out;
  for (const std::string& n : names) {
    for (std::size_t i = 0; i < c3d.marker_count(); ++i) {
      const std::string& l = c3d.layout().labels[i];
      if (l.size() >= n.size() && l.compare(l.size() - n.size(), n.size(), n) == 0 &&
          (l.size() == n.size() || l[l.size() - n.size() - 1] == ':')) {
        out.push_back(i);
      }
    }
  }
  return out;
}

Eigen::Vector3d group_mean(const Recording& c3d, std::size_t frame, const std::vector<std::size_t>& markers) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t m : markers) sum += c3d.position(frame, m).cast<double>();
  return sum / static_cast<double>(markers.size());
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Finds the vertical-axis rotation and translation that carry the skeleton's root path
// onto the path of the pelvis markers (2-D Kabsch over every frame: the actor walks
// about during the kata, so the path fixes the angle), then, per marker group, the
// joint that tracks it best and how well.
TakeComparison compare_take(const Recording& c3d, const Recording& amc) {
  const auto pelvis = markers_ending_with(c3d, {"LFWT", "RFWT", "LBWT", "RBWT"});
  EXPECT_EQ(pelvis.size(), 4u);
  const std::size_t frames = std::min(c3d.frame_count(), amc.frame_count());
  Eigen::Vector3d mean_a = Eigen::Vector3d::Zero(), mean_b = Eigen::Vector3d::Zero();
  for (std::size_t f = 0; f < frames; ++f) {
    mean_a += amc.position(f, 0).cast<double>();
    mean_b += group_mean(c3d, f, pelvis);
  }
  mean_a /= static_cast<double>(frames);
  mean_b /= static_cast<double>(frames);
  double cross = 0, dot = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    const Eigen::Vector3d a = amc.position(f, 0).cast<double>() - mean_a;
    const Eigen::Vector3d b = group_mean(c3d, f, pelvis) - mean_b;
    cross += a.x() * b.y() - a.y() * b.x();
    dot += a.x() * b.x() + a.y() * b.y();
  }
  TakeComparison out;
  const double yaw = std::atan2(cross, dot);
  out.yaw_deg = yaw * 180.0 / std::numbers::pi;
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  out.translation_mm = mean_b - rz * mean_a;

  const std::vector<std::pair<std::string, std::vector<std::string>>> groups = {
      {"head", {"LFHD", "RFHD", "LBHD", "RBHD"}},
      {"left wrist", {"LWRA", "LWRB"}},
      {"right wrist", {"RWRA", "RWRB"}},
      {"left ankle", {"LANK"}},
      {"right ankle", {"RANK"}},
  };
  for (const auto& [name, labels] : groups) {
    const auto markers = markers_ending_with(c3d, labels);
    EXPECT_EQ(markers.size(), labels.size()) << name;
    GroupFit best;
    best.group = name;
    best.median_mm = 1e300;
    for (std::size_t j = 0; j < amc.marker_count(); ++j) {
      std::vector<double> distance(frames);
      for (std::size_t f = 0; f < frames; ++f) {
        const Eigen::Vector3d joint = rz * amc.position(f, j).cast<double>() + out.translation_mm;
        distance[f] = (joint - group_mean(c3d, f, markers)).norm();
      }
      const double m = median(distance);
      if (m < best.median_mm) {
        best.median_mm = m;
        best.max_mm = *std::max_element(distance.begin(), distance.end());
        best.nearest_joint = amc.layout().labels[j];
      }
    }
    out.groups.push_back(best);
  }
  return out;
}

bool within_skin_distance(const TakeComparison& c) {
  bool ok = true;
  for (const GroupFit& g : c.groups) {
    if (g.median_mm > 100.0 || g.max_mm > 200.0) {
      std::printf("  %-12s nearest joint %-10s median %5.1f mm, max %5.1f mm: outside the bounds\n", g.group.c_str(),
                  g.nearest_joint.c_str(), g.median_mm, g.max_mm);
      ok = false;
    }
  }
  return ok;
}

class SameTake : public RealData {
 protected:
  void SetUp() override {
    RealData::SetUp();
    c3d_ = read_c3d(path("c3d/cmu_135_02.c3d"));
    skeleton_ = read_asf(path("asfamc/cmu135/135.asf"));
  }
  Recording amc(const AsfKinematicsVariant& variant = {}) {
    return read_amc(path("asfamc/cmu135/135_02.amc"), skeleton_, kDefaultAmcRateHz, variant);
  }
  Recording c3d_;
  AsfSkeleton skeleton_;
};

TEST_F(SameTake, JointsTrackTheirMarkerGroupsOverAllFrames) {
  const Recording motion = amc();
  ASSERT_EQ(c3d_.frame_count(), 5202u);
  ASSERT_EQ(motion.frame_count(), 5202u);
  const TakeComparison c = compare_take(c3d_, motion);
  // The two files' worlds differ by a quarter turn about the vertical (docs/formats.md):
  // measured 90.0 degrees, a translation of a few centimetres at most.
  EXPECT_NEAR(c.yaw_deg, 90.0, 1.0);
  EXPECT_LT(c.translation_mm.norm(), 100.0);
  for (const GroupFit& g : c.groups) {
    SCOPED_TRACE(g.group + " ~ " + g.nearest_joint);
    EXPECT_LE(g.median_mm, 100.0);
    EXPECT_LE(g.max_mm, 200.0);
    RecordProperty(g.group + " median mm", std::to_string(g.median_mm));
    std::printf("  %-12s nearest joint %-10s median %5.1f mm, max %5.1f mm\n", g.group.c_str(), g.nearest_joint.c_str(),
                g.median_mm, g.max_mm);
  }
  std::printf("  yaw %.2f deg, translation (%.1f, %.1f, %.1f) mm\n", c.yaw_deg, c.translation_mm.x(),
              c.translation_mm.y(), c.translation_mm.z());
}

// The comparison has teeth: the same files through a wrong kinematics fail it.
TEST_F(SameTake, ReversedRotationOrderFailsTheComparison) {
  AsfKinematicsVariant wrong;
  wrong.reverse_rotation_order = true;
  EXPECT_FALSE(within_skin_distance(compare_take(c3d_, amc(wrong))));
}

TEST_F(SameTake, AxisRotationOnTheWrongSideFailsTheComparison) {
  AsfKinematicsVariant wrong;
  wrong.axis_on_wrong_side = true;
  EXPECT_FALSE(within_skin_distance(compare_take(c3d_, amc(wrong))));
}

}  // namespace
}  // namespace kata
