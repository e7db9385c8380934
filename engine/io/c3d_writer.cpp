#include "engine/io/c3d_writer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

namespace kata {
namespace {

constexpr std::size_t kBlockBytes = 512;
constexpr std::size_t kLabelsPerParameter = 255;  // a dimension is one byte
constexpr std::size_t kMaxFramesInHeader = 65535;

// Residual words: a valid point seen by cameras 1-5 (high byte) with residual 2 (low
// byte), so that the reader is shown a non-zero positive word; -1 marks invalid.
constexpr std::int16_t kValidResidualWord = 0x1F02;
constexpr std::int16_t kInvalidResidualWord = -1;

// VAX F bits of v, in the IEEE-like order (sign, 8 exponent bits, 23 fraction bits):
// v = 0.1fff (binary) * 2^(exponent - 128). Values below the VAX range become zero.
std::uint32_t vax_f_bits(float v) {
  if (!std::isfinite(v)) throw std::invalid_argument("VAX F has no infinity or NaN");
  if (v == 0.0f) return 0;
  int exponent = 0;
  const double fraction = std::frexp(std::fabs(static_cast<double>(v)), &exponent);  // [0.5, 1)
  const int biased = exponent + 128;
  if (biased <= 0) return 0;
  if (biased > 255) throw std::invalid_argument("value beyond the VAX F range");
  const auto mantissa = static_cast<std::uint32_t>(std::ldexp(fraction * 2.0 - 1.0, 23));  // exact for a float
  return (v < 0.0f ? 0x80000000u : 0u) | (static_cast<std::uint32_t>(biased) << 23) | mantissa;
}

class Encoder {
 public:
  explicit Encoder(C3dProcessor processor) : processor_(processor) {}

  void u8(std::string& out, unsigned value) const { out.push_back(static_cast<char>(value & 0xFFu)); }
  void i8(std::string& out, int value) const { u8(out, static_cast<unsigned>(value)); }

  void u16(std::string& out, std::uint16_t value) const {
    if (processor_ == C3dProcessor::kMips) {
      u8(out, value >> 8);
      u8(out, value);
    } else {
      u8(out, value);
      u8(out, value >> 8);
    }
  }
  void i16(std::string& out, std::int16_t value) const { u16(out, static_cast<std::uint16_t>(value)); }

  void real(std::string& out, float value) const {
    switch (processor_) {
      case C3dProcessor::kIntel: u32_little(out, std::bit_cast<std::uint32_t>(value)); break;
      case C3dProcessor::kMips: {
        const auto bits = std::bit_cast<std::uint32_t>(value);
        for (int shift = 24; shift >= 0; shift -= 8) u8(out, bits >> shift);
        break;
      }
      case C3dProcessor::kDec: {
        // The word holding sign and exponent comes first; each word is little-endian.
        const std::uint32_t bits = vax_f_bits(value);
        u8(out, bits >> 16);
        u8(out, bits >> 24);
        u8(out, bits);
        u8(out, bits >> 8);
        break;
      }
    }
  }

 private:
  void u32_little(std::string& out, std::uint32_t bits) const {
    for (int shift = 0; shift < 32; shift += 8) u8(out, bits >> shift);
  }
  C3dProcessor processor_;
};

struct ParameterRecord {
  std::string group;
  std::string name;
  int group_id = 0;
  bool is_group = false;
  bool locked = false;
  int type = 0;  // -1 text, 1 byte, 2 int16, 4 float
  std::vector<std::uint8_t> dimensions;
  std::string data;  // encoded values
  std::string description;
};

class ParameterSectionBuilder {
 public:
  explicit ParameterSectionBuilder(const Encoder& encoder) : encoder_(encoder) {}

  int group(const std::string& name, const std::string& description) {
    const int id = static_cast<int>(group_ids_.size()) + 1;
    group_ids_[name] = id;
    ParameterRecord record;
    record.group = name;
    record.name = name;
    record.group_id = id;
    record.is_group = true;
    record.description = description;
    records_.push_back(record);
    return id;
  }

  void int16s(const std::string& group, const std::string& name, const std::vector<std::int16_t>& values, bool scalar,
              bool locked = false, const std::string& description = "") {
    ParameterRecord& record = add(group, name, 2, locked, description);
    if (!scalar) record.dimensions.push_back(dimension(values.size()));
    for (const std::int16_t v : values) encoder_.i16(record.data, v);
  }

  void reals(const std::string& group, const std::string& name, const std::vector<float>& values, bool scalar,
             bool locked = false, const std::string& description = "") {
    ParameterRecord& record = add(group, name, 4, locked, description);
    if (!scalar) record.dimensions.push_back(dimension(values.size()));
    for (const float v : values) encoder_.real(record.data, v);
  }

  // One string (dimensions [length]) or several (dimensions [length, count]), padded
  // with spaces to the longest.
  void texts(const std::string& group, const std::string& name, const std::vector<std::string>& values, bool single,
             const std::string& description = "") {
    ParameterRecord& record = add(group, name, -1, false, description);
    std::size_t length = 1;
    for (const std::string& v : values) length = std::max(length, v.size());
    record.dimensions.push_back(dimension(length));
    if (!single) record.dimensions.push_back(dimension(values.size()));
    for (const std::string& v : values) record.data += v + std::string(length - v.size(), ' ');
  }

  // The section as it starts at file offset `offset`, padded to whole blocks, and where
  // each parameter landed.
  std::string build(std::size_t offset, C3dProcessor processor, std::map<std::string, C3dParameterLocation>& where) {
    std::string section;
    encoder_.u8(section, 1);     // by convention the first parameter block
    encoder_.u8(section, 0x50);  // and the C3D key, as in the header
    encoder_.u8(section, 0);     // block count, set below
    encoder_.u8(section, static_cast<unsigned>(processor));
    for (const ParameterRecord& record : records_) {
      C3dParameterLocation location;
      location.record = offset + section.size();
      const int length = static_cast<int>(record.name.size());
      encoder_.i8(section, record.locked ? -length : length);
      encoder_.i8(section, record.is_group ? -record.group_id : record.group_id);
      section += record.name;
      const std::size_t link_at = section.size();
      location.link = offset + link_at;
      section += std::string(2, '\0');
      if (!record.is_group) {
        location.type = offset + section.size();
        encoder_.i8(section, record.type);
        encoder_.u8(section, static_cast<unsigned>(record.dimensions.size()));
        for (const std::uint8_t d : record.dimensions) encoder_.u8(section, d);
        location.data = offset + section.size();
        section += record.data;
      }
      encoder_.u8(section, static_cast<unsigned>(record.description.size()));
      section += record.description;
      std::string link;
      encoder_.i16(link, static_cast<std::int16_t>(section.size() - link_at));
      section.replace(link_at, 2, link);
      if (!record.is_group) where[record.group + ":" + record.name] = location;
    }
    section += std::string(2, '\0');  // a record of name length 0 ends the chain
    section.resize((section.size() + kBlockBytes - 1) / kBlockBytes * kBlockBytes, '\0');
    if (section.size() / kBlockBytes > 255) throw std::invalid_argument("parameter section beyond 255 blocks");
    section[2] = static_cast<char>(section.size() / kBlockBytes);
    return section;
  }

 private:
  ParameterRecord& add(const std::string& group, const std::string& name, int type, bool locked,
                       const std::string& description) {
    ParameterRecord record;
    record.group = group;
    record.name = name;
    record.group_id = group_ids_.at(group);
    record.locked = locked;
    record.type = type;
    record.description = description;
    records_.push_back(record);
    return records_.back();
  }

  static std::uint8_t dimension(std::size_t size) {
    if (size > 255) throw std::invalid_argument("a C3D parameter dimension is at most 255");
    return static_cast<std::uint8_t>(size);
  }

  const Encoder& encoder_;
  std::map<std::string, int> group_ids_;
  std::vector<ParameterRecord> records_;
};

float mm_per_unit(const std::string& units) {
  if (units == "mm") return 1.0f;
  if (units == "cm") return 10.0f;
  if (units == "m") return 1000.0f;
  throw std::invalid_argument("C3D writer: unsupported units '" + units + "'");
}

void check_shape(const C3dContent& content) {
  if (content.valid.size() != content.positions_mm.size()) {
    throw std::invalid_argument("C3D writer: positions and validity differ in frame count");
  }
  for (std::size_t f = 0; f < content.positions_mm.size(); ++f) {
    if (content.positions_mm[f].size() != content.labels.size() || content.valid[f].size() != content.labels.size()) {
      throw std::invalid_argument("C3D writer: frame " + std::to_string(f) + " does not have one sample per label");
    }
  }
}

// Analog samples: a pattern that differs per frame, sample and channel, so that a
// reader that does not skip them exactly reads wrong positions.
std::int16_t analog_value(std::size_t frame, std::size_t sample, std::size_t channel) {
  return static_cast<std::int16_t>(static_cast<int>((frame * 7 + sample * 3 + channel * 11) % 2000) - 1000);
}

}  // namespace

C3dFile write_c3d(const C3dContent& content, const C3dWriteOptions& options) {
  check_shape(content);
  const Encoder encoder(options.processor);
  const std::size_t points = content.labels.size();
  const std::size_t frames = content.positions_mm.size();
  const std::size_t analog_values = options.analog_channels * options.analog_samples_per_channel;
  const float unit_mm = mm_per_unit(options.units);
  const bool float_storage = options.storage == C3dStorage::kFloat;

  float magnitude = options.int16_scale;
  if (magnitude <= 0.0f) {
    float largest = 0.0f;
    for (const auto& frame : content.positions_mm) {
      for (const Vec3f& p : frame) largest = std::max(largest, p.cwiseAbs().maxCoeff() / unit_mm);
    }
    magnitude = largest > 0.0f ? largest / 32000.0f : 1.0f;
  }
  // The sign of POINT:SCALE selects the storage; in float storage its magnitude only
  // scales residuals, but the user guide asks for a real value all the same.
  const float scale = float_storage ? -magnitude : magnitude;

  ParameterSectionBuilder parameters(encoder);
  parameters.group("MANUFACTURER", "Who wrote the file");
  parameters.texts("MANUFACTURER", "COMPANY", {"kata"}, true, "test fixture writer");
  parameters.texts("MANUFACTURER", "SOFTWARE", {"kata"}, true);

  parameters.group("POINT", "3-D point parameters");
  parameters.int16s("POINT", "USED", {static_cast<std::int16_t>(points)}, true, true, "Number of 3-D points");
  const bool long_count = frames > kMaxFramesInHeader;
  if (long_count && options.long_frame_count == C3dLongFrameCount::kFloatPointFrames) {
    parameters.reals("POINT", "FRAMES", {static_cast<float>(frames)}, true, true);
  } else {
    const std::size_t stored = std::min(frames, kMaxFramesInHeader);
    parameters.int16s("POINT", "FRAMES", {static_cast<std::int16_t>(static_cast<std::uint16_t>(stored))}, true, true);
  }
  if (long_count && options.long_frame_count == C3dLongFrameCount::kPointLongFrames) {
    parameters.reals("POINT", "LONG_FRAMES", {static_cast<float>(frames)}, true);
  }
  // The data start block depends on the size of this section: written as 0, set below.
  parameters.int16s("POINT", "DATA_START", {0}, true, true);
  parameters.reals("POINT", "SCALE", {scale}, true, true, "3-D scale factor");
  parameters.reals("POINT", "RATE", {static_cast<float>(content.rate_hz)}, true, true, "3-D frame rate in Hz");
  parameters.texts("POINT", "UNITS", {options.units}, true);
  const std::size_t labels_written = std::min(options.labels_written, points);
  for (std::size_t first = 0, part = 1; first < labels_written; first += kLabelsPerParameter, ++part) {
    const std::size_t last = std::min(first + kLabelsPerParameter, labels_written);
    const std::vector<std::string> chunk(content.labels.begin() + static_cast<std::ptrdiff_t>(first),
                                         content.labels.begin() + static_cast<std::ptrdiff_t>(last));
    parameters.texts("POINT", part == 1 ? "LABELS" : "LABELS" + std::to_string(part), chunk, false);
  }

  if (options.analog_channels > 0) {
    parameters.group("ANALOG", "Analog data parameters");
    parameters.int16s("ANALOG", "USED", {static_cast<std::int16_t>(options.analog_channels)}, true, true);
    parameters.reals("ANALOG", "RATE",
                     {static_cast<float>(content.rate_hz * static_cast<double>(options.analog_samples_per_channel))},
                     true, true);
    std::vector<std::string> labels;
    for (std::size_t c = 0; c < options.analog_channels; ++c) labels.push_back("CH" + std::to_string(c + 1));
    parameters.texts("ANALOG", "LABELS", labels, false);
    parameters.reals("ANALOG", "SCALE", std::vector<float>(options.analog_channels, 0.01f), false);
    parameters.int16s("ANALOG", "OFFSET", std::vector<std::int16_t>(options.analog_channels, 0), false);
  }

  if (long_count && options.long_frame_count == C3dLongFrameCount::kTrialFields) {
    parameters.group("TRIAL", "Frame range as 32-bit field numbers");
    parameters.int16s("TRIAL", "ACTUAL_START_FIELD", {1, 0}, false);
    parameters.int16s("TRIAL", "ACTUAL_END_FIELD",
                      {static_cast<std::int16_t>(frames & 0xFFFFu), static_cast<std::int16_t>(frames >> 16)}, false);
  }

  C3dFile file;
  file.scale = scale;
  file.parameter_offset = kBlockBytes;
  const std::string section = parameters.build(file.parameter_offset, options.processor, file.parameters);
  const std::size_t data_start_block = 2 + section.size() / kBlockBytes;
  if (data_start_block > 65535) throw std::invalid_argument("C3D writer: data start beyond block 65535");

  std::string header;
  encoder.u8(header, 2);  // the parameter section's block
  encoder.u8(header, 0x50);
  encoder.u16(header, static_cast<std::uint16_t>(points));
  encoder.u16(header, static_cast<std::uint16_t>(analog_values));
  encoder.u16(header, 1);                                                                 // first frame
  encoder.u16(header, static_cast<std::uint16_t>(std::min(frames, kMaxFramesInHeader)));  // last frame
  encoder.u16(header, 0);                                                                 // maximum interpolation gap
  encoder.real(header, scale);
  encoder.u16(header, static_cast<std::uint16_t>(data_start_block));
  encoder.u16(header, static_cast<std::uint16_t>(options.analog_samples_per_channel));
  encoder.real(header, static_cast<float>(content.rate_hz));
  header.resize(kBlockBytes, '\0');

  file.bytes = header + section;
  std::string data_start;
  encoder.u16(data_start, static_cast<std::uint16_t>(data_start_block));
  file.bytes.replace(file.parameters.at("POINT:DATA_START").data, 2, data_start);

  file.data_offset = file.bytes.size();
  std::string& out = file.bytes;
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t m = 0; m < points; ++m) {
      const bool valid = content.valid[f][m];
      const Vec3f p = valid ? Vec3f(content.positions_mm[f][m] / unit_mm) : Vec3f::Zero();
      const std::int16_t residual = valid ? kValidResidualWord : kInvalidResidualWord;
      if (float_storage) {
        for (int axis = 0; axis < 3; ++axis) encoder.real(out, p[axis]);
        encoder.real(out, static_cast<float>(residual));
      } else {
        for (int axis = 0; axis < 3; ++axis) {
          const long steps = std::lround(p[axis] / scale);
          if (steps < -32768 || steps > 32767) throw std::invalid_argument("C3D writer: coordinate beyond int16 scale");
          encoder.i16(out, static_cast<std::int16_t>(steps));
        }
        encoder.i16(out, residual);
      }
    }
    for (std::size_t s = 0; s < options.analog_samples_per_channel && options.analog_channels > 0; ++s) {
      for (std::size_t c = 0; c < options.analog_channels; ++c) {
        const std::int16_t value = analog_value(f, s, c);
        if (float_storage) {
          encoder.real(out, static_cast<float>(value));
        } else {
          encoder.i16(out, value);
        }
      }
    }
  }
  file.data_end = out.size();
  out.resize((out.size() + kBlockBytes - 1) / kBlockBytes * kBlockBytes, '\0');  // the user guide pads the last block
  return file;
}

C3dContent c3d_content(const Recording& recording) {
  C3dContent content;
  content.labels = recording.layout().labels;
  content.rate_hz = recording.rate_hz();
  for (std::size_t f = 0; f < recording.frame_count(); ++f) {
    std::vector<Vec3f> positions;
    std::vector<bool> valid;
    for (std::size_t m = 0; m < recording.marker_count(); ++m) {
      positions.push_back(recording.position(f, m));
      valid.push_back(recording.valid(f, m));
    }
    content.positions_mm.push_back(std::move(positions));
    content.valid.push_back(std::move(valid));
  }
  return content;
}

std::string format_c3d(const Recording& recording) { return write_c3d(c3d_content(recording)).bytes; }

}  // namespace kata
