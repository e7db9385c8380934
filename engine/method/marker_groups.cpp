#include "engine/method/marker_groups.hpp"

#include <algorithm>
#include <stdexcept>
#include <string_view>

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

// Vicon Plug-in Gait, full body (39 markers; SACR may stand for the two PSIS markers).
// Parts as in cmu41, whose protocol it shares: the elbow marker with the forearm, the
// wrist bar with the hand.
GroupSet plug_in_gait() {
  return {"plug-in-gait",
          {{"head", {"LFHD", "RFHD", "LBHD", "RBHD"}},
           {"torso", {"C7", "T10", "CLAV", "STRN", "RBAK"}},
           {"pelvis", {"LASI", "RASI", "LPSI", "RPSI", "SACR"}},
           {"left_upper_arm", {"LSHO", "LUPA"}},
           {"left_forearm", {"LELB", "LFRM"}},
           {"left_hand", {"LWRA", "LWRB", "LFIN"}},
           {"right_upper_arm", {"RSHO", "RUPA"}},
           {"right_forearm", {"RELB", "RFRM"}},
           {"right_hand", {"RWRA", "RWRB", "RFIN"}},
           {"left_thigh", {"LTHI", "LKNE"}},
           {"left_shank", {"LTIB", "LANK"}},
           {"left_foot", {"LHEE", "LTOE"}},
           {"right_thigh", {"RTHI", "RKNE"}},
           {"right_shank", {"RTIB", "RANK"}},
           {"right_foot", {"RHEE", "RTOE"}}}};
}

// OptiTrack Motive's Baseline full-body sets (37; 41 adds the heel and toe tip). Motive
// 2.x streams name the thigh marker LThigh, its current documentation LThighFront.
GroupSet motive_baseline() {
  return {"motive-baseline",
          {{"head", {"HeadTop", "HeadFront", "HeadSide"}},
           {"torso", {"BackTop", "Chest", "BackLeft", "BackRight"}},
           {"pelvis", {"WaistLFront", "WaistRFront", "WaistLBack", "WaistRBack"}},
           {"left_upper_arm", {"LShoulderBack", "LShoulderTop", "LUArmHigh"}},
           {"left_forearm", {"LElbowOut"}},
           {"left_hand", {"LWristOut", "LWristIn", "LHandOut"}},
           {"right_upper_arm", {"RShoulderBack", "RShoulderTop", "RUArmHigh"}},
           {"right_forearm", {"RElbowOut"}},
           {"right_hand", {"RWristOut", "RWristIn", "RHandOut"}},
           {"left_thigh", {"LThigh", "LThighFront", "LKneeOut"}},
           {"left_shank", {"LShin", "LAnkleOut"}},
           {"left_foot", {"LToeOut", "LToeIn", "LHeel", "LToeTip"}},
           {"right_thigh", {"RThigh", "RThighFront", "RKneeOut"}},
           {"right_shank", {"RShin", "RAnkleOut"}},
           {"right_foot", {"RToeOut", "RToeIn", "RHeel", "RToeTip"}}}};
}

// OptiTrack Motive's Conventional full-body set (39, anatomical landmark names).
GroupSet motive_conventional() {
  return {"motive-conventional",
          {{"head", {"LAH", "RAH", "LPH", "RPH"}},
           {"torso", {"SJN", "SXS", "CV7", "TV2", "TV7"}},
           {"pelvis", {"LIAS", "RIAS", "LIPS", "RIPS"}},
           {"left_upper_arm", {"LCAJ", "LUA"}},
           {"left_forearm", {"LHLE"}},
           {"left_hand", {"LHM2", "LUSP", "LRSP"}},
           {"right_upper_arm", {"RCAJ", "RUA"}},
           {"right_forearm", {"RHLE"}},
           {"right_hand", {"RHM2", "RUSP", "RRSP"}},
           {"left_thigh", {"LFLE", "LTH"}},
           {"left_shank", {"LSK", "LTTC", "LFAL"}},
           {"left_foot", {"LFM2", "LFCC"}},
           {"right_thigh", {"RFLE", "RTH"}},
           {"right_shank", {"RSK", "RTTC", "RFAL"}},
           {"right_foot", {"RFM2", "RFCC"}}}};
}

// Six trackers (a VR rig: headset, two hand controllers or trackers, waist and feet),
// by the role names VR runtimes give them.
GroupSet trackers6() {
  return {"trackers6",
          {{"head", {"head", "Head", "HMD", "hmd"}},
           {"pelvis", {"waist", "Waist", "hips", "Hips"}},
           {"left_hand", {"left_hand", "LeftHand", "left_controller", "LeftController"}},
           {"right_hand", {"right_hand", "RightHand", "right_controller", "RightController"}},
           {"left_foot", {"left_foot", "LeftFoot"}},
           {"right_foot", {"right_foot", "RightFoot"}}}};
}

// A label matches a member exactly, or after a prefix that ends in ':' ("Karlie:LFHD",
// Motive's and Vicon's exports) or in '_' ("Karlie_WaistLFront", Motive's 2.x streams).
bool label_matches(const std::string& member, const std::string& label) {
  if (without_prefix(label) == member) return true;  // the label itself, or after its ':' prefix
  if (label.find(':') != std::string::npos || label.size() <= member.size() ||
      label.compare(label.size() - member.size(), member.size(), member) != 0) {
    return false;
  }
  return label[label.size() - member.size() - 1] == '_';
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

// The set's groups that have a member in the layout (the others left out).
ResolvedGroups resolve_present(const GroupSet& set, const MarkerLayout& layout) {
  ResolvedGroups out;
  out.set = set.name;
  for (const MarkerGroup& g : set.groups) {
    std::vector<std::size_t> idx = indices_of(g, layout);
    if (idx.empty()) continue;
    out.names.push_back(g.name);
    out.markers.push_back(std::move(idx));
  }
  return out;
}

// The required groups (required_groups) that `groups` lacks, ", "-separated.
std::string missing_required(const ResolvedGroups& groups, std::size_t* count = nullptr) {
  std::string missing;
  std::size_t n = 0;
  for (const std::string& required : required_groups()) {
    if (groups.index_of(required) >= 0) continue;
    missing += (missing.empty() ? "" : ", ") + required;
    ++n;
  }
  if (count != nullptr) *count = n;
  return missing;
}

// Where a body's coordinates start when its pelvis is missing: the trunk's parts in
// order of steadiness (root_group, present_segment_tree).
constexpr const char* kRootOrder[] = {"pelvis", "torso", "head"};

}  // namespace

const std::vector<std::string>& required_groups() {
  static const std::vector<std::string> required = {"head", "left_hand", "right_hand", "left_foot", "right_foot"};
  return required;
}

std::vector<std::string> builtin_group_set_names() {
  return {"cmu41", "asf", "bvh-bandai", "plug-in-gait", "motive-baseline", "motive-conventional", "trackers6"};
}

std::string builtin_group_set_list() {
  std::string out;
  for (const std::string& name : builtin_group_set_names()) out += (out.empty() ? "" : ", ") + name;
  return out;
}

std::optional<GroupSet> builtin_group_set(const std::string& name) {
  if (name == "cmu41") return cmu41();
  if (name == "asf") return asf();
  if (name == "bvh-bandai") return bvh_bandai();
  if (name == "plug-in-gait") return plug_in_gait();
  if (name == "motive-baseline") return motive_baseline();
  if (name == "motive-conventional") return motive_conventional();
  if (name == "trackers6") return trackers6();
  return std::nullopt;
}

std::optional<GroupSet> guess_group_set(const MarkerLayout& layout) {
  std::optional<GroupSet> best;
  std::size_t best_resolved = 0;
  for (const std::string& name : builtin_group_set_names()) {
    GroupSet set = *builtin_group_set(name);
    const ResolvedGroups present = resolve_present(set, layout);
    if (!missing_required(present).empty()) continue;
    if (present.size() > best_resolved) {
      best_resolved = present.size();
      best = std::move(set);
    }
  }
  return best;
}

int ResolvedGroups::index_of(const std::string& group) const {
  const auto it = std::find(names.begin(), names.end(), group);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

const std::vector<GroupSegment>& group_segment_tree() {
  static const std::vector<GroupSegment> tree = {
      {"pelvis", "torso"},
      {"torso", "head"},
      {"torso", "left_upper_arm"},
      {"left_upper_arm", "left_forearm"},
      {"left_forearm", "left_hand"},
      {"torso", "right_upper_arm"},
      {"right_upper_arm", "right_forearm"},
      {"right_forearm", "right_hand"},
      {"pelvis", "left_thigh"},
      {"left_thigh", "left_shank"},
      {"left_shank", "left_foot"},
      {"pelvis", "right_thigh"},
      {"right_thigh", "right_shank"},
      {"right_shank", "right_foot"},
  };
  return tree;
}

std::vector<GroupSegment> present_segment_tree(const std::vector<std::string>& present) {
  const auto has = [&](const char* group) { return std::find(present.begin(), present.end(), group) != present.end(); };
  const auto parent_of = [](const char* group) -> const char* {
    for (const GroupSegment& s : group_segment_tree()) {
      if (std::string_view(s.child) == group) return s.parent;
    }
    return nullptr;
  };
  const char* root = nullptr;
  for (const char* candidate : kRootOrder) {
    if (has(candidate)) {
      root = candidate;
      break;
    }
  }
  std::vector<GroupSegment> out;
  if (root == nullptr) return out;
  for (const GroupSegment& s : group_segment_tree()) {
    if (!has(s.child) || std::string_view(s.child) == root) continue;
    const char* parent = s.parent;
    while (parent != nullptr && !has(parent)) parent = parent_of(parent);
    out.push_back({parent != nullptr ? parent : root, s.child});
  }
  return out;
}

std::vector<std::string> standard_group_names() {
  std::vector<std::string> out = {group_segment_tree().front().parent};
  for (const GroupSegment& s : group_segment_tree()) out.emplace_back(s.child);
  return out;
}

int root_group(const ResolvedGroups& groups) {
  for (const char* candidate : kRootOrder) {
    if (const int g = groups.index_of(candidate); g >= 0) return g;
  }
  return -1;
}

std::string why_no_builtin_fits(const MarkerLayout& layout) {
  // Name what the closest set misses: the one that finds the most of the required parts.
  std::string closest, missing;
  std::size_t most = 0;
  for (const std::string& name : builtin_group_set_names()) {
    std::size_t lacking = 0;
    const std::string lacks = missing_required(resolve_present(*builtin_group_set(name), layout), &lacking);
    const std::size_t found = required_groups().size() - lacking;
    if (found > most) {
      most = found;
      closest = name;
      missing = lacks;
    }
  }
  return "no built-in marker grouping (" + builtin_group_set_list() +
         ") fits its labels (each needs a head, both hands and both feet" +
         (closest.empty() ? std::string(")") : "; the closest, " + closest + ", finds no marker for " + missing + ")");
}

ResolvedGroups resolve_guessed_groups(const MarkerLayout& layout, const std::string& what) {
  const auto set = guess_group_set(layout);
  if (!set) throw std::invalid_argument(what + ": " + why_no_builtin_fits(layout));
  return resolve_groups(*set, layout);
}

ResolvedGroups resolve_groups(const GroupSet& set, const MarkerLayout& layout) {
  ResolvedGroups out = resolve_present(set, layout);
  const std::string missing = missing_required(out);
  if (!missing.empty()) {
    throw std::invalid_argument("marker grouping '" + set.name + "': the recording has no marker for " + missing +
                                " (a body needs at least the head, both hands and both feet)");
  }
  return out;
}

}  // namespace kata
