#include "engine/io/c3d.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "engine/io/byte_cursor.hpp"
#include "engine/io/input_error.hpp"

namespace kata {
namespace {

// The C3D file is organised in 512-byte blocks; block numbers in the file are 1-based.
constexpr std::size_t kBlockBytes = 512;
constexpr std::uint8_t kC3dKey = 0x50;  // byte 1 of every C3D header ('P')

// Limits on what a file may claim. They reject corrupt or hostile files before any
// allocation is sized from them; real captures are far inside them.
constexpr double kMaxRateHz = 100000.0;
constexpr std::uint64_t kMaxPoints = 65535;
constexpr std::uint64_t kMaxFrames = std::uint64_t{1} << 31;
constexpr std::uint64_t kMaxAnalogSamplesPerChannel = 65535;
constexpr std::size_t kMaxParameterDimensions = 7;

// POINT:FRAMES is traditionally an unsigned 16-bit value; writers that record more
// frames saturate it at this value and store the real count elsewhere.
constexpr std::uint64_t kSaturatedFrameCount = 65535;

// Header byte offsets (the header is 256 16-bit words; word n starts at 2 * (n - 1)).
// Words 2 to 5 are read in sequence from kHeaderPointCount: point count, analog values
// per frame, first frame, last frame.
constexpr std::size_t kHeaderPointCount = 2;
constexpr std::size_t kHeaderLastFrame = 8;
constexpr std::size_t kHeaderScale = 12;
constexpr std::size_t kHeaderDataStart = 16;
constexpr std::size_t kHeaderAnalogSamplesPerChannel = 18;
constexpr std::size_t kHeaderRate = 20;

enum class Processor : std::uint8_t { kIntel = 84, kDec = 85, kMips = 86 };

const char* processor_name(Processor processor) {
  switch (processor) {
    case Processor::kIntel: return "Intel";
    case Processor::kDec: return "DEC";
    case Processor::kMips: return "MIPS";
  }
  return "?";
}

std::string hex_byte(unsigned value) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%02X", value & 0xFFu);
  return text;
}

// A number as a message shows it: integers without a fraction, others in %g.
std::string format_number(double value) {
  if (std::isfinite(value) && value == std::floor(value) && std::fabs(value) < 1e15) {
    return std::to_string(static_cast<long long>(value));
  }
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

std::string upper_case(std::string_view text) {
  std::string result(text);
  for (char& c : result) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return result;
}

std::string lower_case(std::string_view text) {
  std::string result(text);
  for (char& c : result) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return result;
}

// C3D pads fixed-width text with spaces (some writers with NULs).
std::string trim_trailing_padding(std::string_view text) {
  std::size_t end = text.size();
  while (end > 0 && (text[end - 1] == ' ' || text[end - 1] == '\0')) --end;
  return std::string(text.substr(0, end));
}

// DEC files store VAX F floats: two little-endian 16-bit words, the word with the sign,
// the exponent and the high fraction bits first. VAX F has the IEEE single layout once
// the words are swapped, but its exponent bias makes it 4 times smaller, and exponent 0
// means zero (sign clear) or a "reserved operand" (sign set), which has no value.
float vax_f_to_float(std::uint32_t little_endian_value) {
  const std::uint32_t bits = (little_endian_value << 16) | (little_endian_value >> 16);
  const bool negative = (bits >> 31) != 0;
  const int exponent = static_cast<int>((bits >> 23) & 0xFFu);
  const std::uint32_t fraction = bits & 0x7FFFFFu;
  if (exponent == 0) return negative ? std::numeric_limits<float>::quiet_NaN() : 0.0f;
  // Evaluated in double: the largest VAX F value (~1.7e38) and the smallest (2^-128) both
  // fit a float, the latter as a subnormal.
  const double magnitude = std::ldexp(1.0 + static_cast<double>(fraction) / 8388608.0, exponent - 129);
  return static_cast<float>(negative ? -magnitude : magnitude);
}

// Reads numbers the way the processor that wrote the file stored them.
class NumberFormat {
 public:
  explicit NumberFormat(Processor processor) : processor_(processor) {}

  Processor processor() const { return processor_; }
  std::uint16_t u16(ByteCursor& cursor) const { return cursor.u16(endian()); }
  std::int16_t i16(ByteCursor& cursor) const { return cursor.i16(endian()); }
  float real(ByteCursor& cursor) const {
    const std::uint32_t value = cursor.u32(endian());
    return processor_ == Processor::kDec ? vax_f_to_float(value) : std::bit_cast<float>(value);
  }

 private:
  Endian endian() const { return processor_ == Processor::kMips ? Endian::kBig : Endian::kLittle; }
  Processor processor_;
};

enum class ParameterType : std::int8_t { kText = -1, kByte = 1, kInt16 = 2, kReal = 4 };

struct Parameter {
  std::string name;  // "GROUP:NAME", upper case
  ParameterType type = ParameterType::kByte;
  std::vector<std::size_t> dimensions;  // empty for a scalar
  std::uint64_t element_count = 1;
  std::size_t data_offset = 0;  // where the values start in the file

  std::size_t element_bytes() const {
    return type == ParameterType::kText ? 1 : static_cast<std::size_t>(static_cast<int>(type));
  }
};

// A value together with the byte it was read from, so that a complaint can name it.
template <class T>
struct Located {
  T value;
  std::size_t offset;
};

struct Header {
  std::uint16_t point_count = 0;
  std::uint16_t analog_values_per_frame = 0;
  std::uint16_t first_frame = 0;
  std::uint16_t last_frame = 0;
  float scale = 0.0f;
  std::uint16_t data_start_block = 0;
  std::uint16_t analog_samples_per_channel = 0;
  float rate_hz = 0.0f;
};

// How the data section is laid out, resolved from the parameters (authoritative) and
// the header (their copy, used when a parameter is absent).
struct PointData {
  std::size_t points = 0;
  std::uint64_t frames = 0;
  double rate_hz = 0.0;
  bool float_storage = false;  // POINT:SCALE < 0
  float scale = 0.0f;          // file units per integer step, in integer storage
  std::string units;
  float mm_per_unit = 1.0f;
  std::uint64_t analog_values_per_frame = 0;
  std::size_t data_offset = 0;

  std::size_t bytes_per_value() const { return float_storage ? 4 : 2; }
};

// In float storage the residual word is stored as a float that must be converted to
// the signed 16-bit word integer storage would hold; a negative word marks the point
// invalid. Anything that is not such a word (NaN, out of range) is treated as invalid.
bool float_residual_marks_valid(float residual) {
  return std::isfinite(residual) && residual > -1.0f && residual < 32768.0f;
}

class C3dParser {
 public:
  C3dParser(std::string_view bytes, const std::string& file) : cursor_(bytes, file) {}

  Recording parse() {
    read_parameter_section_header();
    const Header header = read_header();
    read_parameters();
    const PointData data = describe_point_data(header);
    Recording recording(MarkerLayout{read_labels(data.points)}, data.rate_hz);
    recording.source.format = "c3d";
    recording.source.path = cursor_.file();
    recording.source.units = data.units;
    recording.source.up_axis = UpAxis::Z;
    recording.source.notes = describe(data);
    read_frames(data, recording);
    return recording;
  }

 private:
  // --- file structure --------------------------------------------------------------

  // The header's first word points to the parameter section, whose fourth byte names
  // the processor type: it decides how every other number in the file is read.
  void read_parameter_section_header() {
    if (cursor_.size() < kBlockBytes) {
      cursor_.fail_at(cursor_.size(),
                      "file ends after " + std::to_string(cursor_.size()) + " bytes, inside the 512-byte C3D header");
    }
    cursor_.seek(0);
    const std::uint8_t parameter_block = cursor_.u8();
    const std::uint8_t key = cursor_.u8();
    if (key != kC3dKey) {
      cursor_.fail_at(
          1, "not a C3D file: byte 1 is " + hex_byte(key) + ", a C3D header has " + hex_byte(kC3dKey) + " there");
    }
    if (parameter_block < 2) {
      cursor_.fail_at(0, "the parameter section pointer is block " + std::to_string(parameter_block) +
                             "; block 1 is the header, so the parameters start at block 2 or later");
    }
    parameter_start_ = (static_cast<std::size_t>(parameter_block) - 1) * kBlockBytes;
    if (parameter_start_ + 4 > cursor_.size()) {
      cursor_.fail_at(0, "the parameter section pointer is block " + std::to_string(parameter_block) + " (byte " +
                             std::to_string(parameter_start_) + "), beyond the end of the file (" +
                             std::to_string(cursor_.size()) + " bytes)");
    }
    cursor_.seek(parameter_start_ + 2);
    const std::uint8_t blocks = cursor_.u8();
    const std::uint8_t processor = cursor_.u8();
    if (blocks == 0) cursor_.fail_at(parameter_start_ + 2, "the parameter section declares 0 blocks");
    if (processor != static_cast<std::uint8_t>(Processor::kIntel) &&
        processor != static_cast<std::uint8_t>(Processor::kDec) &&
        processor != static_cast<std::uint8_t>(Processor::kMips)) {
      cursor_.fail_at(parameter_start_ + 3,
                      "unknown processor type " + std::to_string(processor) + " (C3D knows 84 Intel, 85 DEC, 86 MIPS)");
    }
    numbers_ = NumberFormat(static_cast<Processor>(processor));
    parameter_end_ = std::min(parameter_start_ + blocks * kBlockBytes, cursor_.size());
  }

  Header read_header() {
    Header header;
    cursor_.seek(kHeaderPointCount);
    header.point_count = numbers_.u16(cursor_);
    header.analog_values_per_frame = numbers_.u16(cursor_);
    header.first_frame = numbers_.u16(cursor_);
    header.last_frame = numbers_.u16(cursor_);
    cursor_.seek(kHeaderScale);
    header.scale = numbers_.real(cursor_);
    header.data_start_block = numbers_.u16(cursor_);
    header.analog_samples_per_channel = numbers_.u16(cursor_);
    header.rate_hz = numbers_.real(cursor_);
    return header;
  }

  // Groups and parameters form a chain of records, each holding the distance to the
  // next. The chain ends at a record with a zero name length or group id, at a zero
  // link, or at the end of the section. A link may only point forward, so the walk
  // ends on any input.
  void read_parameters() {
    std::map<int, std::string> group_names;  // by positive id
    struct Member {
      int group_id;
      std::string own_name;
      Parameter parameter;
    };
    std::vector<Member> members;

    std::size_t record = parameter_start_ + 4;
    while (record + 2 <= parameter_end_) {
      cursor_.seek(record);
      const int signed_name_length = cursor_.i8();  // negative: locked, same length
      const int group_id = cursor_.i8();
      if (signed_name_length == 0 || group_id == 0) break;
      const std::string name = upper_case(cursor_.text(static_cast<std::size_t>(std::abs(signed_name_length))));
      const std::size_t link_offset = cursor_.offset();
      const std::int16_t link = numbers_.i16(cursor_);
      if (group_id < 0) {
        group_names.emplace(-group_id, name);
      } else {
        const auto group = group_names.find(group_id);
        const std::string group_label =
            group != group_names.end() ? group->second : "group " + std::to_string(group_id);
        members.push_back({group_id, name, read_parameter_body(group_label + ":" + name)});
      }
      if (link == 0) break;
      if (link < 0) {
        cursor_.fail_at(link_offset, "the parameter chain points backwards (link " + std::to_string(link) +
                                         " to byte " + std::to_string(static_cast<long long>(link_offset) + link) +
                                         "), which would loop");
      }
      record = link_offset + static_cast<std::size_t>(link);
    }

    // A parameter names its group by id; the group record may come after it.
    for (Member& member : members) {
      const auto group = group_names.find(member.group_id);
      if (group == group_names.end()) continue;  // an orphan cannot be looked up by name
      member.parameter.name = group->second + ":" + member.own_name;
      parameters_.emplace(member.parameter.name, std::move(member.parameter));  // the first of a name wins
    }
  }

  Parameter read_parameter_body(const std::string& name) {
    Parameter parameter;
    parameter.name = name;
    const std::size_t type_offset = cursor_.offset();
    const int type = cursor_.i8();
    if (type != -1 && type != 1 && type != 2 && type != 4) {
      cursor_.fail_at(type_offset, "parameter " + name + " has element type " + std::to_string(type) +
                                       "; C3D types are -1 (text), 1 (byte), 2 (int16), 4 (float)");
    }
    parameter.type = static_cast<ParameterType>(type);
    const std::size_t dimensions_offset = cursor_.offset();
    const std::size_t dimension_count = cursor_.u8();
    if (dimension_count > kMaxParameterDimensions) {
      cursor_.fail_at(dimensions_offset, "parameter " + name + " has " + std::to_string(dimension_count) +
                                             " dimensions; C3D allows at most 7");
    }
    for (std::size_t d = 0; d < dimension_count; ++d) {
      parameter.dimensions.push_back(cursor_.u8());
      parameter.element_count *= parameter.dimensions.back();  // at most 255^7: no overflow
    }
    parameter.data_offset = cursor_.offset();
    const std::uint64_t data_bytes = parameter.element_count * parameter.element_bytes();
    if (data_bytes > cursor_.remaining()) {
      cursor_.fail_at(parameter.data_offset, "parameter " + name + " holds " + std::to_string(data_bytes) +
                                                 " bytes of values but the file ends " +
                                                 std::to_string(cursor_.remaining()) + " bytes later");
    }
    return parameter;
  }

  // --- parameter values ------------------------------------------------------------

  const Parameter* find(const std::string& name) const {
    const auto it = parameters_.find(name);
    return it == parameters_.end() ? nullptr : &it->second;
  }

  // The first value of a numeric parameter. C3D counts and block numbers are unsigned
  // 16-bit values stored in int16 parameters: `int16_unsigned` reads them so.
  std::optional<Located<double>> number(const std::string& name, bool int16_unsigned) {
    const Parameter* parameter = find(name);
    if (parameter == nullptr) return std::nullopt;
    if (parameter->type == ParameterType::kText)
      cursor_.fail_at(parameter->data_offset, name + " is text, not a number");
    if (parameter->element_count == 0) cursor_.fail_at(parameter->data_offset, name + " holds no value");
    cursor_.seek(parameter->data_offset);
    double value = 0.0;
    switch (parameter->type) {
      case ParameterType::kByte: value = cursor_.u8(); break;
      case ParameterType::kInt16:
        value =
            int16_unsigned ? static_cast<double>(numbers_.u16(cursor_)) : static_cast<double>(numbers_.i16(cursor_));
        break;
      case ParameterType::kReal: value = numbers_.real(cursor_); break;
      case ParameterType::kText: break;
    }
    return Located<double>{value, parameter->data_offset};
  }

  // A count: a whole number from 0 to `max`, whatever type it is stored in.
  std::optional<Located<std::uint64_t>> count(const std::string& name, std::uint64_t max) {
    const auto value = number(name, true);
    if (!value) return std::nullopt;
    if (!std::isfinite(value->value) || value->value < 0.0 || value->value != std::floor(value->value)) {
      cursor_.fail_at(value->offset, name + " is " + format_number(value->value) + "; a whole number was expected");
    }
    if (value->value > static_cast<double>(max)) {
      cursor_.fail_at(value->offset, name + " is " + format_number(value->value) + "; at most " + std::to_string(max) +
                                         " is accepted");
    }
    return Located<std::uint64_t>{static_cast<std::uint64_t>(value->value), value->offset};
  }

  // Up to `limit` strings of a text parameter: the first dimension is the length of
  // each, the others multiply to their number. The limit keeps a hostile array of
  // empty strings (length 0, count 255^6) from being materialised.
  std::vector<std::string> texts(const Parameter& parameter, std::size_t limit) {
    if (parameter.type != ParameterType::kText) {
      cursor_.fail_at(parameter.data_offset, parameter.name + " is not text");
    }
    std::size_t length = 1;
    std::uint64_t count = 1;
    if (!parameter.dimensions.empty()) {
      length = parameter.dimensions[0];
      for (std::size_t d = 1; d < parameter.dimensions.size(); ++d) count *= parameter.dimensions[d];
    }
    std::vector<std::string> result;
    cursor_.seek(parameter.data_offset);
    for (std::uint64_t i = 0; i < count && result.size() < limit; ++i) {
      result.push_back(trim_trailing_padding(cursor_.text(length)));
    }
    return result;
  }

  std::optional<Located<std::string>> text(const std::string& name) {
    const Parameter* parameter = find(name);
    if (parameter == nullptr) return std::nullopt;
    const std::vector<std::string> values = texts(*parameter, 1);
    return Located<std::string>{values.empty() ? std::string() : values.front(), parameter->data_offset};
  }

  // --- point data ------------------------------------------------------------------

  PointData describe_point_data(const Header& header) {
    PointData data;

    const Located<std::uint64_t> points =
        count("POINT:USED", kMaxPoints).value_or(Located<std::uint64_t>{header.point_count, kHeaderPointCount});
    if (points.value == 0) {
      cursor_.fail_at(points.offset, "the file holds no 3D points (POINT:USED is 0): nothing for kata to read");
    }
    data.points = static_cast<std::size_t>(points.value);

    const Located<double> rate = number("POINT:RATE", false).value_or(Located<double>{header.rate_hz, kHeaderRate});
    if (!std::isfinite(rate.value) || rate.value <= 0.0 || rate.value > kMaxRateHz) {
      cursor_.fail_at(rate.offset, "the point rate is " + format_number(rate.value) +
                                       " Hz; a rate above 0 and at most 100000 Hz was expected");
    }
    data.rate_hz = rate.value;

    const Located<double> scale = number("POINT:SCALE", false).value_or(Located<double>{header.scale, kHeaderScale});
    if (!std::isfinite(scale.value) || scale.value == 0.0) {
      cursor_.fail_at(scale.offset, "POINT:SCALE is " + format_number(scale.value) +
                                        "; its sign selects float (< 0) or integer (> 0) storage, so it cannot be 0");
    }
    data.float_storage = scale.value < 0.0;
    data.scale = static_cast<float>(scale.value);

    resolve_units(data);
    data.frames = frame_count(header);
    data.analog_values_per_frame = analog_values_per_frame(header, data.rate_hz);
    data.data_offset = data_section_offset(header);
    check_data_fits(data);
    return data;
  }

  void resolve_units(PointData& data) {
    const auto units = text("POINT:UNITS");
    data.units = units && !units->value.empty() ? units->value : "mm";  // C3D's default unit
    const std::string unit = lower_case(data.units);
    if (unit == "mm") {
      data.mm_per_unit = 1.0f;
    } else if (unit == "cm") {
      data.mm_per_unit = 10.0f;
    } else if (unit == "m") {
      data.mm_per_unit = 1000.0f;
    } else {
      cursor_.fail_at(units->offset, "POINT:UNITS is '" + data.units + "'; kata reads mm, cm and m");
    }
  }

  // POINT:FRAMES is the count. Stored as a 16-bit integer it saturates at 65535, and the
  // real count is then in POINT:LONG_FRAMES (a float) or in the 32-bit field numbers of
  // TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD. Without POINT:FRAMES the header's frame
  // range is all there is.
  std::uint64_t frame_count(const Header& header) {
    if (const auto frames = count("POINT:FRAMES", kMaxFrames)) {
      if (frames->value != kSaturatedFrameCount) return frames->value;
      if (const auto long_frames = count("POINT:LONG_FRAMES", kMaxFrames)) return long_frames->value;
      const auto start = trial_field("TRIAL:ACTUAL_START_FIELD");
      const auto end = trial_field("TRIAL:ACTUAL_END_FIELD");
      if (start && end) {
        if (end->value < start->value || end->value - start->value + 1 > kMaxFrames) {
          cursor_.fail_at(end->offset, "TRIAL:ACTUAL_END_FIELD " + std::to_string(end->value) +
                                           " and ACTUAL_START_FIELD " + std::to_string(start->value) +
                                           " do not give a frame count from 1 to " + std::to_string(kMaxFrames));
        }
        return end->value - start->value + 1;
      }
      return frames->value;
    }
    if (header.last_frame + 1 < header.first_frame) {
      cursor_.fail_at(kHeaderLastFrame, "the header's last frame " + std::to_string(header.last_frame) +
                                            " is before its first frame " + std::to_string(header.first_frame));
    }
    return static_cast<std::uint64_t>(header.last_frame) + 1 - header.first_frame;
  }

  // A frame number stored as two unsigned 16-bit words, low word first.
  std::optional<Located<std::uint64_t>> trial_field(const std::string& name) {
    const Parameter* parameter = find(name);
    if (parameter == nullptr) return std::nullopt;
    if (parameter->type != ParameterType::kInt16 || parameter->element_count < 2) {
      cursor_.fail_at(parameter->data_offset, name + " should hold two int16 words (a 32-bit frame number)");
    }
    cursor_.seek(parameter->data_offset);
    const std::uint64_t low = numbers_.u16(cursor_);
    const std::uint64_t high = numbers_.u16(cursor_);
    return Located<std::uint64_t>{low | (high << 16), parameter->data_offset};
  }

  // Analog samples follow each frame's points; kata skips them but must know how many
  // there are: ANALOG:USED channels times the samples per channel per frame (ANALOG:RATE
  // / POINT:RATE, else header word 10). Without ANALOG:USED, header word 3 holds the total.
  std::uint64_t analog_values_per_frame(const Header& header, double point_rate_hz) {
    const auto channels = count("ANALOG:USED", 65535);
    if (!channels) return header.analog_values_per_frame;
    if (channels->value == 0) return 0;
    std::uint64_t samples_per_channel = header.analog_samples_per_channel;
    if (const auto analog_rate = number("ANALOG:RATE", false)) {
      const double ratio = analog_rate->value / point_rate_hz;
      const double whole = std::round(ratio);
      if (!std::isfinite(ratio) || whole < 1.0 || whole > static_cast<double>(kMaxAnalogSamplesPerChannel) ||
          std::fabs(ratio - whole) > 1e-3) {
        cursor_.fail_at(analog_rate->offset, "ANALOG:RATE " + format_number(analog_rate->value) +
                                                 " Hz is not a whole multiple (1 to 65535) of the point rate " +
                                                 format_number(point_rate_hz) + " Hz");
      }
      samples_per_channel = static_cast<std::uint64_t>(whole);
    }
    if (samples_per_channel == 0) {
      cursor_.fail_at(kHeaderAnalogSamplesPerChannel,
                      "ANALOG:USED is " + std::to_string(channels->value) +
                          " but neither ANALOG:RATE nor header word 10 gives the samples per frame");
    }
    return channels->value * samples_per_channel;
  }

  std::size_t data_section_offset(const Header& header) {
    const Located<std::uint64_t> block =
        count("POINT:DATA_START", 65535).value_or(Located<std::uint64_t>{header.data_start_block, kHeaderDataStart});
    const std::size_t parameter_block = parameter_start_ / kBlockBytes + 1;
    if (block.value <= parameter_block) {
      cursor_.fail_at(block.offset, "the data section is said to start at block " + std::to_string(block.value) +
                                        ", not after the parameter section at block " +
                                        std::to_string(parameter_block));
    }
    const std::size_t offset = (static_cast<std::size_t>(block.value) - 1) * kBlockBytes;
    if (offset > cursor_.size()) {
      cursor_.fail_at(block.offset, "the data section starts at block " + std::to_string(block.value) + " (byte " +
                                        std::to_string(offset) + "), beyond the end of the file (" +
                                        std::to_string(cursor_.size()) + " bytes)");
    }
    return offset;
  }

  // Before anything is allocated from the counts: the frames they describe must be in
  // the file.
  void check_data_fits(const PointData& data) {
    const std::uint64_t frame_bytes = (data.points * 4 + data.analog_values_per_frame) * data.bytes_per_value();
    const std::uint64_t available = cursor_.size() - data.data_offset;
    if (data.frames > available / frame_bytes) {
      cursor_.fail_at(data.data_offset, std::to_string(data.frames) + " frames of " + std::to_string(data.points) +
                                            " points and " + std::to_string(data.analog_values_per_frame) +
                                            " analog values (" + std::to_string(frame_bytes) + " bytes each, " +
                                            (data.float_storage ? "float" : "int16") + " storage) do not fit in the " +
                                            std::to_string(available) + " bytes from here to the end of the file");
    }
  }

  // POINT:LABELS holds at most 255 labels; further ones continue in LABELS2, LABELS3...
  // A missing or empty label gets a generated name, and a repeated one a "#n" suffix,
  // so that every marker can be found by name.
  std::vector<std::string> read_labels(std::size_t points) {
    std::vector<std::string> labels;
    for (std::size_t part = 1; labels.size() < points; ++part) {
      const Parameter* parameter = find(part == 1 ? "POINT:LABELS" : "POINT:LABELS" + std::to_string(part));
      if (parameter == nullptr) break;
      for (std::string& label : texts(*parameter, points - labels.size())) labels.push_back(std::move(label));
    }
    labels.resize(points);

    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (!labels[i].empty()) continue;
      char generated[24];
      std::snprintf(generated, sizeof generated, "M%03zu", i + 1);
      labels[i] = generated;
    }
    std::unordered_set<std::string> used;
    std::unordered_map<std::string, std::size_t> next_suffix;  // per repeated label, so renaming stays linear
    for (std::string& label : labels) {
      if (used.insert(label).second) continue;
      std::size_t& suffix = next_suffix.try_emplace(label, 2).first->second;
      std::string unique;
      do {
        unique = label + "#" + std::to_string(suffix++);
      } while (used.count(unique) != 0);
      used.insert(unique);
      label = std::move(unique);
    }
    return labels;
  }

  void read_frames(const PointData& data, Recording& recording) {
    const std::size_t analog_bytes = static_cast<std::size_t>(data.analog_values_per_frame) * data.bytes_per_value();
    std::vector<Vec3f> positions(data.points);
    std::vector<bool> valid(data.points);
    recording.reserve_frames(static_cast<std::size_t>(data.frames));
    cursor_.seek(data.data_offset);
    for (std::uint64_t frame = 0; frame < data.frames; ++frame) {
      for (std::size_t point = 0; point < data.points; ++point) {
        Vec3f p;
        if (data.float_storage) {
          for (int axis = 0; axis < 3; ++axis) p[axis] = numbers_.real(cursor_);
          valid[point] = float_residual_marks_valid(numbers_.real(cursor_));
        } else {
          for (int axis = 0; axis < 3; ++axis) p[axis] = static_cast<float>(numbers_.i16(cursor_)) * data.scale;
          valid[point] = numbers_.i16(cursor_) >= 0;
        }
        positions[point] = p * data.mm_per_unit;  // C3D is Z up like kata: no axis change
      }
      cursor_.skip(analog_bytes);
      recording.append_frame(positions, valid);
    }
  }

  std::string describe(const PointData& data) const {
    std::string notes = std::string(processor_name(numbers_.processor())) + " processor, " +
                        (data.float_storage ? "float" : "int16") + " storage";
    if (data.analog_values_per_frame > 0) {
      notes += ", " + std::to_string(data.analog_values_per_frame) + " analog values per frame skipped";
    }
    return notes;
  }

  ByteCursor cursor_;
  NumberFormat numbers_{Processor::kIntel};
  std::size_t parameter_start_ = 0;
  std::size_t parameter_end_ = 0;
  std::map<std::string, Parameter> parameters_;
};

}  // namespace

Recording parse_c3d(std::string_view bytes, const std::string& file) { return C3dParser(bytes, file).parse(); }

Recording read_c3d(const std::string& path) { return parse_c3d(read_file_bytes(path, kMaxInputFileBytes), path); }

}  // namespace kata
