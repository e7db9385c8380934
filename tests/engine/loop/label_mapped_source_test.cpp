// LabelMappedSource: a device's markers presented in the tables' order, by label.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "engine/loop/label_mapped_source.hpp"
#include "hal/sim/simulated_clock.hpp"
#include "hal/sim/simulated_source.hpp"

namespace kata {
namespace {

TEST(LabelMappedSource, PresentsTheWantedMarkersInTheWantedOrder) {
  SimulatedClock clock;
  MarkerLayout device;
  for (int m = 0; m < 30; ++m) device.labels.push_back("R" + std::to_string(m));
  SimulatedSource inner(
      device, 30.0,
      [](std::uint64_t index, Frame& out) {
        out.marker_count = 30;
        for (std::size_t m = 0; m < 30; ++m)
          out.set_marker(m, Vec3f(static_cast<float>(m), static_cast<float>(index), 0));
        if (index == 1) out.valid[7] = false;  // occluded on the device
        return index < 3;
      },
      clock);
  LabelMappedSource mapped(inner, {"R7", "R0", "R29"}, "reactor");
  EXPECT_FALSE(mapped.identity());
  EXPECT_EQ(mapped.layout().labels, (std::vector<std::string>{"R7", "R0", "R29"}));
  Frame f;
  ASSERT_EQ(mapped.next_frame(f, 100'000'000), SourceStatus::kFrame);
  EXPECT_EQ(f.marker_count, 3u);
  EXPECT_FLOAT_EQ(f.position_mm[0].x(), 7.0f);
  EXPECT_FLOAT_EQ(f.position_mm[1].x(), 0.0f);
  EXPECT_FLOAT_EQ(f.position_mm[2].x(), 29.0f);
  EXPECT_TRUE(f.valid[0] && f.valid[1] && f.valid[2]);
  ASSERT_EQ(mapped.next_frame(f, 100'000'000), SourceStatus::kFrame);
  EXPECT_FALSE(f.valid[0]);
  EXPECT_EQ(f.sequence, 1u);
  EXPECT_EQ(f.capture_time_ns, clock.now_ns());
  ASSERT_EQ(mapped.next_frame(f, 100'000'000), SourceStatus::kFrame);
  EXPECT_EQ(mapped.next_frame(f, 100'000'000), SourceStatus::kEnd);
  EXPECT_EQ(mapped.counters().frames, 3u);
}

TEST(LabelMappedSource, AMissingLabelNamesItAndTheSource) {
  SimulatedClock clock;
  SimulatedSource inner(
      MarkerLayout{{"A", "B"}}, 30.0, [](std::uint64_t, Frame&) { return false; }, clock);
  try {
    LabelMappedSource mapped(inner, {"B", "LFHD"}, "reactor 1209:0001");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("reactor 1209:0001"), std::string::npos) << what;
    EXPECT_NE(what.find("'LFHD'"), std::string::npos) << what;
    EXPECT_NE(what.find("A, B"), std::string::npos) << what;
  }
  EXPECT_THROW(LabelMappedSource(inner, {}, "x"), std::invalid_argument);
  EXPECT_TRUE(LabelMappedSource(inner, {"A", "B"}, "x").identity());
}

TEST(LabelMappedSource, SubjectAndAssetPrefixesAreIgnoredWhenTheRestIsUnique) {
  SimulatedClock clock;
  SimulatedSource inner(
      MarkerLayout{{"Bastian:LFHD", "Bastian:RFHD", "RaceQuad:Marker1"}}, 30.0,
      [](std::uint64_t index, Frame& out) {
        out.marker_count = 3;
        for (std::size_t m = 0; m < 3; ++m) out.set_marker(m, Vec3f(static_cast<float>(m), 0, 0));
        return index < 1;
      },
      clock);
  // Tables trained on another subject ("male:"), or on unprefixed labels.
  LabelMappedSource mapped(inner, {"male:RFHD", "LFHD", "Marker1"}, "natnet");
  Frame f;
  ASSERT_EQ(mapped.next_frame(f, 100'000'000), SourceStatus::kFrame);
  EXPECT_FLOAT_EQ(f.position_mm[0].x(), 1.0f);
  EXPECT_FLOAT_EQ(f.position_mm[1].x(), 0.0f);
  EXPECT_FLOAT_EQ(f.position_mm[2].x(), 2.0f);
  // Two tables' markers that would read the same source marker are refused.
  EXPECT_THROW(LabelMappedSource(inner, {"male:LFHD", "female:LFHD"}, "natnet"), std::invalid_argument);
}

TEST(MarkerLayout, FindMatchesExactlyThenByTheNameAfterThePrefixWhenUnique) {
  const MarkerLayout two_subjects{{"Bastian:LFHD", "Anna:LFHD", "Bastian:RFHD", "C7"}};
  EXPECT_EQ(two_subjects.find("Anna:LFHD"), 1);  // exact first
  EXPECT_EQ(two_subjects.find("male:RFHD"), 2);
  EXPECT_EQ(two_subjects.find("RFHD"), 2);
  EXPECT_EQ(two_subjects.find("x:C7"), 3);
  EXPECT_EQ(two_subjects.find("LFHD"), -1);  // two subjects' LFHD: ambiguous, not guessed
  EXPECT_EQ(two_subjects.find("male:LFHD"), -1);
  EXPECT_EQ(two_subjects.find("T10"), -1);
  EXPECT_EQ(without_prefix("a:b:LFHD"), "LFHD");
  EXPECT_EQ(without_prefix("LFHD"), "LFHD");
}

}  // namespace
}  // namespace kata
