#include "engine/io/asf_amc.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "engine/io/input_error.hpp"
#include "engine/io/text_cursor.hpp"

namespace kata {

namespace {

// Bounds that no real skeleton comes near; they keep a hostile file from making the
// reader allocate or loop without limit.
constexpr std::size_t kMaxBones = 1000;

bool is_section(std::string_view line) { return !line.empty() && line.front() == ':'; }

std::string section_name(std::string_view line) {
  const auto tokens = split_tokens(line);
  return to_lower(tokens.front());
}

// "XYZ" -> {'x','y','z'}; any permutation or subset of the three axes, each once.
std::vector<char> parse_axis_order(std::string_view token, const TextCursor& at) {
  std::vector<char> axes;
  for (char c : to_lower(token)) {
    if ((c != 'x' && c != 'y' && c != 'z') || std::find(axes.begin(), axes.end(), c) != axes.end()) {
      at.fail("axis order '" + std::string(token) + "' is not a permutation of X, Y, Z");
    }
    axes.push_back(c);
  }
  if (axes.size() != 3) at.fail("axis order '" + std::string(token) + "' must name all three axes");
  return axes;
}

// A dof token: rx ry rz -> 'x' 'y' 'z'; tx ty tz -> 'X' 'Y' 'Z'; l -> 'l'.
char parse_dof(std::string_view token, const TextCursor& at) {
  const std::string t = to_lower(token);
  if (t == "rx") return 'x';
  if (t == "ry") return 'y';
  if (t == "rz") return 'z';
  if (t == "tx") return 'X';
  if (t == "ty") return 'Y';
  if (t == "tz") return 'Z';
  if (t == "l") return 'l';
  at.fail("unknown degree of freedom '" + std::string(token) + "' (expected rx ry rz tx ty tz l)");
}

Eigen::Vector3d parse_vector3(const std::vector<std::string_view>& tokens, std::size_t first, const TextCursor& at,
                              const char* what) {
  if (tokens.size() < first + 3) at.fail(std::string(what) + " needs three numbers");
  return {at.to_double(tokens[first], what), at.to_double(tokens[first + 1], what),
          at.to_double(tokens[first + 2], what)};
}

EulerComposition composition_for(const AsfKinematicsVariant& variant) {
  return variant.reverse_rotation_order ? EulerComposition::kFirstListedOutermost
                                        : EulerComposition::kFirstListedAppliedFirst;
}

struct RawBone {
  AsfBone bone;
  Eigen::Vector3d axis_angles = Eigen::Vector3d::Zero();
  std::vector<char> axis_order{'x', 'y', 'z'};
  std::size_t line = 0;
};

// Each section reader consumes lines up to the next section keyword, which it leaves as
// the current line; it returns false when the file ended instead.
bool parse_units(TextCursor& in, AsfSkeleton& skeleton) {
  while (in.next_content_line('#')) {
    if (is_section(trim(in.line()))) return true;
    const auto tokens = split_tokens(in.line());
    if (tokens.size() < 2) continue;
    const std::string key = to_lower(tokens[0]);
    if (key == "length") {
      skeleton.length_unit = in.to_double(tokens[1], "the length unit");
      if (!(skeleton.length_unit > 0.0) || !std::isfinite(skeleton.length_unit)) {
        in.fail("the length unit must be a positive number");
      }
    } else if (key == "angle") {
      const std::string unit = to_lower(tokens[1]);
      if (unit != "deg" && unit != "rad") in.fail("angle unit must be deg or rad, found '" + unit + "'");
      skeleton.angles_in_degrees = unit == "deg";
    }
  }
  return false;
}

bool parse_root(TextCursor& in, AsfSkeleton& skeleton, RawBone& root) {
  root.bone.name = "root";
  while (in.next_content_line('#')) {
    if (is_section(trim(in.line()))) return true;
    const auto tokens = split_tokens(in.line());
    const std::string key = to_lower(tokens[0]);
    if (key == "order") {
      skeleton.root_order.clear();
      for (std::size_t i = 1; i < tokens.size(); ++i) skeleton.root_order.push_back(parse_dof(tokens[i], in));
    } else if (key == "axis") {
      if (tokens.size() < 2) in.fail("root axis needs an order such as XYZ");
      root.axis_order = parse_axis_order(tokens[1], in);
    } else if (key == "position") {
      skeleton.root_position = parse_vector3(tokens, 1, in, "root position");
    } else if (key == "orientation") {
      root.axis_angles = parse_vector3(tokens, 1, in, "root orientation");
    }
  }
  return false;
}

bool parse_bonedata(TextCursor& in, std::vector<RawBone>& bones) {
  bool in_bone = false;
  while (in.next_content_line('#')) {
    const std::string_view t = trim(in.line());
    if (is_section(t)) {
      if (in_bone) in.fail("section starts inside a bone (missing 'end')");
      return true;
    }
    const auto tokens = split_tokens(t);
    const std::string key = to_lower(tokens[0]);
    if (key == "begin") {
      if (in_bone) in.fail("'begin' inside a bone (missing 'end')");
      if (bones.size() >= kMaxBones) in.fail("more than " + std::to_string(kMaxBones) + " bones");
      bones.emplace_back();
      bones.back().line = in.line_number();
      in_bone = true;
      continue;
    }
    if (!in_bone) in.fail("'" + std::string(tokens[0]) + "' outside a begin/end bone block");
    RawBone& raw = bones.back();
    if (key == "end") {
      if (raw.bone.name.empty()) in.fail("bone without a name");
      in_bone = false;
    } else if (key == "name") {
      if (tokens.size() < 2) in.fail("bone name missing");
      raw.bone.name = std::string(tokens[1]);
    } else if (key == "direction") {
      const Eigen::Vector3d d = parse_vector3(tokens, 1, in, "bone direction");
      // Directions are unit vectors in the file; normalise so that a file written with
      // less precision still gives exact bone lengths.
      raw.bone.direction = d.norm() > 0 ? Eigen::Vector3d(d.normalized()) : d;
    } else if (key == "length") {
      if (tokens.size() < 2) in.fail("bone length missing");
      raw.bone.length = in.to_double(tokens[1], "bone length");
      if (!(raw.bone.length >= 0.0) || !std::isfinite(raw.bone.length)) in.fail("bone length must be >= 0");
    } else if (key == "axis") {
      raw.axis_angles = parse_vector3(tokens, 1, in, "bone axis");
      raw.axis_order = tokens.size() >= 5 ? parse_axis_order(tokens[4], in) : std::vector<char>{'x', 'y', 'z'};
    } else if (key == "dof") {
      raw.bone.dof.clear();
      for (std::size_t i = 1; i < tokens.size(); ++i) {
        const char dof = parse_dof(tokens[i], in);
        if (std::find(raw.bone.dof.begin(), raw.bone.dof.end(), dof) != raw.bone.dof.end()) {
          in.fail("degree of freedom '" + std::string(tokens[i]) + "' listed twice");
        }
        if (dof == 'X' || dof == 'Y' || dof == 'Z' || dof == 'l') {
          in.fail("bone '" + raw.bone.name + "' has a translation or length dof (" + std::string(tokens[i]) +
                  "); kata reads rotation dofs only");
        }
        raw.bone.dof.push_back(dof);
      }
    }
    // id, limits (possibly continued on later lines), bodymass, cofmass: not needed.
  }
  if (in_bone) in.fail("end of file inside a bone (missing 'end')");
  return false;
}

bool skip_section(TextCursor& in) {
  while (in.next_content_line('#')) {
    if (is_section(trim(in.line()))) return true;
  }
  return false;
}

// Reads `parent child child ...` lines; returns the parent name of every child.
std::unordered_map<std::string, std::string> parse_hierarchy(TextCursor& in) {
  std::unordered_map<std::string, std::string> parent_of;
  bool begun = false;
  while (in.next_content_line('#')) {
    const std::string_view t = trim(in.line());
    if (is_section(t)) in.fail("section starts inside :hierarchy (missing 'end')");
    const auto tokens = split_tokens(t);
    const std::string key = to_lower(tokens[0]);
    if (key == "begin") {
      begun = true;
      continue;
    }
    if (key == "end") return parent_of;
    if (!begun) in.fail(":hierarchy must start with 'begin'");
    for (std::size_t i = 1; i < tokens.size(); ++i) {
      const std::string child(tokens[i]);
      if (parent_of.count(child) != 0) in.fail("bone '" + child + "' has two parents in :hierarchy");
      parent_of[child] = std::string(tokens[0]);
    }
  }
  in.fail("end of file inside :hierarchy (missing 'end')");
}

}  // namespace

int AsfSkeleton::index_of(std::string_view bone) const {
  for (std::size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].name == bone) return static_cast<int>(i);
  }
  return -1;
}

AsfSkeleton parse_asf(std::string_view text, const std::string& file) {
  TextCursor in(text, file);
  AsfSkeleton skeleton;
  RawBone root;
  std::vector<RawBone> raw_bones;
  std::unordered_map<std::string, std::string> parent_of;
  bool have_root = false, have_bonedata = false, have_hierarchy = false;

  bool have_line = in.next_content_line('#');
  while (have_line) {
    const std::string_view t = trim(in.line());
    if (!is_section(t)) in.fail("expected a section keyword such as :root or :bonedata");
    const std::string section = section_name(t);
    const auto tokens = split_tokens(t);
    if (section == ":name" && tokens.size() > 1) skeleton.name = std::string(tokens[1]);
    if (section == ":units") {
      have_line = parse_units(in, skeleton);
    } else if (section == ":root") {
      have_line = parse_root(in, skeleton, root);
      have_root = true;
    } else if (section == ":bonedata") {
      have_line = parse_bonedata(in, raw_bones);
      have_bonedata = true;
    } else if (section == ":hierarchy") {
      parent_of = parse_hierarchy(in);
      have_hierarchy = true;
      have_line = in.next_content_line('#');
    } else {
      // :version, :name, :documentation and sections kata does not use.
      have_line = skip_section(in);
    }
  }
  if (!have_root) throw InputError(file, "no :root section: not an ASF skeleton");
  if (!have_bonedata) throw InputError(file, "no :bonedata section");
  if (!have_hierarchy) throw InputError(file, "no :hierarchy section");
  if (skeleton.root_order.empty()) skeleton.root_order = {'X', 'Y', 'Z', 'x', 'y', 'z'};

  // Order bones so that parents come first, starting from the root; every bone must be
  // reachable, exactly once.
  std::unordered_map<std::string, std::size_t> raw_index;
  for (std::size_t i = 0; i < raw_bones.size(); ++i) {
    if (raw_bones[i].bone.name == "root") throw InputError(file, "a bone may not be called 'root'");
    if (!raw_index.emplace(raw_bones[i].bone.name, i).second) {
      throw InputError::at_line(file, raw_bones[i].line, "bone '" + raw_bones[i].bone.name + "' defined twice");
    }
  }
  for (const auto& [child, parent] : parent_of) {
    if (raw_index.count(child) == 0) throw InputError(file, ":hierarchy names unknown bone '" + child + "'");
    if (parent != "root" && raw_index.count(parent) == 0) {
      throw InputError(file, ":hierarchy names unknown parent '" + parent + "'");
    }
  }
  const double to_degrees = skeleton.angles_in_degrees ? 1.0 : 180.0 / std::numbers::pi;
  const auto with_axis = [to_degrees](const RawBone& raw) {
    AsfBone bone = raw.bone;
    bone.axis_degrees = raw.axis_angles * to_degrees;
    bone.axis_order = raw.axis_order;
    bone.axis = asf_axis_matrix(bone, EulerComposition::kFirstListedAppliedFirst);
    return bone;
  };
  skeleton.bones.push_back(with_axis(root));
  std::vector<std::string> order_names{"root"};
  for (std::size_t next = 0; next < order_names.size(); ++next) {
    for (const RawBone& raw : raw_bones) {
      const auto it = parent_of.find(raw.bone.name);
      if (it == parent_of.end() || it->second != order_names[next]) continue;
      AsfBone bone = with_axis(raw);
      bone.parent = static_cast<int>(next);
      skeleton.bones.push_back(bone);
      order_names.push_back(bone.name);
    }
  }
  if (skeleton.bones.size() != raw_bones.size() + 1) {
    for (const RawBone& raw : raw_bones) {
      if (std::find(order_names.begin(), order_names.end(), raw.bone.name) == order_names.end()) {
        throw InputError(file, "bone '" + raw.bone.name + "' is not connected to the root in :hierarchy");
      }
    }
  }
  return skeleton;
}

AsfSkeleton read_asf(const std::string& path) { return parse_asf(read_file_bytes(path, kMaxInputFileBytes), path); }

Eigen::Matrix3d asf_axis_matrix(const AsfBone& bone, EulerComposition composition) {
  std::vector<double> degrees;
  for (char a : bone.axis_order) degrees.push_back(bone.axis_degrees[a - 'x']);
  return compose_euler(bone.axis_order, degrees, composition);
}

Recording parse_amc(std::string_view text, const std::string& file, const AsfSkeleton& skeleton, double rate_hz,
                    const AsfKinematicsVariant& variant) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) throw InputError(file, "AMC rate must be a positive number");
  if (skeleton.bones.empty()) throw InputError(file, "empty skeleton");
  TextCursor in(text, file);
  const std::size_t bone_count = skeleton.bones.size();
  const EulerComposition composition = composition_for(variant);

  std::unordered_map<std::string, std::size_t> bone_index;
  for (std::size_t i = 0; i < bone_count; ++i) bone_index.emplace(skeleton.bones[i].name, i);

  std::vector<Eigen::Matrix3d> axis(bone_count), axis_inverse(bone_count);
  std::vector<Eigen::Vector3d> bone_vector(bone_count);
  for (std::size_t i = 0; i < bone_count; ++i) {
    axis[i] = variant.reverse_rotation_order ? asf_axis_matrix(skeleton.bones[i], composition) : skeleton.bones[i].axis;
    axis_inverse[i] = axis[i].transpose();
    bone_vector[i] = skeleton.bones[i].direction * skeleton.bones[i].length;
  }
  JointTree tree;
  for (const AsfBone& b : skeleton.bones) {
    tree.names.push_back(b.name);
    tree.parent.push_back(b.parent);
  }

  MarkerLayout layout;
  layout.labels = tree.names;
  Recording recording(layout, rate_hz);
  recording.source.format = "asf/amc";
  recording.source.path = file;
  recording.source.units = "inch x " + std::to_string(skeleton.length_unit) + " (ASF :units length)";
  recording.source.up_axis = UpAxis::Y;
  recording.source.notes = "forward kinematics of " + std::to_string(bone_count) + " bones (bone end points)";
  // An AMC frame takes at least one line per bone with dofs: a bound on the frame count
  // that a short file cannot inflate.
  recording.reserve_frames(std::min<std::size_t>(text.size() / 64 + 1, 1u << 20));

  bool degrees = skeleton.angles_in_degrees;
  std::vector<Eigen::Matrix3d> local_rotation(bone_count, Eigen::Matrix3d::Identity());
  std::vector<Eigen::Vector3d> local_offset(bone_count, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> world_position(bone_count);
  std::vector<Eigen::Matrix3d> world_rotation(bone_count);
  std::vector<Vec3f> positions(bone_count);
  const std::vector<bool> all_valid(bone_count, true);
  std::vector<char> seen(bone_count, 0);
  const double mm_per_unit = skeleton.mm_per_unit();

  long long expected_frame = -1;
  bool in_frame = false;
  std::size_t frame_line = 0;

  const auto finish_frame = [&]() {
    for (std::size_t i = 0; i < bone_count; ++i) {
      const bool moves = i == 0 || !skeleton.bones[i].dof.empty();
      if (moves && !seen[i]) {
        throw InputError::at_line(
            file, frame_line,
            "frame " + std::to_string(expected_frame) + " has no line for bone '" + skeleton.bones[i].name + "'");
      }
    }
    forward_kinematics(tree, local_rotation, local_offset, world_position, world_rotation);
    for (std::size_t i = 0; i < bone_count; ++i) {
      positions[i] = to_internal_axes((world_position[i] * mm_per_unit).cast<float>(), UpAxis::Y);
    }
    recording.append_frame(positions, all_valid);
  };

  // Bones without dofs never move relative to their parent.
  for (std::size_t i = 1; i < bone_count; ++i) {
    local_rotation[i] = Eigen::Matrix3d::Identity();
    local_offset[i] = bone_vector[i];
  }

  while (in.next_line()) {
    const std::string_view t = trim(in.line());
    if (t.empty() || t.front() == '#') continue;
    if (t.front() == ':') {
      if (in_frame) in.fail("header line after motion data");
      const std::string key = to_lower(split_tokens(t)[0]);
      if (key == ":degrees") degrees = true;
      if (key == ":radians") degrees = false;
      continue;
    }
    const auto tokens = split_tokens(t);
    if (tokens.size() == 1 && std::isdigit(static_cast<unsigned char>(tokens[0].front()))) {
      const long long number = in.to_integer(tokens[0], "the frame number");
      if (in_frame) finish_frame();
      if (expected_frame >= 0 && number != expected_frame + 1) {
        in.fail("frame " + std::to_string(number) + " follows frame " + std::to_string(expected_frame) +
                " (frames must be consecutive)");
      }
      expected_frame = number;
      in_frame = true;
      frame_line = in.line_number();
      std::fill(seen.begin(), seen.end(), 0);
      continue;
    }
    if (!in_frame) in.fail("motion line before the first frame number");
    const auto it = bone_index.find(std::string(tokens[0]));
    if (it == bone_index.end()) in.fail("bone '" + std::string(tokens[0]) + "' is not in the skeleton");
    const std::size_t b = it->second;
    if (seen[b])
      in.fail("bone '" + std::string(tokens[0]) + "' appears twice in frame " + std::to_string(expected_frame));
    seen[b] = 1;
    const std::vector<char>& channels = b == 0 ? skeleton.root_order : skeleton.bones[b].dof;
    if (tokens.size() - 1 != channels.size()) {
      in.fail("bone '" + std::string(tokens[0]) + "' has " + std::to_string(tokens.size() - 1) +
              " values, the skeleton gives it " + std::to_string(channels.size()));
    }
    const double to_deg = degrees ? 1.0 : 180.0 / std::numbers::pi;
    std::vector<char> rotation_axes;
    std::vector<double> rotation_degrees;
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();
    for (std::size_t c = 0; c < channels.size(); ++c) {
      const double v = in.to_double(tokens[c + 1], "a motion value");
      if (!std::isfinite(v)) in.fail("motion value is not finite");
      const char ch = channels[c];
      if (ch >= 'x' && ch <= 'z') {
        rotation_axes.push_back(ch);
        rotation_degrees.push_back(v * to_deg);
      } else if (ch >= 'X' && ch <= 'Z') {
        translation[ch - 'X'] = v;
      }
    }
    const Eigen::Matrix3d motion = compose_euler(rotation_axes, rotation_degrees, composition);
    local_rotation[b] = variant.axis_on_wrong_side ? Eigen::Matrix3d(axis_inverse[b] * motion * axis[b])
                                                   : Eigen::Matrix3d(axis[b] * motion * axis_inverse[b]);
    // The root's translation is its absolute position; a bone's end lies along its own
    // rotated direction (G_bone = G_parent * C M C^-1; P = P_parent + G_bone * length * direction).
    local_offset[b] = b == 0 ? translation : Eigen::Vector3d(local_rotation[b] * bone_vector[b]);
  }
  if (in_frame) finish_frame();
  if (recording.frame_count() == 0) throw InputError(file, "no motion frames");
  return recording;
}

Recording read_amc(const std::string& path, const AsfSkeleton& skeleton, double rate_hz,
                   const AsfKinematicsVariant& variant) {
  return parse_amc(read_file_bytes(path, kMaxInputFileBytes), path, skeleton, rate_hz, variant);
}

}  // namespace kata
