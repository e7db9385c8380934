#pragma once
// Body parts found from the data, for a marker set that no built-in grouping knows
// (docs/method.md section 2.1, "Groups from the data"). Offline: training and `kata
// inspect --groups` call it on the takes at hand.
//
// How: markers that keep their distance are near each other on the body, so the
// spanning tree that joins every marker to its steadiest neighbour (the smallest
// standard deviation of their distance, in mm, over the takes) follows the body's
// chains. The marker highest in most frames ends the head's chain; in the pose at rest
// at the start of the first take (the method's motions start at rest) the two lowest
// markers on different legs end the feet's, and the two markers farthest along the
// tree from the trunk (pelvis to head) on different arms end the hands' (in a set too
// sparse for the tree, the two upper-body markers that move most against the head).
// Along each chain the parts follow from published body proportions (Winter,
// Biomechanics and Motor Control of Human Movement: knee 0.285, hand 0.108, upper arm
// 0.186 of standing height) and from which end a marker keeps its distance to better;
// left and right from the facing direction, which the toes give (they point ahead of
// the ankles) or, without them, the way the hands and feet reach (further forward than
// back).
#include <optional>
#include <string>
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/method/marker_groups.hpp"

namespace kata {

struct FoundGroups {
  GroupSet set;                       // name "found"; the standard part names, parts with no marker left out
  std::vector<std::string> unplaced;  // labels seen too rarely to place (in fewer than half of a take's frames)
};

// The parts of these takes' markers (one layout, the first take starting at rest);
// markers seen too rarely are listed in `unplaced`, not grouped. Throws
// std::invalid_argument naming what it cannot find (fewer than five markers seen often
// enough, two feet, two hands, a left and a right) or the takes that do not share a
// layout.
FoundGroups find_groups(const std::vector<const Recording*>& takes);

// The grouping of these takes (one marker layout), resolved against their layout:
// `given` when set (a plan's groups), else the built-in set that fits, else the parts
// found from the takes. Throws std::invalid_argument (prefixed with `what`) as
// resolve_groups and find_groups do, and when the takes are empty.
ResolvedGroups groups_of_takes(const std::vector<const Recording*>& takes, const std::optional<GroupSet>& given,
                               const std::string& what);

}  // namespace kata
