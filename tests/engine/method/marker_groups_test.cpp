// Marker groupings: the built-in sets of the systems people own, prefixes as their
// exports write them, sets with parts missing, and the refusal of a set without a
// head, both hands and both feet.
#include <algorithm>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/method/found_groups.hpp"
#include "engine/method/marker_groups.hpp"

namespace kata {
namespace {

MarkerLayout layout_of(std::vector<std::string> labels) {
  MarkerLayout layout;
  layout.labels = std::move(labels);
  return layout;
}

std::vector<std::string> members_of(const GroupSet& set, const std::string& prefix = "") {
  std::vector<std::string> out;
  for (const MarkerGroup& g : set.groups) {
    for (const std::string& m : g.members) out.push_back(prefix + m);
  }
  return out;
}

TEST(MarkerGroups, EveryBuiltInSetIsGuessedFromItsOwnLabelsAndResolvesAllFifteenParts) {
  for (const std::string& name : builtin_group_set_names()) {
    const GroupSet set = *builtin_group_set(name);
    const MarkerLayout layout = layout_of(members_of(set));
    const auto guessed = guess_group_set(layout);
    ASSERT_TRUE(guessed.has_value()) << name;
    EXPECT_EQ(guessed->name, name);
    const ResolvedGroups groups = resolve_groups(set, layout);
    EXPECT_EQ(groups.size(), set.groups.size()) << name;
    // No marker in two groups of one set.
    std::set<std::size_t> seen;
    for (const auto& g : groups.markers) {
      for (std::size_t m : g) EXPECT_TRUE(seen.insert(m).second) << name << ": marker " << layout.labels[m];
    }
  }
  EXPECT_EQ(builtin_group_set("trackers6")->groups.size(), 6u);
}

TEST(MarkerGroups, VendorPrefixesAreIgnoredWithAColonOrAnUnderscore) {
  const GroupSet baseline = *builtin_group_set("motive-baseline");
  for (const std::string prefix : {"Skeleton 002:", "Karlie_"}) {
    const MarkerLayout layout = layout_of(members_of(baseline, prefix));
    const auto guessed = guess_group_set(layout);
    ASSERT_TRUE(guessed.has_value()) << prefix;
    EXPECT_EQ(guessed->name, "motive-baseline");
    EXPECT_EQ(resolve_groups(*guessed, layout).size(), 15u);
  }
  // A label that merely ends in a member's name is no match.
  const MarkerLayout glued = layout_of({"XLFHD", "LFHD"});
  const ResolvedGroups head_only = [&] {
    GroupSet one{"one",
                 {{"head", {"LFHD"}},
                  {"left_hand", {"LFHD"}},
                  {"right_hand", {"LFHD"}},
                  {"left_foot", {"LFHD"}},
                  {"right_foot", {"LFHD"}}}};
    return resolve_groups(one, glued);
  }();
  EXPECT_EQ(head_only.markers[0], std::vector<std::size_t>{1});
}

TEST(MarkerGroups, PlugInGaitLabelsArePlugInGaitNotCmu) {
  // CMU's 41 markers and Plug-in Gait share most names; each layout picks its own set.
  const MarkerLayout pig = layout_of(members_of(*builtin_group_set("plug-in-gait")));
  EXPECT_EQ(guess_group_set(pig)->name, "plug-in-gait");
  const MarkerLayout cmu = layout_of(members_of(*builtin_group_set("cmu41")));
  EXPECT_EQ(guess_group_set(cmu)->name, "cmu41");
}

TEST(MarkerGroups, ASetWithPartsMissingResolvesThePartsPresent) {
  // Eight HDM05 skeleton markers.
  const MarkerLayout eight = layout_of({"root", "head", "lhand", "rhand", "lfoot", "rfoot", "lowerback", "thorax"});
  const auto set = guess_group_set(eight);
  ASSERT_TRUE(set.has_value());
  EXPECT_EQ(set->name, "asf");
  const ResolvedGroups groups = resolve_groups(*set, eight);
  EXPECT_EQ(groups.names, (std::vector<std::string>{"head", "torso", "pelvis", "left_hand", "right_hand", "left_foot",
                                                    "right_foot"}));
  EXPECT_EQ(groups.markers[static_cast<std::size_t>(groups.index_of("pelvis"))], (std::vector<std::size_t>{0, 6}));
  EXPECT_EQ(groups.names[static_cast<std::size_t>(root_group(groups))], "pelvis");

  const MarkerLayout five = layout_of({"head", "lhand", "rhand", "lfoot", "rfoot"});
  const ResolvedGroups ends = resolve_guessed_groups(five, "five");
  EXPECT_EQ(ends.size(), 5u);
  EXPECT_EQ(ends.names[static_cast<std::size_t>(root_group(ends))], "head");
}

TEST(MarkerGroups, ASetWithoutAHandOrAFootIsRefusedNamingWhatIsMissing) {
  const MarkerLayout no_feet = layout_of({"head", "lhand", "rhand", "root"});
  EXPECT_FALSE(guess_group_set(no_feet).has_value());
  try {
    resolve_guessed_groups(no_feet, "user take.trc");
    FAIL() << "no refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("user take.trc: no built-in marker grouping"), std::string::npos) << e.what();
  }
  try {
    resolve_groups(*builtin_group_set("asf"), no_feet);
    FAIL() << "no refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no marker for left_foot, right_foot"), std::string::npos) << e.what();
  }
}

TEST(MarkerGroups, TheSegmentTreeContractsToThePartsPresent) {
  std::vector<std::string> all;
  for (const GroupSegment& s : group_segment_tree()) {
    if (all.empty()) all.push_back(s.parent);
    all.push_back(s.child);
  }
  EXPECT_EQ(present_segment_tree(all).size(), group_segment_tree().size());

  const auto names = [](const std::vector<GroupSegment>& tree) {
    std::vector<std::string> out;
    for (const GroupSegment& s : tree) out.push_back(std::string(s.parent) + ">" + s.child);
    return out;
  };
  EXPECT_EQ(names(present_segment_tree({"head", "pelvis", "left_hand", "right_hand", "left_foot", "right_foot"})),
            (std::vector<std::string>{"pelvis>head", "pelvis>left_hand", "pelvis>right_hand", "pelvis>left_foot",
                                      "pelvis>right_foot"}));
  EXPECT_EQ(names(present_segment_tree({"head", "left_hand", "right_hand", "left_foot", "right_foot"})),
            (std::vector<std::string>{"head>left_hand", "head>right_hand", "head>left_foot", "head>right_foot"}));
  EXPECT_EQ(names(present_segment_tree({"torso", "head", "left_forearm", "left_hand", "left_shank", "left_foot"})),
            (std::vector<std::string>{"torso>head", "torso>left_forearm", "left_forearm>left_hand", "torso>left_shank",
                                      "left_shank>left_foot"}));
}

// Finding the parts from the data needs a body to find: too few markers, or markers at
// one height, are refused saying so; a rarely seen marker is named as unplaced.
TEST(FoundGroups, TooLittleToFindABodyIsRefusedSayingWhat) {
  const auto recording = [](std::vector<std::string> labels, const std::vector<Vec3f>& at, bool last_seen = true) {
    MarkerLayout layout;
    layout.labels = std::move(labels);
    Recording r(layout, 30.0);
    for (int f = 0; f < 30; ++f) {
      std::vector<Vec3f> p = at;
      for (auto& v : p) v.x() += static_cast<float>(f);
      std::vector<bool> valid(p.size(), true);
      valid.back() = last_seen && f >= 0;
      r.append_frame(p, valid);
    }
    return r;
  };
  const auto message = [](const Recording& r) {
    try {
      find_groups({&r});
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no refusal");
  };
  const Recording four = recording({"a", "b", "c", "d"}, {{0, 0, 1700}, {0, 200, 900}, {0, -200, 900}, {0, 100, 0}});
  EXPECT_NE(message(four).find("4 markers seen often enough, at least 5 needed"), std::string::npos) << message(four);
  const Recording flat =
      recording({"a", "b", "c", "d", "e"}, {{0, 0, 0}, {0, 200, 0}, {0, -200, 0}, {0, 100, 0}, {0, -100, 0}});
  EXPECT_NE(message(flat).find("one height"), std::string::npos) << message(flat);
  const Recording unseen = recording({"a", "b", "c", "d", "e"},
                                     {{0, 0, 1700}, {0, 200, 900}, {0, -200, 900}, {0, 100, 0}, {0, -100, 0}}, false);
  EXPECT_NE(message(unseen).find("4 markers seen often enough"), std::string::npos) << message(unseen);
  EXPECT_THROW(find_groups({}), std::invalid_argument);
}

}  // namespace
}  // namespace kata
