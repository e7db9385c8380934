#include "engine/io/bvh.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "engine/io/input_error.hpp"
#include "engine/io/text_cursor.hpp"
#include "engine/kinematics/skeleton.hpp"

namespace kata {
namespace {

// Bounds against hostile input, far above any real skeleton (the Bandai Namco files have
// 22 joints, CMU BVH 31, hand-tracking rigs about 70; nesting rarely exceeds 20).
constexpr std::size_t kMaxJoints = 1024;
constexpr std::size_t kMaxDepth = 256;
// Three positions and three rotations: a seventh channel would have to repeat one.
constexpr std::size_t kMaxChannelsPerJoint = 6;
// Joint names are labels such as "LeftUpLeg"; each is copied into the layout, the tree
// and a label per channel, so a name of megabytes would multiply memory.
constexpr std::size_t kMaxNameLength = 256;
// Frames x joints one file may produce: 134 M positions (1.7 GB in a Recording). An hour
// at 120 Hz of 64 joints is 28 M; beyond this the file is not a capture.
constexpr std::size_t kMaxSamples = std::size_t{1} << 27;
// Positions reserved up front (52 MB). Frames is checked against the bytes left, but
// joints without channels cost no bytes in a row, so a short file could still claim
// rows worth gigabytes; past this bound storage grows only with rows actually read.
constexpr std::size_t kMaxReservedSamples = std::size_t{1} << 22;

// Separators inside a line; line breaks are handled by TextCursor.
constexpr std::string_view kBlank = " \t\r\v\f";

bool is_blank(std::string_view s) { return s.find_first_not_of(kBlank) == std::string_view::npos; }

bool equals_ignoring_case(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

bool starts_with_ignoring_case(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && equals_ignoring_case(s.substr(0, prefix.size()), prefix);
}

// A token as it may appear in a message: at most 40 characters, control bytes shown as
// '?' so that a hostile file cannot write escape sequences to the user's terminal.
std::string quoted(std::string_view token) {
  if (token.empty()) return "the end of the file";
  std::string out = "'";
  for (char c : token.substr(0, 40)) out += std::isprint(static_cast<unsigned char>(c)) != 0 ? c : '?';
  if (token.size() > 40) out += "...";
  return out + "'";
}

// Splits the HIERARCHY and the MOTION header into tokens regardless of line breaks (a
// writer may put "CHANNELS 6" and its six names on different lines). Built on the
// cursor, so the cursor's line is the line of the last token returned and its number
// conversions report that line. Braces are tokens of their own even when glued to a
// neighbour ("{OFFSET").
class Tokenizer {
 public:
  explicit Tokenizer(TextCursor& cursor) : cursor_(cursor) {}

  // The next token, reading further lines as needed; empty at the end of the input.
  std::string_view next() {
    while (true) {
      const std::size_t start = rest_.find_first_not_of(kBlank);
      if (start != std::string_view::npos) {
        rest_.remove_prefix(start);
        std::size_t length = 1;
        if (rest_.front() != '{' && rest_.front() != '}') {
          const std::size_t stop = rest_.find_first_of(" \t\r\v\f{}");
          length = stop == std::string_view::npos ? rest_.size() : stop;
        }
        const std::string_view token = rest_.substr(0, length);
        rest_.remove_prefix(length);
        return token;
      }
      if (!cursor_.next_line()) return {};
      rest_ = cursor_.line();
      // A UTF-8 byte order mark, written by some Windows tools, is not part of the text.
      if (cursor_.line_number() == 1 && rest_.starts_with("\xEF\xBB\xBF")) rest_.remove_prefix(3);
    }
  }

  // What follows the last token on its line.
  std::string_view rest_of_line() const { return rest_; }

 private:
  TextCursor& cursor_;
  std::string_view rest_;
};

struct Channel {
  char axis = 'X';  // 'X', 'Y' or 'Z'
  bool rotation = false;
};

struct BvhJoint {
  std::string name;
  int parent = -1;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::array<Channel, kMaxChannelsPerJoint> channels{};
  std::size_t channel_count = 0;
  bool has_channels = false;     // CHANNELS seen (possibly "CHANNELS 0")
  std::size_t first_column = 0;  // index of its first channel in a motion row
};

// Turns one motion row into world joint positions through forward kinematics, with
// buffers reused from frame to frame.
class FrameSolver {
 public:
  FrameSolver(const std::vector<BvhJoint>& joints, const JointTree& tree, double mm_per_unit)
      : joints_(joints),
        tree_(tree),
        mm_per_unit_(mm_per_unit),
        local_rotation_(joints.size()),
        local_offset_(joints.size()),
        world_position_(joints.size()),
        world_rotation_(joints.size()),
        positions_mm_(joints.size()),
        valid_(joints.size()) {}

  void append(const std::vector<double>& row, Recording& recording) {
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      const BvhJoint& joint = joints_[j];
      // Position channels replace the OFFSET components they name rather than add to
      // them. The Bandai Namco files put position channels on every joint, with values
      // equal to the OFFSET (the hips carry the actual root motion): adding them would
      // double every bone. For the usual BVH with position channels on the root only,
      // whose OFFSET is zero, both readings agree.
      Eigen::Vector3d offset = joint.offset;
      std::array<char, 3> axes{};
      std::array<double, 3> degrees{};
      std::size_t rotations = 0;
      for (std::size_t c = 0; c < joint.channel_count; ++c) {
        const Channel& channel = joint.channels[c];
        const double value = row[joint.first_column + c];
        if (channel.rotation) {
          axes[rotations] = channel.axis;
          degrees[rotations] = value;
          ++rotations;
        } else {
          offset[channel.axis - 'X'] = value;
        }
      }
      local_rotation_[j] =
          compose_euler(std::span<const char>(axes.data(), rotations),
                        std::span<const double>(degrees.data(), rotations), EulerComposition::kFirstListedOutermost);
      local_offset_[j] = offset;
    }
    forward_kinematics(tree_, local_rotation_, local_offset_, world_position_, world_rotation_);
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      const Eigen::Vector3d mm = world_position_[j] * mm_per_unit_;
      // Checked in double: converting a value beyond float's range to float is
      // undefined behaviour, and such a joint is no plausible marker anyway.
      const bool plausible = std::fabs(mm.x()) <= kMaxCoordinateMm && std::fabs(mm.y()) <= kMaxCoordinateMm &&
                             std::fabs(mm.z()) <= kMaxCoordinateMm;
      positions_mm_[j] = plausible ? to_internal_axes(mm.cast<float>(), UpAxis::Y) : Vec3f::Zero();
      valid_[j] = plausible;
    }
    recording.append_frame(positions_mm_, valid_);
  }

 private:
  const std::vector<BvhJoint>& joints_;
  const JointTree& tree_;
  double mm_per_unit_;
  std::vector<Eigen::Matrix3d> local_rotation_;
  std::vector<Eigen::Vector3d> local_offset_;
  std::vector<Eigen::Vector3d> world_position_;
  std::vector<Eigen::Matrix3d> world_rotation_;
  std::vector<Vec3f> positions_mm_;
  std::vector<bool> valid_;
};

class BvhParser {
 public:
  BvhParser(std::string_view text, const std::string& file, const BvhOptions& options)
      : text_(text), file_(file), options_(options), cursor_(text, file), tokens_(cursor_) {}

  Recording parse() {
    if (!(std::isfinite(options_.mm_per_unit) && options_.mm_per_unit > 0.0)) {
      throw InputError(file_,
                       "BVH unit of " + number_text(options_.mm_per_unit) + " mm is not a positive finite number");
    }
    parse_hierarchy();
    return parse_motion();
  }

 private:
  // Fails at the line of the last token read (line 1 for an empty file, so that every
  // message names a line).
  [[noreturn]] void fail(const std::string& message) const {
    throw InputError::at_line(file_, std::max<std::size_t>(1, cursor_.line_number()), message);
  }

  std::string_view expect_token(const char* what) {
    const std::string_view token = tokens_.next();
    if (token.empty()) fail(std::string("file ends where ") + what + " was expected");
    return token;
  }

  void expect_keyword(std::string_view keyword, const std::string& context) {
    const std::string_view token = tokens_.next();
    if (!equals_ignoring_case(token, keyword)) {
      fail("expected '" + std::string(keyword) + "' " + context + ", found " + quoted(token));
    }
  }

  double finite_number(const char* what) {
    const std::string_view token = expect_token(what);
    const double value = cursor_.to_double(token, what);
    if (!std::isfinite(value)) fail(std::string(what) + " is not finite: " + quoted(token));
    return value;
  }

  Eigen::Vector3d offset_values() {
    Eigen::Vector3d offset;
    offset.x() = finite_number("an OFFSET x value");
    offset.y() = finite_number("an OFFSET y value");
    offset.z() = finite_number("an OFFSET z value");
    return offset;
  }

  void parse_hierarchy() {
    expect_keyword("HIERARCHY", "at the start of a BVH file");
    expect_keyword("ROOT", "after HIERARCHY");
    parse_joint(-1, 1);
    while (true) {
      const std::string_view token = tokens_.next();
      if (equals_ignoring_case(token, "MOTION")) break;
      if (!equals_ignoring_case(token, "ROOT")) {
        fail("expected ROOT or MOTION after a closed root joint, found " + quoted(token));
      }
      parse_joint(-1, 1);
    }
    if (total_channels_ == 0) fail("the hierarchy declares no CHANNELS, so there is no motion to read");
  }

  // After the ROOT or JOINT keyword: the name and the braced body.
  void parse_joint(int parent, std::size_t depth) {
    const std::string_view name = tokens_.next();
    if (name.empty() || name == "{" || name == "}") fail("expected a joint name, found " + quoted(name));
    if (name.size() > kMaxNameLength) {
      fail("joint name " + quoted(name) + " is longer than " + std::to_string(kMaxNameLength) + " characters");
    }
    if (depth > kMaxDepth) fail("joints nested deeper than " + std::to_string(kMaxDepth) + " levels");
    if (joints_.size() == kMaxJoints) fail("more than " + std::to_string(kMaxJoints) + " joints");
    for (const BvhJoint& other : joints_) {
      // Joint names become marker labels, which must be unique to be looked up.
      if (other.name == name) fail("joint name " + quoted(name) + " is used twice");
    }
    const std::size_t index = joints_.size();
    joints_.push_back(BvhJoint{.name = std::string(name), .parent = parent});
    const std::size_t opened_at = cursor_.line_number();
    expect_keyword("{", "after joint " + quoted(name));

    bool has_offset = false;
    while (true) {
      const std::string_view token = tokens_.next();
      if (token.empty()) {
        fail("file ends inside joint " + quoted(joints_[index].name) + " opened at line " + std::to_string(opened_at));
      }
      if (token == "}") break;
      if (equals_ignoring_case(token, "OFFSET")) {
        if (has_offset) fail("joint " + quoted(joints_[index].name) + " has a second OFFSET");
        joints_[index].offset = offset_values();
        has_offset = true;
      } else if (equals_ignoring_case(token, "CHANNELS")) {
        parse_channels(index);
      } else if (equals_ignoring_case(token, "JOINT")) {
        parse_joint(static_cast<int>(index), depth + 1);
      } else if (equals_ignoring_case(token, "End")) {
        expect_keyword("Site", "after End");
        parse_end_site(depth + 1);
      } else {
        fail("unexpected " + quoted(token) + " in joint " + quoted(joints_[index].name) +
             " (expected OFFSET, CHANNELS, JOINT, End Site or '}')");
      }
    }
    if (!has_offset) fail("joint " + quoted(joints_[index].name) + " has no OFFSET");
  }

  // An End Site only ends a bone (it has no channels): its OFFSET is read and dropped,
  // since kata's virtual markers are the joints.
  void parse_end_site(std::size_t depth) {
    if (depth > kMaxDepth) fail("joints nested deeper than " + std::to_string(kMaxDepth) + " levels");
    expect_keyword("{", "after End Site");
    ++end_sites_;
    bool has_offset = false;
    while (true) {
      const std::string_view token = tokens_.next();
      if (token == "}") return;
      if (!equals_ignoring_case(token, "OFFSET") || has_offset) {
        fail("unexpected " + quoted(token) + " in End Site (expected one OFFSET and '}')");
      }
      offset_values();
      has_offset = true;
    }
  }

  void parse_channels(std::size_t index) {
    BvhJoint& joint = joints_[index];
    if (joint.has_channels) fail("joint " + quoted(joint.name) + " has a second CHANNELS");
    joint.has_channels = true;
    const long long count = cursor_.to_integer(expect_token("the CHANNELS count"), "the CHANNELS count");
    if (count < 0 || count > static_cast<long long>(kMaxChannelsPerJoint)) {
      fail("CHANNELS " + std::to_string(count) + " for joint " + quoted(joint.name) + ": a joint has 0 to " +
           std::to_string(kMaxChannelsPerJoint) + " channels");
    }
    joint.first_column = total_channels_;
    for (long long c = 0; c < count; ++c) {
      const std::string_view token = expect_token("a channel name");
      const Channel channel = channel_named(token);
      for (std::size_t k = 0; k < joint.channel_count; ++k) {
        if (joint.channels[k].axis == channel.axis && joint.channels[k].rotation == channel.rotation) {
          fail("channel " + quoted(token) + " listed twice for joint " + quoted(joint.name));
        }
      }
      joint.channels[joint.channel_count++] = channel;
      column_labels_.push_back(joint.name + " " + std::string(token));
    }
    total_channels_ += joint.channel_count;
  }

  Channel channel_named(std::string_view token) const {
    static constexpr std::array<std::string_view, 6> kNames = {"Xposition", "Yposition", "Zposition",
                                                               "Xrotation", "Yrotation", "Zrotation"};
    for (std::size_t i = 0; i < kNames.size(); ++i) {
      if (equals_ignoring_case(token, kNames[i])) {
        return Channel{.axis = kNames[i][0], .rotation = i >= 3};
      }
    }
    fail("unknown channel " + quoted(token) +
         " (expected Xposition, Yposition, Zposition, Xrotation, "
         "Yrotation or Zrotation)");
  }

  // "Frames: 358" or "Frames:358": the value after a label such as "Frames:".
  std::string_view labelled_value(std::string_view label) {
    const std::string_view token = tokens_.next();
    if (!starts_with_ignoring_case(token, label)) {
      fail("expected '" + std::string(label) + "', found " + quoted(token));
    }
    if (token.size() > label.size()) return token.substr(label.size());
    return expect_token("a value");
  }

  Recording parse_motion() {
    const long long declared_frames = cursor_.to_integer(labelled_value("Frames:"), "Frames");
    const std::size_t frames_line = cursor_.line_number();
    if (declared_frames < 0) fail("Frames: " + std::to_string(declared_frames) + " is negative");

    expect_keyword("Frame", "after the Frames line");
    const double frame_time = cursor_.to_double(labelled_value("Time:"), "Frame Time");
    const double rate_hz = 1.0 / frame_time;
    if (!(std::isfinite(frame_time) && frame_time > 0.0 && std::isfinite(rate_hz))) {
      fail("Frame Time must be a positive number of seconds, found " + number_text(frame_time));
    }
    if (const std::string_view extra = trim(tokens_.rest_of_line()); !extra.empty()) {
      fail("unexpected " + quoted(extra) + " after Frame Time (motion rows start on the next line)");
    }

    // Before reserving anything, check that the rest of the file could hold the rows it
    // claims: each row is total_channels_ values of at least one character, separated
    // by and ending in at least one byte, i.e. 2 * total_channels_ bytes.
    const std::string_view line = cursor_.line();
    const auto line_end = static_cast<std::size_t>(line.data() + line.size() - text_.data());
    const std::size_t remaining_bytes = text_.size() - line_end;
    const std::size_t frames = static_cast<std::size_t>(declared_frames);
    if (frames > remaining_bytes / (2 * total_channels_)) {
      throw InputError::at_line(file_, frames_line,
                                "Frames: " + std::to_string(frames) + " but the " + std::to_string(remaining_bytes) +
                                    " bytes that follow hold at most " +
                                    std::to_string(remaining_bytes / (2 * total_channels_)) + " rows of " +
                                    std::to_string(total_channels_) + " values");
    }
    if (frames > kMaxSamples / joints_.size()) {
      throw InputError::at_line(file_, frames_line,
                                "Frames: " + std::to_string(frames) + " of " + std::to_string(joints_.size()) +
                                    " joints is more than kata reads from one file");
    }

    MarkerLayout layout;
    JointTree tree;
    for (const BvhJoint& joint : joints_) {
      layout.labels.push_back(joint.name);
      tree.names.push_back(joint.name);
      tree.parent.push_back(joint.parent);
    }
    Recording recording(std::move(layout), rate_hz);
    recording.source.format = "bvh";
    recording.source.path = file_;
    recording.source.units = unit_description(options_.mm_per_unit);
    recording.source.up_axis = UpAxis::Y;
    recording.source.notes = "forward kinematics of " + std::to_string(joints_.size()) + " joints (" +
                             std::to_string(end_sites_) + " End Sites excluded), " + std::to_string(total_channels_) +
                             " channels per frame";
    recording.reserve_frames(std::min(frames, kMaxReservedSamples / joints_.size()));

    std::vector<double> row(total_channels_);
    FrameSolver solver(joints_, tree, options_.mm_per_unit);
    std::size_t rows_read = 0;
    while (rows_read < frames) {
      if (!cursor_.next_line()) {
        fail("file ends after " + std::to_string(rows_read) + " of the " + std::to_string(frames) +
             " frames declared at line " + std::to_string(frames_line));
      }
      if (is_blank(cursor_.line())) continue;
      read_row(row);
      solver.append(row, recording);
      ++rows_read;
    }
    while (cursor_.next_line()) {
      if (!is_blank(cursor_.line())) {
        fail("more motion rows than the " + std::to_string(frames) + " frames declared at line " +
             std::to_string(frames_line));
      }
    }
    return recording;
  }

  // Parses the cursor's line into row, which has one element per channel.
  void read_row(std::vector<double>& row) const {
    std::string_view rest = cursor_.line();
    std::size_t count = 0;
    while (true) {
      const std::size_t start = rest.find_first_not_of(kBlank);
      if (start == std::string_view::npos) break;
      rest.remove_prefix(start);
      const std::size_t length = std::min(rest.find_first_of(kBlank), rest.size());
      const std::string_view token = rest.substr(0, length);
      rest.remove_prefix(length);
      if (count < row.size()) {
        const double value = cursor_.to_double(token, column_labels_[count].c_str());
        if (!std::isfinite(value)) fail(column_labels_[count] + " is not finite: " + quoted(token));
        row[count] = value;
      }
      ++count;
    }
    if (count != row.size()) {
      fail("motion row has " + std::to_string(count) + " values, expected " + std::to_string(row.size()) +
           " (one per channel)");
    }
  }

  static std::string unit_description(double mm_per_unit) {
    const char* name = mm_per_unit == 1.0      ? "mm"
                       : mm_per_unit == 10.0   ? "cm"
                       : mm_per_unit == 1000.0 ? "m"
                       : mm_per_unit == 25.4   ? "inch"
                                               : "unit";
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%s (assumed, %g mm per unit)", name, mm_per_unit);
    return buffer;
  }

  std::string_view text_;
  const std::string& file_;
  const BvhOptions& options_;
  TextCursor cursor_;
  Tokenizer tokens_;
  std::vector<BvhJoint> joints_;
  std::vector<std::string> column_labels_;  // "Hips Zrotation", for errors in motion rows
  std::size_t total_channels_ = 0;
  std::size_t end_sites_ = 0;
};

}  // namespace

Recording parse_bvh(std::string_view text, const std::string& file, const BvhOptions& options) {
  return BvhParser(text, file, options).parse();
}

Recording read_bvh(const std::string& path, const BvhOptions& options) {
  return parse_bvh(read_file_bytes(path, kMaxInputFileBytes), path, options);
}

}  // namespace kata
