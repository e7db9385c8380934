#pragma once
// Rigid body parts as groups of markers (method section 2.1): the analysis works on the
// mean of each group's valid markers, not on single markers. Built-in groupings cover
// the 41-marker CMU/HDM05 protocol (also worn by the synthetic actor), the CMU/HDM05
// ASF skeleton's bones, and the Bandai Namco BVH joints; a configuration file may give
// any other (tools/ reads it into a GroupSet).
#include <optional>
#include <string>
#include <vector>

#include "engine/core/recording.hpp"

namespace kata {

struct MarkerGroup {
  std::string name;                  // e.g. "right_hand"
  std::vector<std::string> members;  // marker labels, matched as described below
};

struct GroupSet {
  std::string name;  // e.g. "cmu41"
  std::vector<MarkerGroup> groups;
};

// Built-in sets by name: "cmu41", "asf", "bvh-bandai". nullopt for an unknown name.
std::optional<GroupSet> builtin_group_set(const std::string& name);
// The built-in set whose labels fit the recording best (every group resolves at least
// one member), or nullopt when none does.
std::optional<GroupSet> guess_group_set(const MarkerLayout& layout);
std::vector<std::string> builtin_group_set_names();

// A group resolved against one recording's layout: the marker indices of its members.
// A member label matches a marker label exactly, or the part after the last ':' of a
// prefixed label ("male:LFHD", "Bastian:LFHD" both match "LFHD").
struct ResolvedGroups {
  std::vector<std::string> names;
  std::vector<std::vector<std::size_t>> markers;  // per group, at least one index

  std::size_t size() const { return names.size(); }
  int index_of(const std::string& group) const;
};

// Throws std::invalid_argument naming the groups of which no member is in the layout.
ResolvedGroups resolve_groups(const GroupSet& set, const MarkerLayout& layout);

// The guessed built-in set resolved against the layout. Throws std::invalid_argument
// "<what>: no built-in marker grouping (cmu41, asf, bvh-bandai) fits its labels" when
// none fits, or as resolve_groups does.
ResolvedGroups resolve_guessed_groups(const MarkerLayout& layout, const std::string& what);

// One body segment between two group centres, named by the group names every built-in
// set uses ("pelvis" -> "torso", "left_thigh" -> "left_shank", ...).
struct GroupSegment {
  const char* parent;
  const char* child;
};

// The segment tree of the 15 standard groups, rooted at the pelvis, every parent before
// its children: pelvis->torso->head, torso->upper arm->forearm->hand and
// pelvis->thigh->shank->foot on each side (14 segments). A grouping with other names
// simply has none of them.
const std::vector<GroupSegment>& group_segment_tree();

}  // namespace kata
