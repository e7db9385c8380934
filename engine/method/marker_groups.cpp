#include "engine/method/marker_groups.hpp"

#include <algorithm>
#include <stdexcept>

namespace kata {

namespace {

// CMU/HDM05 Vicon protocol, 41 markers: one group per rigid part. Hands are the wrist
// bar plus the finger marker; the torso keeps its front and back markers apart from
// the pelvis, whose four markers form the root.
GroupSet cmu41() {
  return {"cmu41",
          {{"head", {"LFHD", "RFHD", "LBHD", "RBHD"}},
           {"torso", {"C7", "T10", "CLAV", "STRN", "RBAC"}},
           {"pelvis", {"LFWT", "RFWT", "LBWT", "RBWT"}},
           {"left_upper_arm", {"LSHO", "LUPA"}},
           {"left_forearm", {"LELB", "LFRM"}},
           {"left_hand", {"LWRA", "LWRB", "LFIN"}},
           {"right_upper_arm", {"RSHO", "RUPA"}},
           {"right_forearm", {"RELB", "RFRM"}},
           {"right_hand", {"RWRA", "RWRB", "RFIN"}},
           {"left_thigh", {"LTHI", "LKNE"}},
           {"left_shank", {"LSHN", "LANK"}},
           {"left_foot", {"LHEE", "LTOE", "LMT5"}},
           {"right_thigh", {"RTHI", "RKNE"}},
           {"right_shank", {"RSHN", "RANK"}},
           {"right_foot", {"RHEE", "RTOE", "RMT5"}}}};
}

// CMU/HDM05 ASF bones as virtual markers (each is the bone's end point).
GroupSet asf() {
  return {"asf",
          {{"head", {"head", "upperneck"}},
           {"torso", {"thorax", "upperback", "lowerneck"}},
           {"pelvis", {"root", "lowerback", "lhipjoint", "rhipjoint"}},
           {"left_upper_arm", {"lclavicle", "lhumerus"}},
           {"left_forearm", {"lradius"}},
           {"left_hand", {"lwrist", "lhand", "lfingers", "lthumb"}},
           {"right_upper_arm", {"rclavicle", "rhumerus"}},
           {"right_forearm", {"rradius"}},
           {"right_hand", {"rwrist", "rhand", "rfingers", "rthumb"}},
           {"left_thigh", {"lfemur"}},
           {"left_shank", {"ltibia"}},
           {"left_foot", {"lfoot", "ltoes"}},
           {"right_thigh", {"rfemur"}},
           {"right_shank", {"rtibia"}},
           {"right_foot", {"rfoot", "rtoes"}}}};
}

// Bandai Namco Research Motion Dataset BVH joints.
GroupSet bvh_bandai() {
  return {"bvh-bandai",
          {{"head", {"Head", "Neck"}},
           {"torso", {"Chest", "Spine"}},
           {"pelvis", {"Hips", "joint_Root"}},
           {"left_upper_arm", {"Shoulder_L", "UpperArm_L"}},
           {"left_forearm", {"LowerArm_L"}},
           {"left_hand", {"Hand_L"}},
           {"right_upper_arm", {"Shoulder_R", "UpperArm_R"}},
           {"right_forearm", {"LowerArm_R"}},
           {"right_hand", {"Hand_R"}},
           {"left_thigh", {"UpperLeg_L"}},
           {"left_shank", {"LowerLeg_L"}},
           {"left_foot", {"Foot_L", "Toes_L"}},
           {"right_thigh", {"UpperLeg_R"}},
           {"right_shank", {"LowerLeg_R"}},
           {"right_foot", {"Foot_R", "Toes_R"}}}};
}

bool label_matches(const std::string& member, const std::string& label) {
  if (label == member) return true;
  const std::size_t colon = label.rfind(':');
  return colon != std::string::npos && label.compare(colon + 1, std::string::npos, member) == 0;
}

std::vector<std::size_t> indices_of(const MarkerGroup& group, const MarkerLayout& layout) {
  std::vector<std::size_t> out;
  for (const std::string& member : group.members) {
    for (std::size_t i = 0; i < layout.count(); ++i) {
      if (label_matches(member, layout.labels[i]) && std::find(out.begin(), out.end(), i) == out.end()) {
        out.push_back(i);
      }
    }
  }
  return out;
}

}  // namespace

std::vector<std::string> builtin_group_set_names() { return {"cmu41", "asf", "bvh-bandai"}; }

std::optional<GroupSet> builtin_group_set(const std::string& name) {
  if (name == "cmu41") return cmu41();
  if (name == "asf") return asf();
  if (name == "bvh-bandai") return bvh_bandai();
  return std::nullopt;
}

std::optional<GroupSet> guess_group_set(const MarkerLayout& layout) {
  for (const std::string& name : builtin_group_set_names()) {
    GroupSet set = *builtin_group_set(name);
    const bool fits = std::all_of(set.groups.begin(), set.groups.end(),
                                  [&](const MarkerGroup& g) { return !indices_of(g, layout).empty(); });
    if (fits) return set;
  }
  return std::nullopt;
}

int ResolvedGroups::index_of(const std::string& group) const {
  const auto it = std::find(names.begin(), names.end(), group);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

const std::vector<GroupSegment>& group_segment_tree() {
  static const std::vector<GroupSegment> tree = {
      {"pelvis", "torso"},           {"torso", "head"},
      {"torso", "left_upper_arm"},   {"left_upper_arm", "left_forearm"},   {"left_forearm", "left_hand"},
      {"torso", "right_upper_arm"},  {"right_upper_arm", "right_forearm"}, {"right_forearm", "right_hand"},
      {"pelvis", "left_thigh"},      {"left_thigh", "left_shank"},         {"left_shank", "left_foot"},
      {"pelvis", "right_thigh"},     {"right_thigh", "right_shank"},       {"right_shank", "right_foot"},
  };
  return tree;
}

ResolvedGroups resolve_guessed_groups(const MarkerLayout& layout, const std::string& what) {
  const auto set = guess_group_set(layout);
  if (!set) throw std::invalid_argument(what + ": no built-in marker grouping (cmu41, asf, bvh-bandai) fits its labels");
  return resolve_groups(*set, layout);
}

ResolvedGroups resolve_groups(const GroupSet& set, const MarkerLayout& layout) {
  ResolvedGroups out;
  std::string missing;
  for (const MarkerGroup& g : set.groups) {
    std::vector<std::size_t> idx = indices_of(g, layout);
    if (idx.empty()) {
      missing += (missing.empty() ? "" : ", ") + g.name;
      continue;
    }
    out.names.push_back(g.name);
    out.markers.push_back(std::move(idx));
  }
  if (!missing.empty()) {
    throw std::invalid_argument("marker groups of '" + set.name + "' with no member in the recording: " + missing);
  }
  return out;
}

}  // namespace kata
