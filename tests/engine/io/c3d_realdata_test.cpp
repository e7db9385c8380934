// The C3D reader on the real recordings of ../shared/data/mocap/c3d: the facts of its
// README (markers, rate, frames, labels, no gaps), values checked against an
// independent decoding of the bytes, and body geometry a correct reading must show.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/io/c3d.hpp"
#include "engine/io/c3d_writer.hpp"
#include "tests/support/mocap_data.hpp"

namespace {

using kata::Recording;
using kata::Vec3f;

// The CMU/HDM05 Vicon marker protocol, in the order both files store it.
const std::vector<std::string> kProtocolMarkers = {
    "LFHD", "RFHD", "LBHD", "RBHD", "C7",   "T10",  "CLAV", "STRN", "RBAC", "LSHO", "LUPA", "LELB", "LFRM", "LWRA",
    "LWRB", "LFIN", "RSHO", "RUPA", "RELB", "RFRM", "RWRA", "RWRB", "RFIN", "LFWT", "RFWT", "LBWT", "RBWT", "LTHI",
    "LKNE", "LSHN", "LANK", "LHEE", "LTOE", "LMT5", "RTHI", "RKNE", "RSHN", "RANK", "RHEE", "RTOE", "RMT5"};

std::vector<std::string> prefixed(const std::string& prefix) {
  std::vector<std::string> labels;
  for (const std::string& marker : kProtocolMarkers) labels.push_back(prefix + marker);
  return labels;
}

// The average height of the four head markers in frame f.
double head_height(const Recording& recording, const std::string& prefix, std::size_t f) {
  double sum = 0.0;
  for (const char* marker : {"LFHD", "RFHD", "LBHD", "RBHD"}) {
    sum += recording.position(f, static_cast<std::size_t>(recording.layout().index_of(prefix + marker))).z();
  }
  return sum / 4.0;
}

struct Spread {
  double mean = 0.0;
  double min = 1e30;
  double max = -1e30;
  double sd = 0.0;
};

// Statistics over all frames of the distance between two markers (a rigid pair on the
// head stays the same distance apart only if the coordinates are read right).
Spread distance(const Recording& recording, const std::string& a, const std::string& b) {
  const auto ia = static_cast<std::size_t>(recording.layout().index_of(a));
  const auto ib = static_cast<std::size_t>(recording.layout().index_of(b));
  Spread s;
  double sum_squares = 0.0;
  for (std::size_t f = 0; f < recording.frame_count(); ++f) {
    const double d = (recording.position(f, ia) - recording.position(f, ib)).norm();
    s.mean += d;
    sum_squares += d * d;
    s.min = std::min(s.min, d);
    s.max = std::max(s.max, d);
  }
  const auto n = static_cast<double>(recording.frame_count());
  s.mean /= n;
  s.sd = std::sqrt(std::max(0.0, sum_squares / n - s.mean * s.mean));
  return s;
}

class C3dRealData : public kata::test::RealData {};

TEST_F(C3dRealData, Cmu135_02HasTheReadmeLayout) {
  const Recording recording = kata::read_c3d(path("c3d/cmu_135_02.c3d"));
  EXPECT_EQ(recording.marker_count(), 41u);
  EXPECT_DOUBLE_EQ(recording.rate_hz(), 120.0);
  EXPECT_EQ(recording.frame_count(), 5202u);
  EXPECT_NEAR(recording.duration_s(), 43.35, 0.01);
  // The file stores the subject prefix in every label (SUBJECTS:LABEL_PREFIXES "male:").
  EXPECT_EQ(recording.layout().labels, prefixed("male:"));
  EXPECT_EQ(recording.invalid_sample_count(), 0u);
  EXPECT_EQ(recording.source.format, "c3d");
  EXPECT_EQ(recording.source.units, "mm");
  EXPECT_EQ(recording.source.up_axis, kata::UpAxis::Z);
  EXPECT_EQ(recording.source.notes, "Intel processor, float storage");
}

TEST_F(C3dRealData, Cmu135_02FirstSampleMatchesAnIndependentDecoding) {
  // Bytes 4608..4619 of the file as little-endian IEEE floats (decoded with Python's
  // struct module): LFHD in the first frame.
  const Recording recording = kata::read_c3d(path("c3d/cmu_135_02.c3d"));
  const Vec3f lfhd = recording.position(0, 0);
  EXPECT_FLOAT_EQ(lfhd.x(), -1195.17724609375f);
  EXPECT_FLOAT_EQ(lfhd.y(), -285.3194580078125f);
  EXPECT_FLOAT_EQ(lfhd.z(), 1745.9412841796875f);
}

TEST_F(C3dRealData, Cmu135_02BodyGeometryIsPlausibleInZUpMillimetres) {
  const Recording recording = kata::read_c3d(path("c3d/cmu_135_02.c3d"));
  const std::string p = "male:";
  double head_sum = 0.0;
  double lowest_head = 1e30;
  double lowest_head_over_ankles = 1e30;
  const auto left_ankle = static_cast<std::size_t>(recording.layout().index_of(p + "LANK"));
  const auto right_ankle = static_cast<std::size_t>(recording.layout().index_of(p + "RANK"));
  for (std::size_t f = 0; f < recording.frame_count(); ++f) {
    const double head = head_height(recording, p, f);
    head_sum += head;
    lowest_head = std::min(lowest_head, head);
    const double ankles = std::max(recording.position(f, left_ankle).z(), recording.position(f, right_ankle).z());
    lowest_head_over_ankles = std::min(lowest_head_over_ankles, head - ankles);
  }
  // Measured: head 1535 mm on average, never below 1189 mm (deep karate stances), always
  // at least 725 mm above the higher ankle (a kick raises one).
  EXPECT_NEAR(head_sum / static_cast<double>(recording.frame_count()), 1535.0, 60.0);
  EXPECT_GT(lowest_head, 1000.0);
  EXPECT_GT(lowest_head_over_ankles, 500.0);
  // The head markers are on a rigid band: 151 mm apart, within a few millimetres.
  const Spread head_width = distance(recording, p + "LFHD", p + "RFHD");
  EXPECT_NEAR(head_width.mean, 151.0, 5.0);
  EXPECT_LT(head_width.sd, 2.0);
  EXPECT_LT(head_width.max - head_width.min, 15.0);
}

TEST_F(C3dRealData, HdmBd05HasTheReadmeLayout) {
  const Recording recording = kata::read_c3d(path("c3d/HDM_bd_05-01_01_120.c3d"));
  EXPECT_EQ(recording.marker_count(), 44u);
  EXPECT_DOUBLE_EQ(recording.rate_hz(), 120.0);
  EXPECT_EQ(recording.frame_count(), 5920u);
  // The three unlabelled markers come first in the file, then the 41 protocol markers
  // in the same order as CMU's.
  std::vector<std::string> expected = {"*0", "*1", "*2"};
  for (const std::string& label : prefixed("Bastian:")) expected.push_back(label);
  EXPECT_EQ(recording.layout().labels, expected);
  EXPECT_EQ(recording.invalid_sample_count(), 0u);
  EXPECT_EQ(recording.source.units, "mm");
}

TEST_F(C3dRealData, HdmBd05UnlabelledMarkersDuplicateProtocolMarkers) {
  // A fact of the file, measured: *0, *1 and *2 are copies of LFWT, CLAV and LFHD in
  // every frame, so they add no information.
  const Recording recording = kata::read_c3d(path("c3d/HDM_bd_05-01_01_120.c3d"));
  const std::pair<const char*, const char*> copies[] = {
      {"*0", "Bastian:LFWT"}, {"*1", "Bastian:CLAV"}, {"*2", "Bastian:LFHD"}};
  for (const auto& [copy, original] : copies) {
    const auto c = static_cast<std::size_t>(recording.layout().index_of(copy));
    const auto o = static_cast<std::size_t>(recording.layout().index_of(original));
    std::size_t equal = 0;
    for (std::size_t f = 0; f < recording.frame_count(); ++f)
      equal += recording.position(f, c) == recording.position(f, o);
    EXPECT_EQ(equal, recording.frame_count()) << copy;
  }
  // First frame of *0, decoded independently from bytes 4608..4619.
  EXPECT_EQ(recording.position(0, 0), Vec3f(-9.418024063110352f, -98.76367950439453f, 1014.8234252929688f));
}

TEST_F(C3dRealData, HdmBd05BodyGeometryIsPlausibleInZUpMillimetres) {
  const Recording recording = kata::read_c3d(path("c3d/HDM_bd_05-01_01_120.c3d"));
  double head_sum = 0.0;
  for (std::size_t f = 0; f < recording.frame_count(); ++f) head_sum += head_height(recording, "Bastian:", f);
  // Measured: 1690 mm (this take is mostly standing).
  EXPECT_NEAR(head_sum / static_cast<double>(recording.frame_count()), 1690.0, 60.0);
  const Spread head_width = distance(recording, "Bastian:LFHD", "Bastian:RFHD");
  EXPECT_NEAR(head_width.mean, 124.4, 5.0);
  EXPECT_LT(head_width.sd, 2.0);
}

// The real take re-written by the fixture writer in the other processor types and in
// integer storage reads back as the same recording.
TEST_F(C3dRealData, Cmu135_02SurvivesRewritingInEveryStorageVariant) {
  const Recording original = kata::read_c3d(path("c3d/cmu_135_02.c3d"));
  const kata::C3dContent content = kata::c3d_content(original);
  using kata::C3dProcessor;
  using kata::C3dStorage;
  for (const C3dProcessor processor : {C3dProcessor::kDec, C3dProcessor::kMips}) {
    for (const C3dStorage storage : {C3dStorage::kFloat, C3dStorage::kInt16}) {
      const kata::C3dFile file = kata::write_c3d(content, {.processor = processor, .storage = storage});
      const Recording copy = kata::parse_c3d(file.bytes, "rewritten.c3d");
      ASSERT_EQ(copy.layout().labels, original.layout().labels);
      ASSERT_EQ(copy.frame_count(), original.frame_count());
      // int16 steps of max|coordinate| / 32000 (2389 mm / 32000 = 0.075 mm).
      const float tolerance = storage == C3dStorage::kFloat ? 0.0f : std::fabs(file.scale) / 2.0f + 1e-3f;
      float worst = 0.0f;
      for (std::size_t f = 0; f < original.frame_count(); ++f) {
        for (std::size_t m = 0; m < original.marker_count(); ++m) {
          worst = std::max(worst, (copy.position(f, m) - original.position(f, m)).cwiseAbs().maxCoeff());
        }
      }
      EXPECT_LE(worst, tolerance) << static_cast<int>(processor)
                                  << (storage == C3dStorage::kFloat ? " float" : " int16");
    }
  }
}

}  // namespace
