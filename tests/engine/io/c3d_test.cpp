// C3D reader on fixtures from engine/io/c3d_writer: every processor type and
// storage, analog skipping, residuals, units, long label lists and frame counts, and
// malformed files, each of which must be refused with an InputError naming the byte.
#include "engine/io/c3d.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "engine/io/c3d_writer.hpp"
#include "engine/io/input_error.hpp"

namespace {

using kata::C3dContent;
using kata::C3dFile;
using kata::C3dLongFrameCount;
using kata::C3dProcessor;
using kata::C3dStorage;
using kata::C3dWriteOptions;
using kata::Vec3f;
using kata::write_c3d;

// Deterministic moving markers: marker m in frame f at a distinct position within
// +-2 m, every `invalid_every`-th sample (counting frame-major) invalid (0: none).
C3dContent moving_markers(std::size_t markers, std::size_t frames, std::size_t invalid_every = 0) {
  C3dContent content;
  for (std::size_t m = 0; m < markers; ++m) content.labels.push_back("MK" + std::to_string(m + 1));
  for (std::size_t f = 0; f < frames; ++f) {
    std::vector<Vec3f> positions;
    std::vector<bool> valid;
    for (std::size_t m = 0; m < markers; ++m) {
      const auto fm = static_cast<float>(m % 50);
      const auto ft = static_cast<float>(f % 1000);
      positions.emplace_back(-1800.0f + 61.5f * fm + 0.25f * ft,
                             1200.0f - 47.25f * static_cast<float>(m % 40) - 0.5f * static_cast<float>(f % 200),
                             50.0f + 23.125f * static_cast<float>(m % 70) + 10.0f * std::sin(0.1f * ft));
      const std::size_t sample = f * markers + m;
      valid.push_back(invalid_every == 0 || sample % invalid_every != invalid_every - 1);
    }
    content.positions_mm.push_back(std::move(positions));
    content.valid.push_back(std::move(valid));
  }
  return content;
}

using kata::InputError;
using kata::Recording;

const std::string kFile = "fixture.c3d";

Recording parse(const std::string& bytes) { return kata::parse_c3d(bytes, kFile); }

// Little-endian patches, for fixtures written with the Intel processor type.
void put_u16(std::string& bytes, std::size_t at, std::uint16_t value) {
  bytes[at] = static_cast<char>(value & 0xFF);
  bytes[at + 1] = static_cast<char>(value >> 8);
}
void put_i16(std::string& bytes, std::size_t at, std::int16_t value) {
  put_u16(bytes, at, static_cast<std::uint16_t>(value));
}
void put_f32(std::string& bytes, std::size_t at, float value) {
  const auto bits = std::bit_cast<std::uint32_t>(value);
  for (std::size_t i = 0; i < 4; ++i) bytes[at + i] = static_cast<char>((bits >> (8 * i)) & 0xFF);
}
float get_f32(const std::string& bytes, std::size_t at) {
  std::uint32_t bits = 0;
  for (std::size_t i = 0; i < 4; ++i)
    bits |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(bytes[at + i])) << (8 * i);
  return std::bit_cast<float>(bits);
}

// Overwrites a parameter's name with another of the same length, so that the reader no
// longer finds it under its own name (tests of what happens when it is absent).
void rename_parameter(C3dFile& file, const std::string& parameter, const std::string& new_name) {
  const std::size_t record = file.parameters.at(parameter).record;
  const std::size_t length =
      static_cast<std::size_t>(std::abs(static_cast<int>(static_cast<std::int8_t>(file.bytes[record]))));
  ASSERT_EQ(length, new_name.size()) << parameter;
  file.bytes.replace(record + 2, length, new_name);
}

// Expects parse(bytes) to throw an InputError at `byte` whose message names the file,
// the byte and contains every fragment.
void expect_rejected(const std::string& bytes, std::size_t byte, std::initializer_list<std::string> fragments) {
  try {
    parse(bytes);
    ADD_FAILURE() << "accepted; expected an InputError at byte " << byte;
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_EQ(error.file(), kFile);
    EXPECT_EQ(error.where(), InputError::Where::kByte) << message;
    EXPECT_EQ(error.position(), byte) << message;
    EXPECT_NE(message.find(kFile + ": byte " + std::to_string(byte) + ": "), std::string::npos) << message;
    for (const std::string& fragment : fragments) {
      EXPECT_NE(message.find(fragment), std::string::npos) << "'" << fragment << "' missing from: " << message;
    }
  }
}

std::size_t invalid_count(const C3dContent& content) {
  std::size_t count = 0;
  for (const auto& frame : content.valid) {
    for (const bool v : frame) count += v ? 0 : 1;
  }
  return count;
}

// A small fixture with everything a malformed-input test may want to corrupt.
C3dFile small_fixture(C3dStorage storage = C3dStorage::kFloat) {
  C3dWriteOptions options;
  options.storage = storage;
  options.int16_scale = 0.1f;
  options.analog_channels = 2;
  options.analog_samples_per_channel = 2;
  return write_c3d(moving_markers(4, 6, 5), options);
}

const char* processor_name(C3dProcessor processor) {
  switch (processor) {
    case C3dProcessor::kIntel: return "Intel";
    case C3dProcessor::kDec: return "DEC";
    case C3dProcessor::kMips: return "MIPS";
  }
  return "?";
}

// --- round trips -------------------------------------------------------------------

using RoundTripCase = std::tuple<C3dProcessor, C3dStorage, std::size_t /*analog channels*/>;

class C3dRoundTrip : public ::testing::TestWithParam<RoundTripCase> {};

TEST_P(C3dRoundTrip, LabelsRatePositionsAndValiditySurvive) {
  const auto [processor, storage, analog_channels] = GetParam();
  const C3dContent content = moving_markers(5, 40, 7);
  C3dWriteOptions options;
  options.processor = processor;
  options.storage = storage;
  options.int16_scale = 0.1f;  // mm per step: +-3276 mm, resolution 0.1 mm
  options.analog_channels = analog_channels;
  options.analog_samples_per_channel = 3;
  const Recording recording = parse(write_c3d(content, options).bytes);

  EXPECT_EQ(recording.layout().labels, content.labels);
  EXPECT_DOUBLE_EQ(recording.rate_hz(), 120.0);
  ASSERT_EQ(recording.frame_count(), 40u);
  ASSERT_EQ(recording.marker_count(), 5u);
  EXPECT_EQ(recording.source.format, "c3d");
  EXPECT_EQ(recording.source.path, kFile);
  EXPECT_EQ(recording.source.units, "mm");
  EXPECT_EQ(recording.source.up_axis, kata::UpAxis::Z);
  EXPECT_NE(recording.source.notes.find(processor_name(processor)), std::string::npos) << recording.source.notes;
  EXPECT_EQ(recording.invalid_sample_count(), invalid_count(content));
  ASSERT_GT(invalid_count(content), 0u);

  for (std::size_t f = 0; f < 40; ++f) {
    for (std::size_t m = 0; m < 5; ++m) {
      ASSERT_EQ(recording.valid(f, m), content.valid[f][m]) << "frame " << f << " marker " << m;
      if (!content.valid[f][m]) continue;
      const Vec3f& expected = content.positions_mm[f][m];
      const Vec3f& actual = recording.position(f, m);
      if (storage == C3dStorage::kFloat) {
        // Every processor's float format holds a float's 24-bit mantissa: exact.
        ASSERT_EQ(actual, expected) << "frame " << f << " marker " << m;
      } else {
        ASSERT_LE((actual - expected).cwiseAbs().maxCoeff(), 0.05f + 1e-3f) << "frame " << f << " marker " << m;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllStorageVariants, C3dRoundTrip,
    ::testing::Combine(::testing::Values(C3dProcessor::kIntel, C3dProcessor::kDec, C3dProcessor::kMips),
                       ::testing::Values(C3dStorage::kFloat, C3dStorage::kInt16), ::testing::Values(0u, 4u)),
    [](const ::testing::TestParamInfo<RoundTripCase>& info) {
      return std::string(processor_name(std::get<0>(info.param))) +
             (std::get<1>(info.param) == C3dStorage::kFloat ? "Float" : "Int16") +
             (std::get<2>(info.param) > 0 ? "WithAnalog" : "");
    });

// The writer and reader could agree on a wrong convention; these are the byte patterns
// of the user guide's three processor types, worked out by hand.
TEST(C3dReader, StoredBytesFollowEachProcessorConvention) {
  C3dContent content;
  content.labels = {"P"};
  content.positions_mm = {{Vec3f(1.0f, -2.0f, 0.5f)}};
  content.valid = {{true}};
  const struct {
    C3dProcessor processor;
    std::string point_count;  // header word 2
    std::string coordinates;  // 1.0, -2.0, 0.5
  } cases[] = {
      {C3dProcessor::kIntel, {'\x01', '\x00'}, std::string("\x00\x00\x80\x3F\x00\x00\x00\xC0\x00\x00\x00\x3F", 12)},
      {C3dProcessor::kMips, {'\x00', '\x01'}, std::string("\x3F\x80\x00\x00\xC0\x00\x00\x00\x3F\x00\x00\x00", 12)},
      // VAX F: sign/exponent word first, each word little-endian, exponent bias 128 with
      // a 0.1f mantissa (1.0 = 0.5 * 2^1 -> exponent 129).
      {C3dProcessor::kDec, {'\x01', '\x00'}, std::string("\x80\x40\x00\x00\x00\xC1\x00\x00\x00\x40\x00\x00", 12)},
  };
  for (const auto& c : cases) {
    C3dWriteOptions options;
    options.processor = c.processor;
    const C3dFile file = write_c3d(content, options);
    EXPECT_EQ(file.bytes.substr(2, 2), c.point_count) << processor_name(c.processor);
    EXPECT_EQ(static_cast<unsigned char>(file.bytes[file.parameter_offset + 3]), static_cast<unsigned>(c.processor));
    EXPECT_EQ(file.bytes.substr(file.data_offset, 12), c.coordinates) << processor_name(c.processor);
    const Recording recording = parse(file.bytes);
    EXPECT_EQ(recording.position(0, 0), Vec3f(1.0f, -2.0f, 0.5f)) << processor_name(c.processor);
  }
}

TEST(C3dReader, DecZeroAndExtremeFloatsConvert) {
  C3dContent content;
  content.labels = {"ZERO", "TINY", "NEG"};
  content.positions_mm = {
      {Vec3f(0.0f, 0.0f, 0.0f), Vec3f(1e-20f, -3.0e-30f, 99999.0f), Vec3f(-0.001f, -1234.5f, -7.25f)}};
  content.valid = {{true, true, true}};
  C3dWriteOptions options;
  options.processor = C3dProcessor::kDec;
  const C3dFile file = write_c3d(content, options);
  EXPECT_EQ(file.bytes.substr(file.data_offset, 12), std::string(12, '\0')) << "VAX zero is all zero bits";
  const Recording recording = parse(file.bytes);
  for (std::size_t m = 0; m < 3; ++m) {
    EXPECT_TRUE(recording.valid(0, m)) << m;
    EXPECT_EQ(recording.position(0, m), content.positions_mm[0][m]) << content.labels[m];
  }
}

// A VAX word with exponent 0 and the sign set is a "reserved operand": not a number.
TEST(C3dReader, DecReservedOperandMakesTheMarkerInvalid) {
  C3dWriteOptions options;
  options.processor = C3dProcessor::kDec;
  C3dFile file = write_c3d(moving_markers(2, 3), options);
  const std::size_t x_of_marker_1_frame_1 = file.data_offset + 2 * 16 + 16;
  file.bytes.replace(x_of_marker_1_frame_1, 4, std::string("\x00\x80\x00\x00", 4));
  const Recording recording = parse(file.bytes);
  EXPECT_FALSE(recording.valid(1, 1));
  EXPECT_EQ(recording.invalid_sample_count(), 1u);
}

// --- analog channels ---------------------------------------------------------------

TEST(C3dReader, AnalogSamplesAreSkippedAtEveryRateRatio) {
  for (const std::size_t samples : {1u, 2u, 10u}) {
    const C3dContent content = moving_markers(3, 12);
    C3dWriteOptions options;
    options.processor = C3dProcessor::kMips;
    options.analog_channels = 7;
    options.analog_samples_per_channel = samples;
    const Recording recording = parse(write_c3d(content, options).bytes);
    ASSERT_EQ(recording.frame_count(), 12u);
    EXPECT_EQ(recording.invalid_sample_count(), 0u);
    EXPECT_EQ(recording.position(11, 2), content.positions_mm[11][2]) << samples << " samples per channel";
    EXPECT_NE(recording.source.notes.find(std::to_string(7 * samples) + " analog values per frame skipped"),
              std::string::npos)
        << recording.source.notes;
  }
}

TEST(C3dReader, AnalogCountComesFromTheHeaderWithoutAnalogUsed) {
  const C3dContent content = moving_markers(3, 12);
  C3dWriteOptions options;
  options.analog_channels = 3;
  options.analog_samples_per_channel = 4;
  C3dFile file = write_c3d(content, options);
  rename_parameter(file, "ANALOG:USED", "USEX");
  const Recording recording = parse(file.bytes);
  EXPECT_EQ(recording.position(11, 2), content.positions_mm[11][2]);
  EXPECT_NE(recording.source.notes.find("12 analog values"), std::string::npos) << recording.source.notes;
}

// The parameters describe the data; the header words are copies that some writers
// leave stale.
TEST(C3dReader, AnalogParametersTakePrecedenceOverTheHeader) {
  const C3dContent content = moving_markers(3, 12);
  C3dWriteOptions options;
  options.analog_channels = 3;
  options.analog_samples_per_channel = 4;
  C3dFile file = write_c3d(content, options);
  put_u16(file.bytes, 4, 0);   // header word 3: total analog values per frame
  put_u16(file.bytes, 18, 1);  // header word 10: samples per channel
  const Recording recording = parse(file.bytes);
  EXPECT_EQ(recording.position(11, 2), content.positions_mm[11][2]);
}

TEST(C3dReader, AnalogSamplesPerFrameComeFromHeaderWordTenWithoutAnalogRate) {
  const C3dContent content = moving_markers(3, 12);
  C3dWriteOptions options;
  options.storage = C3dStorage::kInt16;
  options.analog_channels = 3;
  options.analog_samples_per_channel = 4;
  C3dFile file = write_c3d(content, options);
  rename_parameter(file, "ANALOG:RATE", "RATX");
  const Recording recording = parse(file.bytes);
  EXPECT_LE((recording.position(11, 2) - content.positions_mm[11][2]).cwiseAbs().maxCoeff(), 0.1f);
}

TEST(C3dReader, AnalogRateThatIsNoWholeMultipleOfThePointRateIsRejected) {
  C3dFile file = small_fixture();
  const std::size_t rate = file.parameters.at("ANALOG:RATE").data;
  put_f32(file.bytes, rate, 1000.0f);  // 1000 / 120 analog samples per frame
  expect_rejected(file.bytes, rate, {"ANALOG:RATE 1000 Hz", "whole multiple", "120 Hz"});
}

// --- residuals -----------------------------------------------------------------------

TEST(C3dReader, NegativeResidualMarksTheSampleInvalidInBothStorages) {
  for (const C3dStorage storage : {C3dStorage::kFloat, C3dStorage::kInt16}) {
    C3dContent content = moving_markers(3, 4);
    content.valid[2][1] = false;
    content.valid[3][0] = false;
    const Recording recording = parse(write_c3d(content, {.storage = storage}).bytes);
    EXPECT_EQ(recording.invalid_sample_count(), 2u);
    EXPECT_FALSE(recording.valid(2, 1));
    EXPECT_FALSE(recording.valid(3, 0));
    EXPECT_TRUE(recording.valid(2, 0));
    EXPECT_EQ(recording.position(2, 1), Vec3f::Zero());
  }
}

// Word 4 of a float point is the residual word converted to float: 40000 is the word
// 0x9C40, negative as a signed 16-bit value, hence invalid; NaN is no word at all.
TEST(C3dReader, FloatResidualIsReadAsASignedWord) {
  const struct {
    float residual;
    bool valid;
  } cases[] = {{0.0f, true},
               {32767.0f, true},
               {7938.0f, true},
               {40000.0f, false},
               {-1.0f, false},
               {-32768.0f, false},
               {std::numeric_limits<float>::quiet_NaN(), false},
               {1e30f, false}};
  for (const auto& c : cases) {
    C3dFile file = write_c3d(moving_markers(1, 1));
    put_f32(file.bytes, file.data_offset + 12, c.residual);
    EXPECT_EQ(parse(file.bytes).valid(0, 0), c.valid) << "residual " << c.residual;
  }
}

// --- units ---------------------------------------------------------------------------

TEST(C3dReader, MetresAreConvertedToMillimetres) {
  C3dContent content;
  content.labels = {"A"};
  content.positions_mm = {{Vec3f(1500.0f, -250.0f, 975.5f)}};
  content.valid = {{true}};
  const C3dFile file = write_c3d(content, {.units = "m"});
  EXPECT_FLOAT_EQ(get_f32(file.bytes, file.data_offset), 1.5f) << "the file stores metres";
  const Recording recording = parse(file.bytes);
  EXPECT_EQ(recording.source.units, "m");
  EXPECT_LE((recording.position(0, 0) - content.positions_mm[0][0]).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(C3dReader, CentimetresInIntegerStorageAreConvertedToMillimetres) {
  const C3dContent content = moving_markers(4, 10);
  const C3dFile file = write_c3d(content, {.processor = C3dProcessor::kDec,
                                           .storage = C3dStorage::kInt16,
                                           .units = "cm",
                                           .int16_scale = 0.01f});  // 0.1 mm steps
  const Recording recording = parse(file.bytes);
  EXPECT_EQ(recording.source.units, "cm");
  for (std::size_t m = 0; m < 4; ++m) {
    EXPECT_LE((recording.position(9, m) - content.positions_mm[9][m]).cwiseAbs().maxCoeff(), 0.051f) << m;
  }
}

TEST(C3dReader, MissingUnitsMeanMillimetres) {
  const C3dContent content = moving_markers(2, 2);
  C3dFile file = write_c3d(content);
  rename_parameter(file, "POINT:UNITS", "UNITZ");
  const Recording recording = parse(file.bytes);
  EXPECT_EQ(recording.source.units, "mm");
  EXPECT_EQ(recording.position(1, 1), content.positions_mm[1][1]);
}

TEST(C3dReader, UnknownUnitsAreRejected) {
  C3dFile file = small_fixture();
  const std::size_t units = file.parameters.at("POINT:UNITS").data;
  file.bytes.replace(units, 2, "in");
  expect_rejected(file.bytes, units, {"POINT:UNITS is 'in'", "mm, cm and m"});
}

// --- labels --------------------------------------------------------------------------

TEST(C3dReader, MoreThan255LabelsContinueInLabels2AndLabels3) {
  for (const std::size_t markers : {256u, 300u, 600u}) {
    const C3dContent content = moving_markers(markers, 2);
    const C3dFile file = write_c3d(content, {.storage = C3dStorage::kInt16});
    ASSERT_EQ(file.parameters.count("POINT:LABELS2"), 1u);
    EXPECT_EQ(file.parameters.count("POINT:LABELS3"), markers > 510 ? 1u : 0u);
    const Recording recording = parse(file.bytes);
    ASSERT_EQ(recording.marker_count(), markers);
    EXPECT_EQ(recording.layout().labels, content.labels);
    EXPECT_EQ(recording.layout().index_of("MK" + std::to_string(markers)), static_cast<int>(markers - 1));
    EXPECT_LE((recording.position(1, markers - 1) - content.positions_mm[1][markers - 1]).cwiseAbs().maxCoeff(), 0.05f);
  }
}

TEST(C3dReader, LabelsAreTrimmedGeneratedWhenMissingAndMadeUnique) {
  C3dContent content = moving_markers(9, 1);
  content.labels = {"LFHD  ", "", "LFHD", "R FHD", "LFHD", "A#2", "A", "A", "never written"};
  C3dWriteOptions options;
  options.labels_written = 8;
  const Recording recording = parse(write_c3d(content, options).bytes);
  // The second "A" cannot be "A#2", which a marker already has.
  const std::vector<std::string> expected = {"LFHD", "M002", "LFHD#2", "R FHD", "LFHD#3", "A#2", "A", "A#3", "M009"};
  EXPECT_EQ(recording.layout().labels, expected);
}

TEST(C3dReader, AllLabelsAreGeneratedWithoutPointLabels) {
  C3dContent content = moving_markers(3, 1);
  C3dWriteOptions options;
  options.labels_written = 0;
  const C3dFile file = write_c3d(content, options);
  ASSERT_EQ(file.parameters.count("POINT:LABELS"), 0u);
  const Recording recording = parse(file.bytes);
  EXPECT_EQ(recording.layout().labels, (std::vector<std::string>{"M001", "M002", "M003"}));
}

// --- frame counts --------------------------------------------------------------------

TEST(C3dReader, FrameCountsAbove65535AreReadFromWhereverTheyAreStored) {
  const C3dContent content = moving_markers(1, 70000);
  for (const C3dLongFrameCount storage :
       {C3dLongFrameCount::kFloatPointFrames, C3dLongFrameCount::kPointLongFrames, C3dLongFrameCount::kTrialFields}) {
    const C3dFile file = write_c3d(content, {.long_frame_count = storage});
    const Recording recording = parse(file.bytes);
    ASSERT_EQ(recording.frame_count(), 70000u) << static_cast<int>(storage);
    EXPECT_EQ(recording.position(69999, 0), content.positions_mm[69999][0]);
  }
}

TEST(C3dReader, HeaderFrameRangeIsUsedWithoutPointFrames) {
  const C3dContent content = moving_markers(2, 9);
  C3dFile file = write_c3d(content);
  rename_parameter(file, "POINT:FRAMES", "FRAMEZ");
  EXPECT_EQ(parse(file.bytes).frame_count(), 9u);
  put_u16(file.bytes, 6, 101);  // first frame
  put_u16(file.bytes, 8, 103);  // last frame
  EXPECT_EQ(parse(file.bytes).frame_count(), 3u);
  put_u16(file.bytes, 8, 99);
  expect_rejected(file.bytes, 8, {"last frame 99 is before its first frame 101"});
}

TEST(C3dReader, FrameCountThatIsNoWholeNumberOrAbsurdIsRejected) {
  C3dFile file = write_c3d(moving_markers(1, 70000));
  const std::size_t frames = file.parameters.at("POINT:FRAMES").data;  // a float above 65535
  put_f32(file.bytes, frames, 1.5f);
  expect_rejected(file.bytes, frames, {"POINT:FRAMES is 1.5", "whole number"});
  put_f32(file.bytes, frames, 1e12f);
  expect_rejected(file.bytes, frames, {"POINT:FRAMES", "at most 2147483648"});
  put_f32(file.bytes, frames, 2e9f);
  expect_rejected(file.bytes, file.data_offset, {"2000000000 frames", "do not fit"});
}

// --- the parameter chain -------------------------------------------------------------

TEST(C3dReader, ParameterChainEndingEarlyFallsBackToTheHeader) {
  const C3dContent content = moving_markers(3, 5);
  for (const std::int16_t link : {std::int16_t{0}, std::int16_t{32767}}) {
    C3dFile file = write_c3d(content);
    // The record before the POINT group: a zero link ends the chain, a long one leaves
    // the section. Either way the POINT parameters are not seen.
    put_i16(file.bytes, file.parameters.at("MANUFACTURER:SOFTWARE").link, link);
    const Recording recording = parse(file.bytes);
    EXPECT_EQ(recording.layout().labels, (std::vector<std::string>{"M001", "M002", "M003"})) << link;
    EXPECT_DOUBLE_EQ(recording.rate_hz(), 120.0);
    ASSERT_EQ(recording.frame_count(), 5u);
    EXPECT_EQ(recording.position(4, 2), content.positions_mm[4][2]);
  }
}

TEST(C3dReader, ParameterChainPointingBackwardsIsRejected) {
  C3dFile file = small_fixture();
  const auto& used = file.parameters.at("POINT:USED");
  // Back to the record itself (a loop of one), and further back.
  for (const std::size_t target : {used.record, file.parameter_offset + 4}) {
    const auto link = static_cast<std::int16_t>(static_cast<long>(target) - static_cast<long>(used.link));
    put_i16(file.bytes, used.link, link);
    expect_rejected(file.bytes, used.link, {"parameter chain points backwards", "to byte " + std::to_string(target)});
  }
}

TEST(C3dReader, ParameterDataBeyondTheEndOfTheFileIsRejected) {
  C3dFile file = small_fixture();
  const auto& labels = file.parameters.at("POINT:LABELS");
  file.bytes.resize(labels.data + 40);
  file.bytes[labels.type + 2] = '\xFF';  // 255 labels
  file.bytes[labels.type + 3] = '\xFF';  // of 255 characters
  expect_rejected(file.bytes, labels.data, {"parameter POINT:LABELS holds 65025 bytes", "file ends 40 bytes later"});
}

TEST(C3dReader, ParameterWithUnknownTypeOrTooManyDimensionsIsRejected) {
  C3dFile file = small_fixture();
  const auto& rate = file.parameters.at("POINT:RATE");
  std::string bad_type = file.bytes;
  bad_type[rate.type] = 3;
  expect_rejected(bad_type, rate.type, {"parameter POINT:RATE has element type 3"});
  std::string bad_dimensions = file.bytes;
  bad_dimensions[rate.type + 1] = 8;
  expect_rejected(bad_dimensions, rate.type + 1, {"POINT:RATE has 8 dimensions", "at most 7"});
}

TEST(C3dReader, ParameterOfTheWrongKindIsRejected) {
  C3dFile file = small_fixture();
  const auto& labels = file.parameters.at("POINT:LABELS");
  std::string numeric_labels = file.bytes;
  numeric_labels[labels.type] = 1;  // bytes: same size, so the chain is intact
  expect_rejected(numeric_labels, labels.data, {"POINT:LABELS is not text"});
  const auto& units = file.parameters.at("POINT:UNITS");
  std::string numeric_units = file.bytes;
  numeric_units[units.type] = 2;  // "mm" read as one int16
  expect_rejected(numeric_units, units.data, {"POINT:UNITS is not text"});
}

// --- malformed header and counts ------------------------------------------------------

TEST(C3dReader, TruncationAtAnyLengthIsRejectedWithTheByte) {
  for (const C3dProcessor processor : {C3dProcessor::kIntel, C3dProcessor::kDec, C3dProcessor::kMips}) {
    for (const C3dStorage storage : {C3dStorage::kFloat, C3dStorage::kInt16}) {
      const C3dFile file = write_c3d(moving_markers(4, 6, 5), {.processor = processor,
                                                               .storage = storage,
                                                               .int16_scale = 0.1f,
                                                               .analog_channels = 2,
                                                               .analog_samples_per_channel = 2});
      for (std::size_t length = 0; length < file.data_end; ++length) {
        try {
          parse(file.bytes.substr(0, length));
          ADD_FAILURE() << processor_name(processor) << " truncated to " << length << " bytes was accepted";
        } catch (const InputError& error) {
          const std::string message = error.what();
          ASSERT_EQ(error.where(), InputError::Where::kByte) << message;
          ASSERT_EQ(message.rfind(kFile + ": byte ", 0), 0u) << message;
        }
      }
    }
  }
  const C3dFile file = small_fixture();
  expect_rejected("", 0, {"file ends after 0 bytes", "512-byte C3D header"});
  expect_rejected(file.bytes.substr(0, 511), 511, {"file ends after 511 bytes"});
  expect_rejected(file.bytes.substr(0, file.data_offset - 1), file.parameters.at("POINT:DATA_START").data,
                  {"beyond the end of the file"});
  expect_rejected(file.bytes.substr(0, file.data_end - 1), file.data_offset,
                  {"6 frames of 4 points and 4 analog values (80 bytes each, float storage) do not fit"});
}

TEST(C3dReader, WrongKeyByteIsRejected) {
  std::string bytes = small_fixture().bytes;
  bytes[1] = 0x51;
  expect_rejected(bytes, 1, {"not a C3D file", "byte 1 is 0x51", "0x50"});
}

TEST(C3dReader, ParameterPointerOutsideTheFileOrIntoTheHeaderIsRejected) {
  std::string bytes = small_fixture().bytes;
  bytes[0] = static_cast<char>(200);
  expect_rejected(bytes, 0, {"parameter section pointer is block 200 (byte 101888)", "beyond the end of the file"});
  bytes[0] = 1;
  expect_rejected(bytes, 0, {"block 1 is the header"});
  bytes[0] = 0;
  expect_rejected(bytes, 0, {"pointer is block 0"});
}

TEST(C3dReader, UnknownProcessorTypeIsRejected) {
  C3dFile file = small_fixture();
  file.bytes[file.parameter_offset + 3] = 83;
  expect_rejected(file.bytes, file.parameter_offset + 3, {"unknown processor type 83", "84 Intel, 85 DEC, 86 MIPS"});
  file.bytes[file.parameter_offset + 3] = 84;
  file.bytes[file.parameter_offset + 2] = 0;
  expect_rejected(file.bytes, file.parameter_offset + 2, {"0 blocks"});
}

TEST(C3dReader, PointCountsTheFileCannotHoldAreRejected) {
  for (const C3dStorage storage : {C3dStorage::kFloat, C3dStorage::kInt16}) {
    C3dFile file = small_fixture(storage);
    put_u16(file.bytes, file.parameters.at("POINT:USED").data, 65535);  // read as unsigned
    expect_rejected(file.bytes, file.data_offset, {"6 frames of 65535 points", "do not fit"});
    // Without POINT:USED the header's count is used, and checked the same way.
    rename_parameter(file, "POINT:USED", "USEX");
    put_u16(file.bytes, 2, 40000);
    expect_rejected(file.bytes, file.data_offset, {"6 frames of 40000 points", "do not fit"});
  }
  C3dFile file = small_fixture();
  put_u16(file.bytes, file.parameters.at("POINT:USED").data, 0);
  expect_rejected(file.bytes, file.parameters.at("POINT:USED").data, {"no 3D points"});
}

TEST(C3dReader, AbsurdRatesAreRejected) {
  const struct {
    float rate;
    std::string shown;
  } cases[] = {{0.0f, "0 Hz"},
               {-120.0f, "-120 Hz"},
               {1e6f, "1000000 Hz"},
               {std::numeric_limits<float>::infinity(), "inf Hz"},
               {std::numeric_limits<float>::quiet_NaN(), "nan Hz"}};
  for (const auto& c : cases) {
    C3dFile file = small_fixture();
    const std::size_t rate = file.parameters.at("POINT:RATE").data;
    put_f32(file.bytes, rate, c.rate);
    expect_rejected(file.bytes, rate, {"point rate is " + c.shown, "at most 100000 Hz"});
    // Without POINT:RATE the header's rate is checked the same way.
    rename_parameter(file, "POINT:RATE", "RATX");
    put_f32(file.bytes, 20, c.rate);
    expect_rejected(file.bytes, 20, {"point rate is " + c.shown});
  }
}

TEST(C3dReader, ZeroOrNonFiniteScaleIsRejected) {
  for (const float scale : {0.0f, std::numeric_limits<float>::quiet_NaN()}) {
    C3dFile file = small_fixture();
    const std::size_t at = file.parameters.at("POINT:SCALE").data;
    put_f32(file.bytes, at, scale);
    expect_rejected(file.bytes, at, {"POINT:SCALE is ", "cannot be 0"});
  }
}

TEST(C3dReader, DataStartOutsideTheFileOrInsideTheParametersIsRejected) {
  C3dFile file = small_fixture();
  const std::size_t at = file.parameters.at("POINT:DATA_START").data;
  put_u16(file.bytes, at, 5000);
  expect_rejected(file.bytes, at, {"data section starts at block 5000 (byte 2559488)", "beyond the end of the file"});
  put_u16(file.bytes, at, 2);
  expect_rejected(file.bytes, at, {"start at block 2", "not after the parameter section at block 2"});
}

// --- fuzz seeds ----------------------------------------------------------------------

// The seeds of tests/fuzz/corpus/c3d: small files that reach every branch of the data
// reader (processor types, storages, analog, units, generated and repeated labels).
std::vector<std::pair<std::string, std::string>> fuzz_seeds() {
  C3dContent labelled = moving_markers(3, 8, 5);
  labelled.labels = {"LFHD", "", "LFHD"};
  return {
      {"intel_float.c3d", write_c3d(moving_markers(3, 8, 5)).bytes},
      {"dec_int16.c3d", write_c3d(moving_markers(3, 8, 4),
                                  {.processor = C3dProcessor::kDec, .storage = C3dStorage::kInt16, .units = "cm"})
                            .bytes},
      {"mips_float_analog.c3d",
       write_c3d(moving_markers(3, 6),
                 {.processor = C3dProcessor::kMips, .analog_channels = 2, .analog_samples_per_channel = 2})
           .bytes},
      {"intel_int16_metres_labels.c3d",
       write_c3d(labelled, {.storage = C3dStorage::kInt16, .units = "m", .labels_written = 2}).bytes},
  };
}

TEST(C3dFuzzSeeds, EverySeedIsAValidSmallFile) {
  for (const auto& [name, bytes] : fuzz_seeds()) {
    EXPECT_LE(bytes.size(), 4096u) << name;
    const Recording recording = parse(bytes);
    EXPECT_EQ(recording.marker_count(), 3u) << name;
    EXPECT_GT(recording.frame_count(), 0u) << name;
  }
}

// Regenerates the corpus: KATA_C3D_SEED_DIR=tests/fuzz/corpus/c3d engine_tests
// --gtest_also_run_disabled_tests --gtest_filter='C3dFuzzSeeds.DISABLED_*'
TEST(C3dFuzzSeeds, DISABLED_WriteSeedCorpus) {
  const char* folder = std::getenv("KATA_C3D_SEED_DIR");
  ASSERT_NE(folder, nullptr) << "set KATA_C3D_SEED_DIR to the corpus folder";
  ASSERT_TRUE(std::filesystem::is_directory(folder)) << folder;
  for (const auto& [name, bytes] : fuzz_seeds()) {
    std::ofstream out(std::filesystem::path(folder) / name, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    ASSERT_TRUE(out.good()) << name;
  }
}

}  // namespace
