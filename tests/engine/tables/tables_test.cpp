// The tables file: exact round trips of generated tables, the header at the offsets
// docs/tables-format.md states, files hand-built from that page (with their own
// encoders, independent of the writer's), truncation, flipped bytes, versions, every
// capacity exceeded by one, every rule of the writer's validation, rules the loader
// checks at the byte of the field, and the atomic write.
#include "engine/tables/tables.hpp"

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <zlib.h>

#include "engine/io/input_error.hpp"
#include "platform/linux/atomic_file.hpp"

namespace kata {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
const std::string kFile = "tables.bin";

// ---------------------------------------------------------------------------------
// Generated tables.

// Tables with one motion per entry of `variables`, one primitive per count in it:
// NaNs in the actor positions and the reference, ties in the objective, gaps between
// primitives, predictive_r2 NaN on every other primitive, a negative zero.
Tables generated_tables(const std::vector<std::vector<std::size_t>>& variables, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coordinate(-900.0f, 900.0f);
  std::uniform_real_distribution<double> coefficient(-3.0, 3.0);
  const auto sometimes_nan = [&](float v, unsigned one_in) { return rng() % one_in == 0 ? kNaN : v; };

  Tables t;
  t.rate_hz = 30.0;
  t.user_markers = {"LFHD", "RFHD", "C7", "LWRA", "RWRA", "LASI", "RASI"};
  t.user_root_markers = {5, 6};
  t.user_reference_size_mm = 612.5f;
  t.user_size_pairs = {{0, 1, 150.0f}, {5, 6, 262.5f}, {2, 5, 200.0f}};
  t.actor_markers = {"head", "chest", "lhand", "rhand", "lfoot", "rfoot"};
  t.actor_groups = {"head", "hands", "feet"};
  t.actor_group_markers = {{0}, {2, 3}, {5, 4}};
  for (std::size_t m = 0; m < variables.size(); ++m) {
    MotionTable motion;
    motion.name = "motion-" + std::to_string(m);
    const std::uint32_t length = 6 + rng() % 5;  // per primitive, with a 1-frame gap after each
    motion.actor_frames = static_cast<std::uint32_t>(variables[m].size()) * (length + 1) + 2;
    for (std::size_t i = 0; i < std::size_t{motion.actor_frames} * t.actor_markers.size() * 3; ++i) {
      motion.actor_positions.push_back(sometimes_nan(coordinate(rng), 20));
    }
    for (std::size_t p = 0; p < variables[m].size(); ++p) {
      PrimitiveTable prim;
      prim.name = "stroke " + std::to_string(p);
      prim.actor_start = 1 + static_cast<std::uint32_t>(p) * (length + 1);
      prim.actor_end = prim.actor_start + length;
      prim.objective_group = static_cast<std::uint16_t>((m + p) % t.actor_groups.size());
      for (std::size_t v = 0; v < variables[m][p]; ++v) {
        prim.variables.push_back(
            {static_cast<std::uint16_t>((v * 5 + p) % t.user_markers.size()), static_cast<std::uint8_t>(v % 3)});
      }
      const std::size_t n = prim.variables.size();
      for (std::size_t mask = 1; mask < (std::size_t{1} << n); ++mask) {
        SubsetRegression s;
        s.intercept = mask == 1 ? -0.0 : coefficient(rng) * 100.0;
        for (std::size_t i = 0; i < n; ++i) s.coefficient[i] = ((mask >> i) & 1U) ? coefficient(rng) : 0.0;
        s.r2 = 0.5f + static_cast<float>(mask) / 256.0f;
        s.residual_sd = 1.0f + static_cast<float>(rng() % 100) / 7.0f;
        prim.subsets.push_back(s);
      }
      float y = 0.0f;
      for (std::uint32_t f = prim.actor_start; f < prim.actor_end; ++f) {
        prim.objective.push_back(y);
        y += rng() % 4 == 0 ? 0.0f : std::fabs(coordinate(rng)) / 9.0f;  // ties where 0
      }
      // Descending at the start, so that the sort is not the identity.
      std::swap(prim.objective.front(), prim.objective.back());
      prim.by_objective.resize(prim.objective.size());
      std::iota(prim.by_objective.begin(), prim.by_objective.end(), prim.actor_start);
      std::stable_sort(prim.by_objective.begin(), prim.by_objective.end(), [&](std::uint32_t a, std::uint32_t b) {
        return prim.objective[a - prim.actor_start] < prim.objective[b - prim.actor_start];
      });
      prim.reference_frames = 3 + rng() % 7;
      for (std::size_t i = 0; i < std::size_t{prim.reference_frames} * t.user_markers.size() * 3; ++i) {
        prim.reference.push_back(sometimes_nan(coordinate(rng), 10));
      }
      // Never decreasing, with repeats and skips, as a DTW pairing gives them.
      std::uint32_t paired = prim.actor_start;
      for (std::uint32_t j = 0; j < prim.reference_frames; ++j) {
        paired = std::min(prim.actor_end - 1, paired + static_cast<std::uint32_t>(rng() % 3));
        prim.reference_actor_frames.push_back(paired);
      }
      prim.r2 = 0.97f;
      prim.adjusted_r2 = 0.96f;
      prim.residual_sd = 12.5f;
      prim.predictive_r2 = p % 2 == 1 ? kNaN : 0.91f;
      motion.primitives.push_back(std::move(prim));
    }
    t.motions.push_back(std::move(motion));
  }
  return t;
}

// Three motions, six primitives, every variable count from 1 to 6.
Tables rich_tables() { return generated_tables({{6}, {1, 2, 3}, {4, 5}}, 7); }

// ---------------------------------------------------------------------------------
// Exact comparison: floats by bit pattern (NaN equals NaN, -0 differs from +0).

template <class F>
auto bits(F v) {
  if constexpr (sizeof(F) == 4) {
    return std::bit_cast<std::uint32_t>(v);
  } else {
    return std::bit_cast<std::uint64_t>(v);
  }
}

template <class F>
void expect_same_floats(const std::vector<F>& a, const std::vector<F>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(bits(a[i]), bits(b[i])) << what << "[" << i << "]";
}

void expect_same(const Tables& a, const Tables& b) {
  EXPECT_EQ(bits(a.rate_hz), bits(b.rate_hz));
  EXPECT_EQ(a.user_markers, b.user_markers);
  EXPECT_EQ(a.user_root_markers, b.user_root_markers);
  EXPECT_EQ(bits(a.user_reference_size_mm), bits(b.user_reference_size_mm));
  ASSERT_EQ(a.user_size_pairs.size(), b.user_size_pairs.size());
  for (std::size_t i = 0; i < a.user_size_pairs.size(); ++i) {
    EXPECT_EQ(a.user_size_pairs[i].a, b.user_size_pairs[i].a);
    EXPECT_EQ(a.user_size_pairs[i].b, b.user_size_pairs[i].b);
    EXPECT_EQ(bits(a.user_size_pairs[i].reference_length_mm), bits(b.user_size_pairs[i].reference_length_mm));
  }
  EXPECT_EQ(a.actor_markers, b.actor_markers);
  EXPECT_EQ(a.actor_groups, b.actor_groups);
  EXPECT_EQ(a.actor_group_markers, b.actor_group_markers);
  ASSERT_EQ(a.motions.size(), b.motions.size());
  for (std::size_t m = 0; m < a.motions.size(); ++m) {
    const MotionTable& ma = a.motions[m];
    const MotionTable& mb = b.motions[m];
    const std::string where = "motion " + std::to_string(m);
    EXPECT_EQ(ma.name, mb.name) << where;
    EXPECT_EQ(ma.actor_frames, mb.actor_frames) << where;
    expect_same_floats(ma.actor_positions, mb.actor_positions, where + " actor_positions");
    ASSERT_EQ(ma.primitives.size(), mb.primitives.size()) << where;
    for (std::size_t p = 0; p < ma.primitives.size(); ++p) {
      const PrimitiveTable& pa = ma.primitives[p];
      const PrimitiveTable& pb = mb.primitives[p];
      const std::string at = where + " primitive " + std::to_string(p);
      EXPECT_EQ(pa.name, pb.name) << at;
      EXPECT_EQ(pa.actor_start, pb.actor_start) << at;
      EXPECT_EQ(pa.actor_end, pb.actor_end) << at;
      EXPECT_EQ(pa.objective_group, pb.objective_group) << at;
      ASSERT_EQ(pa.variables.size(), pb.variables.size()) << at;
      for (std::size_t v = 0; v < pa.variables.size(); ++v) {
        EXPECT_EQ(pa.variables[v].marker, pb.variables[v].marker) << at << " variable " << v;
        EXPECT_EQ(pa.variables[v].axis, pb.variables[v].axis) << at << " variable " << v;
      }
      ASSERT_EQ(pa.subsets.size(), pb.subsets.size()) << at;
      for (std::size_t s = 0; s < pa.subsets.size(); ++s) {
        const std::string subset = at + " subset " + std::to_string(s);
        EXPECT_EQ(bits(pa.subsets[s].intercept), bits(pb.subsets[s].intercept)) << subset;
        for (std::size_t i = 0; i < kMaxVariables; ++i) {
          EXPECT_EQ(bits(pa.subsets[s].coefficient[i]), bits(pb.subsets[s].coefficient[i])) << subset << " " << i;
        }
        EXPECT_EQ(bits(pa.subsets[s].r2), bits(pb.subsets[s].r2)) << subset;
        EXPECT_EQ(bits(pa.subsets[s].residual_sd), bits(pb.subsets[s].residual_sd)) << subset;
      }
      expect_same_floats(pa.objective, pb.objective, at + " objective");
      EXPECT_EQ(pa.by_objective, pb.by_objective) << at;
      EXPECT_EQ(pa.reference_frames, pb.reference_frames) << at;
      expect_same_floats(pa.reference, pb.reference, at + " reference");
      EXPECT_EQ(pa.reference_actor_frames, pb.reference_actor_frames) << at;
      EXPECT_EQ(bits(pa.r2), bits(pb.r2)) << at;
      EXPECT_EQ(bits(pa.adjusted_r2), bits(pb.adjusted_r2)) << at;
      EXPECT_EQ(bits(pa.residual_sd), bits(pb.residual_sd)) << at;
      EXPECT_EQ(bits(pa.predictive_r2), bits(pb.predictive_r2)) << at;
    }
  }
}

// ---------------------------------------------------------------------------------
// Files built by hand from docs/tables-format.md, with encoders of their own.

std::uint32_t zlib_crc(std::string_view bytes) {
  return static_cast<std::uint32_t>(crc32_z(0UL, reinterpret_cast<const Bytef*>(bytes.data()), bytes.size()));
}

void put_le(std::string& bytes, std::size_t at, std::uint64_t value, std::size_t size) {
  for (std::size_t i = 0; i < size; ++i) bytes[at + i] = static_cast<char>((value >> (8 * i)) & 0xFF);
}

std::uint64_t get_le(const std::string& bytes, std::size_t at, std::size_t size) {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < size; ++i) {
    value |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(bytes[at + i])) << (8 * i);
  }
  return value;
}

// Recomputes the header's content size and CRC after the content was changed.
void reseal(std::string& bytes) {
  put_le(bytes, 16, bytes.size() - 24, 4);
  put_le(bytes, 20, zlib_crc(std::string_view(bytes).substr(24)), 4);
}

// Counts of a hand-built file. Any may exceed a capacity: the file is then consistent
// in every other respect, so that only the capacity check can refuse it.
struct Shape {
  std::size_t user_markers = 3, root_markers = 1, actor_markers = 2, groups = 1, group_markers = 1, motions = 1,
              primitives = 1, variables = 1, actor_frames = 4, reference_frames = 2, motion_name_length = 2,
              size_pairs = 1;
};

struct HandBuilt {
  std::string bytes;
  std::map<std::string, std::size_t> offsets;  // of the first field of each name
  Tables expected;                             // what the file describes
};

class HandBuilder {
 public:
  explicit HandBuilder(HandBuilt& out) : out_(out) {}
  void mark(const std::string& field) { out_.offsets.emplace(field, 24 + content_.size()); }
  void u8(std::uint64_t v) { append(v, 1); }
  void u16(std::uint64_t v) { append(v, 2); }
  void u32(std::uint64_t v) { append(v, 4); }
  void f32(float v) { append(std::bit_cast<std::uint32_t>(v), 4); }
  void f64(double v) { append(std::bit_cast<std::uint64_t>(v), 8); }
  void name(const std::string& s) {
    u8(s.size());
    content_ += s;
  }
  void finish() {
    out_.bytes = std::string("kata-tables\0", 12) + std::string(12, '\0') + content_;
    put_le(out_.bytes, 12, 3, 4);  // the documented version
    reseal(out_.bytes);
  }

 private:
  void append(std::uint64_t v, std::size_t size) {
    for (std::size_t i = 0; i < size; ++i) content_.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  }
  HandBuilt& out_;
  std::string content_;
};

HandBuilt hand_build(const Shape& s) {
  HandBuilt built;
  HandBuilder w(built);
  Tables& t = built.expected;

  w.mark("rate_hz");
  t.rate_hz = 120.0;
  w.f64(t.rate_hz);

  // A list of labels prefix0, prefix1, ... and a list of indices i % bound.
  const auto labels = [&](const std::string& field, std::size_t count, const std::string& prefix,
                          std::vector<std::string>& out) {
    w.mark(field);
    w.u16(count);
    for (std::size_t i = 0; i < count; ++i) {
      out.push_back(prefix + std::to_string(i));
      w.name(out.back());
    }
  };
  const auto indices = [&](const std::string& field, std::size_t count, std::size_t bound,
                           std::vector<std::uint16_t>& out) {
    w.mark(field + "s");
    w.u16(count);
    for (std::size_t i = 0; i < count; ++i) {
      w.mark(field);
      out.push_back(static_cast<std::uint16_t>(i % bound));
      w.u16(out.back());
    }
  };
  labels("user markers", s.user_markers, "u", t.user_markers);
  indices("user root marker", s.root_markers, s.user_markers, t.user_root_markers);
  for (std::size_t i = 0; i < s.size_pairs; ++i) {
    SizePair& pair = t.user_size_pairs.emplace_back();
    pair.a = static_cast<std::uint16_t>(i % s.user_markers);
    pair.b = static_cast<std::uint16_t>((i + 1) % s.user_markers);
    pair.reference_length_mm = 100.0f + static_cast<float>(i);
    t.user_reference_size_mm += pair.reference_length_mm;
  }
  w.mark("user_reference_size_mm");
  w.f32(t.user_reference_size_mm);
  w.mark("user size pairs");
  w.u16(s.size_pairs);
  for (const SizePair& pair : t.user_size_pairs) {
    w.mark("user size pair");
    w.u16(pair.a);
    w.u16(pair.b);
    w.f32(pair.reference_length_mm);
  }
  labels("actor markers", s.actor_markers, "a", t.actor_markers);
  w.mark("actor groups");
  w.u16(s.groups);
  for (std::size_t g = 0; g < s.groups; ++g) {
    t.actor_groups.push_back("g" + std::to_string(g));
    w.name(t.actor_groups.back());
    indices("group marker", s.group_markers, s.actor_markers, t.actor_group_markers.emplace_back());
  }

  w.mark("motions");
  w.u16(s.motions);
  const std::size_t length = std::max<std::size_t>(1, s.actor_frames / s.primitives);  // frames per primitive
  const std::size_t subsets = (std::size_t{1} << s.variables) - 1;
  for (std::size_t m = 0; m < s.motions; ++m) {
    MotionTable& motion = t.motions.emplace_back();
    w.mark("motion name");
    w.mark("motion name " + std::to_string(m));
    motion.name = m == 0 ? std::string(s.motion_name_length, 'm') : "m" + std::to_string(m);
    w.name(motion.name);
    w.mark("actor frames");
    motion.actor_frames = static_cast<std::uint32_t>(std::max(s.actor_frames, s.primitives * length));
    w.u32(motion.actor_frames);
    w.mark("actor positions");
    for (std::size_t i = 0; i < std::size_t{motion.actor_frames} * s.actor_markers * 3; ++i) {
      motion.actor_positions.push_back(i % 7 == 3 ? kNaN : static_cast<float>(i) * 0.25f - 40.0f);
      w.f32(motion.actor_positions.back());
    }
    w.mark("primitives");
    w.u16(s.primitives);
    for (std::size_t p = 0; p < s.primitives; ++p) {
      PrimitiveTable& prim = motion.primitives.emplace_back();
      const std::string nth = " " + std::to_string(p);
      prim.name = "p" + std::to_string(p);
      w.name(prim.name);
      w.mark("actor_start" + nth);
      prim.actor_start = static_cast<std::uint32_t>(p * length);
      w.u32(prim.actor_start);
      w.mark("actor_end" + nth);
      prim.actor_end = static_cast<std::uint32_t>(p * length + length);
      w.u32(prim.actor_end);
      w.mark("objective_group");
      w.u16(prim.objective_group);
      w.mark("variables");
      w.u16(s.variables);
      for (std::size_t v = 0; v < s.variables; ++v) {
        prim.variables.push_back(
            {static_cast<std::uint16_t>(v / 3 % s.user_markers), static_cast<std::uint8_t>(v % 3)});
        w.mark("variable marker" + nth);
        w.u16(prim.variables.back().marker);
        w.mark("variable axis" + nth);
        w.u8(prim.variables.back().axis);
      }
      w.mark("subsets");
      for (std::size_t mask = 1; mask <= subsets; ++mask) {
        SubsetRegression& r = prim.subsets.emplace_back();
        r.intercept = 10.0 * static_cast<double>(mask);
        w.f64(r.intercept);
        for (std::size_t i = 0; i < kMaxVariables; ++i) {
          r.coefficient[i] = ((mask >> i) & 1U) ? 0.5 + static_cast<double>(i) : 0.0;
          w.f64(r.coefficient[i]);
        }
        r.r2 = 0.9f;
        w.f32(r.r2);
        r.residual_sd = 2.0f;
        w.f32(r.residual_sd);
      }
      w.mark("objective" + nth);
      for (std::size_t k = 0; k < length; ++k) {
        prim.objective.push_back(static_cast<float>(k) * 10.0f);
        w.f32(prim.objective.back());
      }
      w.mark("by_objective" + nth);
      for (std::size_t k = 0; k < length; ++k) {
        prim.by_objective.push_back(prim.actor_start + static_cast<std::uint32_t>(k));
        w.u32(prim.by_objective.back());
      }
      w.mark("reference frames");
      prim.reference_frames = static_cast<std::uint32_t>(s.reference_frames);
      w.u32(prim.reference_frames);
      w.mark("reference" + nth);
      for (std::size_t i = 0; i < s.reference_frames * s.user_markers * 3; ++i) {
        prim.reference.push_back(i % 5 == 1 ? kNaN : 100.0f - static_cast<float>(i));
        w.f32(prim.reference.back());
      }
      w.mark("reference_actor_frames" + nth);
      for (std::size_t j = 0; j < s.reference_frames; ++j) {
        prim.reference_actor_frames.push_back(prim.actor_start + static_cast<std::uint32_t>(std::min(j, length - 1)));
        w.u32(prim.reference_actor_frames.back());
      }
      prim.r2 = 0.95f;
      prim.adjusted_r2 = 0.94f;
      prim.residual_sd = 3.5f;
      prim.predictive_r2 = kNaN;
      w.mark("r2" + nth);
      for (const float v : {prim.r2, prim.adjusted_r2, prim.residual_sd, prim.predictive_r2}) w.f32(v);
    }
  }
  w.finish();
  return built;
}

// ---------------------------------------------------------------------------------
// Helpers.

std::filesystem::path temp_folder(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("kata-tables-test-" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> folder_entries(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// The InputError that parsing `bytes` throws; fails the test when there is none.
InputError refusal(const std::string& bytes) {
  try {
    parse_tables(bytes, kFile);
  } catch (const InputError& error) {
    return error;
  }
  ADD_FAILURE() << "accepted a file that should be refused";
  return InputError(kFile, "accepted");
}

void expect_refused_at(const std::string& bytes, std::size_t byte, const std::string& fragment) {
  const InputError error = refusal(bytes);
  const std::string message = error.what();
  EXPECT_EQ(error.file(), kFile) << message;
  EXPECT_EQ(error.where(), InputError::Where::kByte) << message;
  EXPECT_EQ(error.position(), byte) << message;
  EXPECT_NE(message.find(kFile + ": byte " + std::to_string(byte) + ": "), std::string::npos) << message;
  EXPECT_NE(message.find(fragment), std::string::npos) << "'" << fragment << "' missing from: " << message;
}

// ---------------------------------------------------------------------------------
// Round trips and the documented layout.

TEST(Tables, RoundTripThroughTheFileKeepsEveryFieldExactly) {
  const Tables original = rich_tables();
  ASSERT_EQ(validate_tables(original), "");
  const auto dir = temp_folder("round-trip");
  const std::string path = (dir / "tables.bin").string();
  write_file_atomically(path, encode_tables(original));
  const Tables back = read_tables(path);
  expect_same(original, back);
  // Encoding what was read gives the same bytes again.
  EXPECT_EQ(encode_tables(back), slurp(path));
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"tables.bin"});
}

TEST(Tables, FileStartsWithTheDocumentedHeader) {
  const auto dir = temp_folder("header");
  const std::string path = (dir / "tables.bin").string();
  write_file_atomically(path, encode_tables(rich_tables()));
  const std::string bytes = slurp(path);
  ASSERT_GE(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(0, 12), std::string("kata-tables\0", 12));
  EXPECT_EQ(get_le(bytes, 12, 4), 3u);
  EXPECT_EQ(get_le(bytes, 16, 4), bytes.size() - 24);
  EXPECT_EQ(get_le(bytes, 20, 4), zlib_crc(std::string_view(bytes).substr(24)));
  EXPECT_EQ(std::bit_cast<double>(get_le(bytes, 24, 8)), 30.0);  // the content starts with rate_hz
}

TEST(Tables, HandBuiltFileFromTheDocumentParsesAndIsWhatTheWriterWrites) {
  for (const Shape& shape : {Shape{}, Shape{.user_markers = 4,
                                      .root_markers = 2,
                                      .actor_markers = 3,
                                      .groups = 2,
                                      .group_markers = 2,
                                      .motions = 3,
                                      .primitives = 3,
                                      .variables = 4,
                                      .actor_frames = 12,
                                      .reference_frames = 3}}) {
    const HandBuilt built = hand_build(shape);
    expect_same(parse_tables(built.bytes, kFile), built.expected);
    EXPECT_EQ(encode_tables(built.expected), built.bytes);
  }
}

TEST(Tables, EveryCapacityIsAcceptedWhenReachedExactly) {
  for (const Shape& shape :
       {Shape{.user_markers = kMaxMarkers, .root_markers = kMaxMarkers},
        Shape{.actor_markers = kMaxMarkers, .group_markers = kMaxMarkers}, Shape{.groups = kMaxGroups},
        Shape{.motions = kMaxMotions},
        Shape{.primitives = kMaxPrimitivesPerMotion, .actor_frames = 2 * kMaxPrimitivesPerMotion},
        Shape{.variables = kMaxVariables}, Shape{.actor_frames = kMaxActorFrames},
        Shape{.reference_frames = kMaxReferenceFrames}, Shape{.motion_name_length = kMaxNameLength}}) {
    const HandBuilt built = hand_build(shape);
    expect_same(parse_tables(built.bytes, kFile), built.expected);
  }
}

// ---------------------------------------------------------------------------------
// Damaged files.

TEST(Tables, TruncationAtEveryLengthIsRefusedNamingTheByte) {
  for (const std::string& whole : {hand_build(Shape{}).bytes, encode_tables(rich_tables())}) {
    for (std::size_t length = 0; length < whole.size(); ++length) {
      const InputError error = refusal(whole.substr(0, length));
      ASSERT_EQ(error.where(), InputError::Where::kByte) << length << ": " << error.what();
      ASSERT_NE(std::string(error.what()).find(kFile + ": byte "), std::string::npos) << error.what();
      ASSERT_NE(std::string(error.what()).find("truncated"), std::string::npos) << error.what();
    }
  }
  expect_refused_at("", 0, "truncated: the header needs 24 bytes, the file has 0");
  const std::string whole = hand_build(Shape{}).bytes;
  expect_refused_at(whole.substr(0, 100), 100,
                    "truncated: the header (byte 16) declares " + std::to_string(whole.size() - 24) +
                        " content bytes, the file has 76");
}

TEST(Tables, FlippedByteAnywhereIsRefused) {
  for (const std::string& whole : {hand_build(Shape{}).bytes, encode_tables(rich_tables())}) {
    for (std::size_t at = 0; at < whole.size(); ++at) {
      std::string damaged = whole;
      damaged[at] = static_cast<char>(damaged[at] ^ 0xFF);
      const InputError error = refusal(damaged);
      const std::string message = error.what();
      ASSERT_EQ(error.where(), InputError::Where::kByte) << at << ": " << message;
      const char* expected = at < 12   ? "not a kata tables file"
                             : at < 16 ? "is newer than this kata"
                             : at < 20 ? "content bytes"
                                       : "CRC mismatch";
      ASSERT_NE(message.find(expected), std::string::npos) << "byte " << at << ": " << message;
    }
  }
}

TEST(Tables, CrcMismatchSaysBothValues) {
  std::string bytes = hand_build(Shape{}).bytes;
  const auto stored = static_cast<std::uint32_t>(get_le(bytes, 20, 4));
  bytes[40] = static_cast<char>(bytes[40] ^ 0x10);
  const std::uint32_t computed = zlib_crc(std::string_view(bytes).substr(24));
  char expected[96];
  std::snprintf(expected, sizeof expected, "CRC mismatch (file says 0x%08X, content gives 0x%08X)",
                static_cast<unsigned>(stored), static_cast<unsigned>(computed));
  expect_refused_at(bytes, 20, expected);
}

TEST(Tables, NewerVersionIsRefusedNeverGuessed) {
  std::string bytes = hand_build(Shape{}).bytes;
  put_le(bytes, 12, kTablesVersion + 1, 4);
  const InputError error = refusal(bytes);
  EXPECT_STREQ(error.what(), "tables.bin: byte 12: version 4 is newer than this kata (reads version 3)");
  put_le(bytes, 12, 1, 4);  // the layout before the body-size fields
  expect_refused_at(bytes, 12, "version 1 is not a tables version (this kata reads version 3)");
  put_le(bytes, 12, 2, 4);  // the layout before the reference frames' paired actor frames
  expect_refused_at(bytes, 12, "version 2 is not a tables version (this kata reads version 3)");
}

TEST(Tables, WrongMagicAndExtraBytesAreRefused) {
  expect_refused_at("KATA-tables", 0, "not a kata tables file");
  expect_refused_at("kata-tab", 8, "truncated: the header needs 24 bytes, the file has 8");
  std::string bytes = hand_build(Shape{}).bytes;
  const std::size_t size = bytes.size();
  expect_refused_at(bytes + "x", size, "1 bytes after the end of the content");
  // The same byte counted inside the content (size and CRC agree): the walk ends first.
  bytes += "x";
  reseal(bytes);
  expect_refused_at(bytes, size, "1 bytes after the last motion");
}

TEST(Tables, EveryCapacityExceededByOneIsRefusedAtItsCount) {
  struct Case {
    Shape shape;
    std::string field;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{.user_markers = kMaxMarkers + 1}, "user markers", "65 user markers exceed the compiled capacity of 64"},
      {{.user_markers = kMaxMarkers, .root_markers = kMaxMarkers + 1},
       "user root markers",
       "65 user root markers exceed the compiled capacity of 64"},
      {{.actor_markers = kMaxMarkers + 1}, "actor markers", "65 actor markers exceed the compiled capacity of 64"},
      {{.actor_markers = kMaxMarkers, .group_markers = kMaxMarkers + 1},
       "group markers",
       "actor group 0 'g0': 65 markers exceed the compiled capacity of 64"},
      {{.groups = kMaxGroups + 1}, "actor groups", "33 actor groups exceed the compiled capacity of 32"},
      {{.motions = kMaxMotions + 1}, "motions", "17 motions exceed the compiled capacity of 16"},
      {{.primitives = kMaxPrimitivesPerMotion + 1, .actor_frames = 2 * (kMaxPrimitivesPerMotion + 1)},
       "primitives",
       "motion 0 'mm': 33 primitives exceed the compiled capacity of 32"},
      {{.variables = kMaxVariables + 1},
       "variables",
       "motion 0 'mm': primitive 0 'p0': 7 variables exceed the compiled capacity of 6"},
      {{.actor_frames = kMaxActorFrames + 1},
       "actor frames",
       "motion 0 'mm': 8193 actor frames exceed the compiled capacity of 8192"},
      {{.reference_frames = kMaxReferenceFrames + 1},
       "reference frames",
       "motion 0 'mm': primitive 0 'p0': 2049 reference frames exceed the compiled capacity of 2048"},
      {{.motion_name_length = kMaxNameLength + 1},
       "motion name",
       "motion 0: name of 64 bytes exceeds the compiled capacity of 63"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    const HandBuilt built = hand_build(c.shape);
    ASSERT_EQ(built.offsets.count(c.field), 1u) << c.field;
    expect_refused_at(built.bytes, built.offsets.at(c.field), c.message);
  }
}

TEST(Tables, CountsBeyondTheBytesLeftAreRefusedBeforeAnyAllocation) {
  // A count within its capacity but larger than the rest of the file can hold.
  HandBuilt built = hand_build(Shape{});
  std::string bytes = built.bytes;
  put_le(bytes, built.offsets.at("motions"), kMaxMotions, 2);
  reseal(bytes);
  expect_refused_at(bytes, built.offsets.at("motions"), "16 motions need at least");
  // The largest u32: refused as a capacity, not wrapped or truncated into a small count.
  bytes = built.bytes;
  put_le(bytes, built.offsets.at("actor frames"), 0xFFFFFFFFu, 4);
  reseal(bytes);
  expect_refused_at(bytes, built.offsets.at("actor frames"),
                    "motion 0 'mm': 4294967295 actor frames exceed the compiled capacity of 8192");
  bytes = built.bytes;
  put_le(bytes, built.offsets.at("actor frames"), kMaxActorFrames, 4);
  reseal(bytes);
  expect_refused_at(
      bytes, built.offsets.at("actor positions"),
      "motion 0 'mm': actor_positions (actor_frames x actor markers x 3 = 49152 entries) need 196608 bytes");
}

// Rules the loader checks on content whose size and CRC are right: each refused at the
// byte of the field concerned.
TEST(Tables, InconsistentContentIsRefusedAtTheField) {
  const Shape two{.motions = 2, .primitives = 2, .variables = 2, .actor_frames = 8};
  struct Case {
    std::string field;         // patched: the first byte of this field ...
    std::size_t extra_offset;  // ... plus this
    std::uint64_t value;       // with this little-endian value
    std::size_t size;          // of this many bytes
    std::string message;
    std::ptrdiff_t named = 0;  // the byte the refusal names, relative to the patched one
  };
  const std::vector<Case> cases = {
      {"rate_hz", 0, std::bit_cast<std::uint64_t>(-30.0), 8, "rate_hz is -30, not finite, > 0 and <= 2000 Hz"},
      // A rate that a resampling would size everything by: refused before any allocation.
      {"rate_hz", 0, std::bit_cast<std::uint64_t>(1e6), 8, "rate_hz is 1000000, not finite, > 0 and <= 2000 Hz"},
      {"user root marker", 0, 3, 2, "user root marker 0 is 3, not below the 3 user markers"},
      {"group marker", 0, 2, 2, "actor group 0 'g0': marker 0 is 2, not below the 2 actor markers"},
      // "m1" becomes "mm": a repeated name is named at its length byte.
      {"motion name 1", 2, 'm', 1, "motion 1 'mm' repeats the name of motion 0", -2},
      {"actor positions", 4, std::bit_cast<std::uint32_t>(kInf), 4,
       "motion 0 'mm': actor_positions[1] is inf, not finite or NaN"},
      {"actor_start 1", 0, 3, 4,
       "motion 0 'mm': primitive 1 'p1': starts at actor frame 3, before the previous primitive ends (4)"},
      {"actor_end 1", 0, 9, 4, "motion 0 'mm': primitive 1 'p1': ends at actor frame 9, beyond the motion's 8"},
      {"actor_end 0", 0, 0, 4, "motion 0 'mm': primitive 0 'p0': actor frames [0, 0) are empty"},
      {"objective_group", 0, 1, 2, "primitive 0 'p0': objective group 1 is not below the 1 actor groups"},
      {"variable marker 0", 0, 3, 2, "primitive 0 'p0': variable 0 marker 3 is not below the 3 user markers"},
      {"variable axis 0", 0, 3, 1, "primitive 0 'p0': variable 0 axis 3 is not 0, 1 or 2"},
      {"variable axis 0", 3, 0, 1, "primitive 0 'p0': variable 1 repeats variable 0"},
      {"subsets", 8 + 8, std::bit_cast<std::uint64_t>(0.25), 8,
       "primitive 0 'p0': subset 0 (mask 1) coefficient 1 is 0.25, but variable 1 is not in the subset (must be 0)"},
      {"subsets", 0, std::bit_cast<std::uint64_t>(std::nan("")), 8,
       "primitive 0 'p0': subset 0 (mask 1) intercept is nan, not finite"},
      {"subsets", 60, std::bit_cast<std::uint32_t>(-1.0f), 4,
       "primitive 0 'p0': subset 0 (mask 1) residual_sd is -1, not finite and >= 0"},
      {"objective 0", 8, std::bit_cast<std::uint32_t>(kNaN), 4, "primitive 0 'p0': objective[2] is nan, not finite"},
      // Objective 0, 25, 20, 30 with by_objective 0, 1, 2, 3: named at by_objective[2],
      // 4 floats and 2 indices after objective[0].
      {"objective 0", 4, std::bit_cast<std::uint32_t>(25.0f), 4,
       "primitive 0 'p0': by_objective is not sorted by objective at [2] (frame 2: 20 mm after 25 mm)", 16 + 8 - 4},
      {"by_objective 0", 4, 0, 4, "primitive 0 'p0': by_objective[1] repeats frame 0"},
      {"by_objective 1", 0, 1, 4, "primitive 1 'p1': by_objective[0] is frame 1, outside the primitive's [4, 8)"},
      {"reference frames", 0, 0, 4, "primitive 0 'p0': 0 reference frames: at least 1 needed"},
      {"reference 0", 0, std::bit_cast<std::uint32_t>(-kInf), 4, "primitive 0 'p0': reference[0] is -inf"},
      {"reference_actor_frames 1", 0, 3, 4,
       "primitive 1 'p1': reference_actor_frames[0] is frame 3, outside the primitive's [4, 8)"},
      // Paired frames 0, 1 made 2, 1: named at the second, which goes back.
      {"reference_actor_frames 0", 0, 2, 4,
       "primitive 0 'p0': reference_actor_frames[1] is frame 1, before the frame 2 of the reference frame before it",
       4},
      {"r2 0", 12, std::bit_cast<std::uint32_t>(kInf), 4, "primitive 0 'p0': predictive_r2 is inf, not finite or NaN"},
      {"r2 0", 0, std::bit_cast<std::uint32_t>(kNaN), 4, "primitive 0 'p0': r2 is nan, not finite"},
      {"motions", 0, 0, 2, "0 motions: at least 1 needed"},
      // The user markers "u0", "u1", "u2": count, then length and bytes of each.
      {"user markers", 2, 0, 1, "user marker 0: empty name"},
      {"user markers", 3, '\n', 1, "user marker 0: name contains the control character 0x0A", -1},
      {"user markers", 7, '0', 1, "user marker 1 'u0' repeats user marker 0", -2},
  };
  const HandBuilt built = hand_build(two);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    ASSERT_EQ(built.offsets.count(c.field), 1u) << c.field;
    std::string bytes = built.bytes;
    const std::size_t at = built.offsets.at(c.field) + c.extra_offset;
    put_le(bytes, at, c.value, c.size);
    reseal(bytes);
    const InputError error = refusal(bytes);
    const std::string message = error.what();
    EXPECT_NE(message.find(c.message), std::string::npos) << message;
    EXPECT_EQ(error.where(), InputError::Where::kByte);
    EXPECT_EQ(error.position(), static_cast<std::size_t>(static_cast<std::ptrdiff_t>(at) + c.named)) << message;
  }
}

// ---------------------------------------------------------------------------------
// The writer's validation: every rule, on the rich tables.

TEST(Tables, WriterRefusesInconsistentTablesNamingTheRule) {
  struct Case {
    std::string message;
    std::function<void(Tables&)> spoil;
  };
  auto prim = [](Tables& t) -> PrimitiveTable& { return t.motions[1].primitives[2]; };
  // Numbers of the generated tables that the messages quote.
  const Tables base = rich_tables();
  const auto n = [](std::size_t v) { return std::to_string(v); };
  const std::size_t positions0 = base.motions[0].actor_positions.size();
  const std::uint32_t frames1 = base.motions[1].actor_frames;
  const std::uint32_t end1 = base.motions[1].primitives[1].actor_end;
  const std::uint32_t start = base.motions[1].primitives[2].actor_start;
  const std::uint32_t end = base.motions[1].primitives[2].actor_end;
  const std::vector<Case> cases = {
      {"rate_hz is nan, not finite, > 0 and <= 2000 Hz", [](Tables& t) { t.rate_hz = std::nan(""); }},
      {"rate_hz is 0, not finite, > 0 and <= 2000 Hz", [](Tables& t) { t.rate_hz = 0.0; }},
      {"rate_hz is 1000000, not finite, > 0 and <= 2000 Hz", [](Tables& t) { t.rate_hz = 1e6; }},
      {"0 user markers: at least 1 needed", [](Tables& t) { t.user_markers.clear(); }},
      {"65 user markers exceed the compiled capacity of 64",
       [](Tables& t) {
         for (std::size_t i = t.user_markers.size(); i <= kMaxMarkers; ++i)
           t.user_markers.push_back("x" + std::to_string(i));
       }},
      {"user marker 2: empty name", [](Tables& t) { t.user_markers[2].clear(); }},
      {"user marker 2: name of 64 bytes exceeds the compiled capacity of 63",
       [](Tables& t) { t.user_markers[2] = std::string(64, 'c'); }},
      {"user marker 2: name contains the control character 0x09", [](Tables& t) { t.user_markers[2] = "C\t7"; }},
      {"user marker 3 'C7' repeats user marker 2", [](Tables& t) { t.user_markers[3] = "C7"; }},
      {"0 user root markers: at least 1 needed", [](Tables& t) { t.user_root_markers.clear(); }},
      {"user root marker 1 is 7, not below the 7 user markers", [](Tables& t) { t.user_root_markers[1] = 7; }},
      {"user root marker 1 (5) repeats user root marker 0", [](Tables& t) { t.user_root_markers[1] = 5; }},
      {"user_reference_size_mm is 0, not finite, > 0 and <= 100000 (mm)",
       [](Tables& t) { t.user_reference_size_mm = 0.0f; }},
      {"user_reference_size_mm is nan, not finite, > 0 and <= 100000 (mm)",
       [](Tables& t) { t.user_reference_size_mm = kNaN; }},
      {"0 user size pairs: at least 1 needed", [](Tables& t) { t.user_size_pairs.clear(); }},
      {"33 user size pairs exceed the compiled capacity of 32",
       [](Tables& t) { t.user_size_pairs.resize(kMaxSizePairs + 1, t.user_size_pairs[0]); }},
      {"user size pair 1: marker a 7 is not below the 7 user markers", [](Tables& t) { t.user_size_pairs[1].a = 7; }},
      {"user size pair 2: marker b 9 is not below the 7 user markers", [](Tables& t) { t.user_size_pairs[2].b = 9; }},
      {"user size pair 0: joins marker 1 to itself", [](Tables& t) { t.user_size_pairs[0].a = 1; }},
      {"user size pair 1: reference_length_mm is -5, not finite, > 0 and <= 100000 (mm)",
       [](Tables& t) { t.user_size_pairs[1].reference_length_mm = -5.0f; }},
      {"0 actor markers: at least 1 needed", [](Tables& t) { t.actor_markers.clear(); }},
      {"actor marker 1 'head' repeats actor marker 0", [](Tables& t) { t.actor_markers[1] = "head"; }},
      {"0 actor groups: at least 1 needed",
       [](Tables& t) {
         t.actor_groups.clear();
         t.actor_group_markers.clear();
       }},
      {"33 actor groups exceed the compiled capacity of 32",
       [](Tables& t) {
         for (std::size_t g = t.actor_groups.size(); g <= kMaxGroups; ++g) {
           t.actor_groups.push_back("group" + std::to_string(g));
           t.actor_group_markers.push_back({0});
         }
       }},
      {"actor_group_markers has 2 entries; actor groups = 3", [](Tables& t) { t.actor_group_markers.pop_back(); }},
      {"actor group 2 'head' repeats actor group 0", [](Tables& t) { t.actor_groups[2] = "head"; }},
      {"actor group 1 'hands': 0 markers: at least 1 needed", [](Tables& t) { t.actor_group_markers[1].clear(); }},
      {"actor group 1 'hands': marker 1 is 6, not below the 6 actor markers",
       [](Tables& t) { t.actor_group_markers[1][1] = 6; }},
      {"actor group 2 'feet': marker 1 (5) repeats marker 0", [](Tables& t) { t.actor_group_markers[2][1] = 5; }},
      {"0 motions: at least 1 needed", [](Tables& t) { t.motions.clear(); }},
      {"17 motions exceed the compiled capacity of 16",
       [](Tables& t) {
         while (t.motions.size() <= kMaxMotions) {
           t.motions.push_back(t.motions[0]);
           t.motions.back().name = "copy " + std::to_string(t.motions.size());
         }
       }},
      {"motion 2: empty name", [](Tables& t) { t.motions[2].name.clear(); }},
      {"motion 2 'motion-0' repeats the name of motion 0", [](Tables& t) { t.motions[2].name = "motion-0"; }},
      {"motion 0 'motion-0': 0 actor frames: at least 1 needed", [](Tables& t) { t.motions[0].actor_frames = 0; }},
      {"motion 0 'motion-0': 8193 actor frames exceed the compiled capacity of 8192",
       [](Tables& t) { t.motions[0].actor_frames = kMaxActorFrames + 1; }},
      {"motion 0 'motion-0': actor_positions has " + n(positions0 - 1) +
           " entries; actor_frames x actor markers x 3 = " + n(positions0),
       [](Tables& t) { t.motions[0].actor_positions.pop_back(); }},
      {"motion 0 'motion-0': actor_positions[4] is -inf, not finite or NaN",
       [](Tables& t) { t.motions[0].actor_positions[4] = -kInf; }},
      {"motion 1 'motion-1': 0 primitives: at least 1 needed", [](Tables& t) { t.motions[1].primitives.clear(); }},
      {"motion 1 'motion-1': 33 primitives exceed the compiled capacity of 32",
       [](Tables& t) {
         auto& prims = t.motions[1].primitives;
         while (prims.size() <= kMaxPrimitivesPerMotion) prims.push_back(prims.back());
       }},
      {"motion 1 'motion-1': primitive 2: empty name", [&](Tables& t) { prim(t).name.clear(); }},
      {"motion 1 'motion-1': primitive 2 'stroke 2': starts at actor frame " + n(end1 - 1) +
           ", before the previous primitive ends (" + n(end1) + ")",
       [&](Tables& t) { prim(t).actor_start = t.motions[1].primitives[1].actor_end - 1; }},
      {"primitive 2 'stroke 2': actor frames [" + n(start) + ", " + n(start) + ") are empty",
       [&](Tables& t) { prim(t).actor_end = prim(t).actor_start; }},
      {"primitive 2 'stroke 2': ends at actor frame " + n(frames1 + 1) + ", beyond the motion's " + n(frames1),
       [&](Tables& t) { prim(t).actor_end = t.motions[1].actor_frames + 1; }},
      {"primitive 2 'stroke 2': objective group 3 is not below the 3 actor groups",
       [&](Tables& t) { prim(t).objective_group = 3; }},
      {"primitive 2 'stroke 2': 0 variables: at least 1 needed", [&](Tables& t) { prim(t).variables.clear(); }},
      {"motion 0 'motion-0': primitive 0 'stroke 0': 7 variables exceed the compiled capacity of 6",
       [](Tables& t) {
         t.motions[0].primitives[0].variables.push_back({6, 2});
       }},
      {"primitive 2 'stroke 2': variable 1 marker 7 is not below the 7 user markers",
       [&](Tables& t) { prim(t).variables[1].marker = 7; }},
      {"primitive 2 'stroke 2': variable 1 axis 3 is not 0, 1 or 2", [&](Tables& t) { prim(t).variables[1].axis = 3; }},
      {"primitive 2 'stroke 2': variable 2 repeats variable 0",
       [&](Tables& t) { prim(t).variables[2] = prim(t).variables[0]; }},
      {"primitive 2 'stroke 2': subsets has 6 entries; 2^variables - 1 = 7",
       [&](Tables& t) { prim(t).subsets.pop_back(); }},
      {"primitive 2 'stroke 2': subset 3 (mask 4) coefficient 0 is 1.5, but variable 0 is not in the subset (must be "
       "0)",
       [&](Tables& t) { prim(t).subsets[3].coefficient[0] = 1.5; }},
      {"primitive 2 'stroke 2': subset 6 (mask 7) coefficient 3 is -2, but variable 3 is not in the subset (must be 0)",
       [&](Tables& t) { prim(t).subsets[6].coefficient[3] = -2.0; }},
      {"primitive 2 'stroke 2': subset 1 (mask 2) intercept is inf, not finite",
       [&](Tables& t) { prim(t).subsets[1].intercept = kInf; }},
      {"primitive 2 'stroke 2': subset 1 (mask 2) coefficient 1 is nan, not finite",
       [&](Tables& t) { prim(t).subsets[1].coefficient[1] = std::nan(""); }},
      {"primitive 2 'stroke 2': subset 1 (mask 2) r2 is nan, not finite",
       [&](Tables& t) { prim(t).subsets[1].r2 = kNaN; }},
      {"primitive 2 'stroke 2': subset 1 (mask 2) residual_sd is -0.5, not finite and >= 0",
       [&](Tables& t) { prim(t).subsets[1].residual_sd = -0.5f; }},
      {"primitive 2 'stroke 2': objective has " + n(end - start + 1) +
           " entries; actor_end - actor_start = " + n(end - start),
       [&](Tables& t) { prim(t).objective.push_back(1.0f); }},
      {"primitive 2 'stroke 2': objective[1] is nan, not finite", [&](Tables& t) { prim(t).objective[1] = kNaN; }},
      {"primitive 2 'stroke 2': by_objective has " + n(end - start - 1) +
           " entries; actor_end - actor_start = " + n(end - start),
       [&](Tables& t) { prim(t).by_objective.pop_back(); }},
      {"primitive 2 'stroke 2': by_objective[0] is frame " + n(start - 1) + ", outside the primitive's [" + n(start) +
           ", " + n(end) + ")",
       [&](Tables& t) { prim(t).by_objective[0] = prim(t).actor_start - 1; }},
      {"primitive 2 'stroke 2': by_objective[1] repeats frame",
       [&](Tables& t) { prim(t).by_objective[1] = prim(t).by_objective[0]; }},
      {"primitive 2 'stroke 2': by_objective is not sorted by objective at [1]",
       [&](Tables& t) { std::swap(prim(t).by_objective.front(), prim(t).by_objective.back()); }},
      {"primitive 2 'stroke 2': 0 reference frames: at least 1 needed",
       [&](Tables& t) { prim(t).reference_frames = 0; }},
      {"primitive 2 'stroke 2': 2049 reference frames exceed the compiled capacity of 2048",
       [&](Tables& t) { prim(t).reference_frames = kMaxReferenceFrames + 1; }},
      {"primitive 2 'stroke 2': reference has", [&](Tables& t) { prim(t).reference.push_back(0.0f); }},
      {"primitive 2 'stroke 2': reference[3] is inf, not finite or NaN",
       [&](Tables& t) { prim(t).reference[3] = kInf; }},
      {"primitive 2 'stroke 2': reference_actor_frames has",
       [&](Tables& t) { prim(t).reference_actor_frames.pop_back(); }},
      {"primitive 2 'stroke 2': reference_actor_frames[0] is frame " + n(end) + ", outside the primitive's [" +
           n(start) + ", " + n(end) + ")",
       [&](Tables& t) { prim(t).reference_actor_frames[0] = prim(t).actor_end; }},
      {"primitive 2 'stroke 2': reference_actor_frames[1] is frame " + n(start) + ", before the frame " + n(start + 1) +
           " of the reference frame before it",
       [&](Tables& t) {
         prim(t).reference_actor_frames[0] = prim(t).actor_start + 1;
         prim(t).reference_actor_frames[1] = prim(t).actor_start;
       }},
      {"primitive 2 'stroke 2': r2 is inf, not finite", [&](Tables& t) { prim(t).r2 = kInf; }},
      {"primitive 2 'stroke 2': adjusted_r2 is nan, not finite", [&](Tables& t) { prim(t).adjusted_r2 = kNaN; }},
      {"primitive 2 'stroke 2': residual_sd is -1, not finite and >= 0",
       [&](Tables& t) { prim(t).residual_sd = -1.0f; }},
      {"primitive 2 'stroke 2': predictive_r2 is -inf, not finite or NaN",
       [&](Tables& t) { prim(t).predictive_r2 = -kInf; }},
  };
  const auto dir = temp_folder("refusals");
  const std::string path = (dir / "tables.bin").string();
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    Tables t = rich_tables();
    c.spoil(t);
    const std::string problem = validate_tables(t);
    EXPECT_NE(problem.find(c.message), std::string::npos) << problem;
    try {
      write_file_atomically(path, encode_tables(t));
      ADD_FAILURE() << "written";
    } catch (const std::invalid_argument& error) {
      EXPECT_EQ(std::string(error.what()), problem);
    }
    EXPECT_TRUE(folder_entries(dir).empty());
  }
}

// ---------------------------------------------------------------------------------
// Files on disk.

TEST(Tables, AtomicWriteReplacesTheFileAndLeavesNoTemporary) {
  const auto dir = temp_folder("atomic");
  const std::string path = (dir / "tables.bin").string();
  write_file_atomically(path, encode_tables(generated_tables({{2}}, 1)));
  const Tables second = generated_tables({{3, 1}, {5}}, 2);
  write_file_atomically(path, encode_tables(second));
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"tables.bin"});
  expect_same(read_tables(path), second);
}

TEST(Tables, WriteIntoAReadOnlyFolderFailsAndKeepsTheOldFile) {
  const auto dir = temp_folder("read-only");
  const std::string path = (dir / "tables.bin").string();
  const Tables old_tables = generated_tables({{2}}, 3);
  write_file_atomically(path, encode_tables(old_tables));
  const std::string old_bytes = slurp(path);
  std::filesystem::permissions(dir, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec |
                                        std::filesystem::perms::group_read | std::filesystem::perms::group_exec |
                                        std::filesystem::perms::others_read | std::filesystem::perms::others_exec);
  // In a child process, so that a root test run can drop to an unprivileged user, for
  // whom a read-only folder is read-only (root writes anywhere).
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(3);
    try {
      write_file_atomically(path, encode_tables(rich_tables()));
    } catch (const InputError& error) {
      ::_exit(std::string(error.what()).find(path) != std::string::npos ? 0 : 4);
    } catch (...) {
      ::_exit(2);
    }
    ::_exit(1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  std::filesystem::permissions(dir, std::filesystem::perms::owner_all, std::filesystem::perm_options::add);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: written anyway, 2: not an InputError, 3: setuid failed, 4: no path";
  EXPECT_EQ(slurp(path), old_bytes);
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"tables.bin"});
  expect_same(read_tables(path), old_tables);
}

TEST(Tables, MissingFileIsRefusedNamingIt) {
  const std::string path = (temp_folder("missing") / "absent.bin").string();
  try {
    read_tables(path);
    ADD_FAILURE() << "read a missing file";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), path);
    EXPECT_NE(std::string(error.what()).find("cannot open"), std::string::npos) << error.what();
  }
}

// Writes the fuzz seeds of tests/fuzz/corpus/tables (run by hand:
// KATA_TABLES_SEED_DIR=tests/fuzz/corpus/tables engine_tests
//   --gtest_also_run_disabled_tests --gtest_filter='TablesFuzzSeeds.*').
TEST(TablesFuzzSeeds, DISABLED_WriteSeedCorpus) {
  const char* folder = std::getenv("KATA_TABLES_SEED_DIR");
  ASSERT_NE(folder, nullptr) << "set KATA_TABLES_SEED_DIR to the corpus folder";
  ASSERT_TRUE(std::filesystem::is_directory(folder)) << folder;
  const std::vector<std::pair<std::string, std::string>> seeds = {
      {"minimal.tables", hand_build(Shape{}).bytes},
      {"two_motions_two_primitives.tables",
       hand_build(Shape{.motions = 2, .primitives = 2, .variables = 2, .actor_frames = 8}).bytes},
      {"nan_reference_three_variables.tables", encode_tables(generated_tables({{1, 3}}, 11))},
  };
  for (const auto& [name, bytes] : seeds) {
    std::ofstream out(std::filesystem::path(folder) / name, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    ASSERT_TRUE(out.good()) << name;
  }
}

}  // namespace
}  // namespace kata
