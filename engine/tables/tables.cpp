#include "engine/tables/tables.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include <zlib.h>

#include "engine/io/byte_cursor.hpp"
#include "engine/io/input_error.hpp"

namespace kata {

namespace {

// The header (docs/tables-format.md): magic, version, content size, CRC of the content.
constexpr std::string_view kMagic = kTablesMagic;
constexpr std::size_t kVersionOffset = 12;
constexpr std::size_t kContentBytesOffset = 16;
constexpr std::size_t kCrcOffset = 20;
constexpr std::size_t kHeaderBytes = 24;

// Encoded sizes, for the "does this count fit in the bytes left" checks. The least
// sizes are lower bounds of a record with every list at its minimum length of 1.
constexpr std::size_t kFloatBytes = 4;
constexpr std::size_t kLeastNameBytes = 1 + 1;
constexpr std::size_t kIndexBytes = 2;
constexpr std::size_t kVariableBytes = 2 + 1;
constexpr std::size_t kSizePairBytes = 2 + 2 + 4;
constexpr std::size_t kSubsetBytes = 8 + 8 * kMaxVariables + 4 + 4;
constexpr std::size_t kLeastGroupBytes = kLeastNameBytes + 2 + kIndexBytes;
constexpr std::size_t kLeastPrimitiveBytes = kLeastNameBytes + 4 + 4 + 2 + 2 + kVariableBytes + kSubsetBytes +
                                             kFloatBytes + 4 + 4 + 3 * kFloatBytes + 4 * kFloatBytes;
constexpr std::size_t kLeastMotionBytes = kLeastNameBytes + 4 + 3 * kFloatBytes + 2 + kLeastPrimitiveBytes;

// The largest content the capacities allow (names at full length are negligible beside
// the arrays): it must stay readable by read_file_bytes.
constexpr std::size_t kMaxPrimitiveBytes =
    64 + 4 + 4 + 2 + 2 + kMaxVariables * kVariableBytes + ((std::size_t{1} << kMaxVariables) - 1) * kSubsetBytes +
    kMaxActorFrames * 8 + 4 + kMaxReferenceFrames * kMaxMarkers * 3 * kFloatBytes + 4 * kFloatBytes;
constexpr std::size_t kMaxMotionBytes =
    64 + 4 + kMaxActorFrames * kMaxMarkers * 3 * kFloatBytes + 2 + kMaxPrimitivesPerMotion * kMaxPrimitiveBytes;
constexpr std::size_t kMaxContentBytes = 8 + 3 * (2 + kMaxMarkers * 64) + 4 + 2 + kMaxSizePairs * kSizePairBytes + 2 +
                                         kMaxGroups * (64 + 2 + kMaxMarkers * 2) + 2 + kMaxMotions * kMaxMotionBytes;
static_assert(kHeaderBytes + kMaxContentBytes <= kMaxInputFileBytes, "a full tables file must stay readable");

std::uint32_t crc_of(std::string_view content) {
  return static_cast<std::uint32_t>(crc32_z(0UL, reinterpret_cast<const Bytef*>(content.data()), content.size()));
}

std::string hex32(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08X", static_cast<unsigned>(value));
  return text;
}

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  return text;
}

std::string str(std::size_t value) { return std::to_string(value); }

// "where: text", or just text at the top level.
std::string at(const std::string& where, const std::string& text) { return where.empty() ? text : where + ": " + text; }

std::string count_problem(std::size_t n, std::size_t least, std::size_t capacity, const std::string& noun) {
  if (n < least) return str(n) + " " + noun + ": at least " + str(least) + " needed";
  if (n > capacity) return str(n) + " " + noun + " exceed the compiled capacity of " + str(capacity);
  return "";
}

std::string name_length_problem(std::size_t length) {
  if (length == 0) return "empty name";
  if (length > kMaxNameLength) {
    return "name of " + str(length) + " bytes exceeds the compiled capacity of " + str(kMaxNameLength);
  }
  return "";
}

std::string name_problem(std::string_view name) {
  if (std::string problem = name_length_problem(name.size()); !problem.empty()) return problem;
  for (const char c : name) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7F) {
      char text[8];
      std::snprintf(text, sizeof text, "0x%02X", static_cast<unsigned>(byte));
      return std::string("name contains the control character ") + text;
    }
  }
  return "";
}

// The two directions of the one walk over the layout below. The walk states every
// field in file order and every rule once; the Decoder reads fields and refuses with an
// InputError at the byte of the field a rule concerns, the Encoder checks the same
// rules on a Tables in memory (std::invalid_argument) and writes, or only counts bytes.

class Decoder {
 public:
  explicit Decoder(ByteCursor& in) : in_(in) {}

  void u8(std::uint8_t& v) {
    mark();
    v = in_.u8();
  }
  void u16(std::uint16_t& v) {
    mark();
    v = in_.u16(Endian::kLittle);
  }
  void u32(std::uint32_t& v) {
    mark();
    v = in_.u32(Endian::kLittle);
  }
  void f32(float& v) {
    mark();
    v = std::bit_cast<float>(in_.u32(Endian::kLittle));
  }
  void f64(double& v) {
    mark();
    const std::uint64_t low = in_.u32(Endian::kLittle);
    const std::uint64_t high = in_.u32(Endian::kLittle);
    v = std::bit_cast<double>(low | (high << 32));
  }

  template <class Describe>
  void name(std::string& s, Describe&& where) {
    mark();
    const std::size_t length = in_.u8();
    // Checked before the bytes are read, so that a long length is reported as such
    // and not as a truncation.
    const std::string length_problem = name_length_problem(length);
    if (!length_problem.empty()) fail(at(where(), length_problem));
    s = std::string(in_.text(length));
    require(name_problem(s).empty(), [&] { return at(where(), name_problem(s)); });
  }

  // A u16 count of a list, checked against its bounds and the bytes left before the
  // list is sized.
  template <class List>
  std::size_t count(List& list, std::size_t least, std::size_t capacity, std::size_t least_item_bytes,
                    const std::string& where, const std::string& noun) {
    std::uint16_t n = 0;
    u16(n);
    const std::string problem = count_problem(n, least, capacity, noun);
    if (!problem.empty()) fail(at(where, problem));
    if (n * least_item_bytes > in_.remaining()) {
      fail(at(where, str(n) + " " + noun + " need at least " + str(n * least_item_bytes) + " bytes, " +
                         str(in_.remaining()) + " left"));
    }
    list.resize(n);
    return n;
  }

  // A list whose length n follows from fields read before it.
  template <class List>
  void sized(List& list, std::size_t n, std::size_t item_bytes, const std::string& what, const std::string& rule) {
    mark();
    if (n * item_bytes > in_.remaining()) {
      fail(what + " (" + rule + " = " + str(n) + " entries) need " + str(n * item_bytes) + " bytes, " +
           str(in_.remaining()) + " left");
    }
    list.resize(n);
  }

  template <class Message>
  void require(bool ok, Message&& message) {
    if (!ok) fail(message());
  }

 private:
  void mark() { field_ = in_.offset(); }
  [[noreturn]] void fail(const std::string& message) const { in_.fail_at(field_, message); }

  ByteCursor& in_;
  std::size_t field_ = 0;  // where the field the next rule concerns starts
};

class Encoder {
 public:
  // out == nullptr: check and count bytes only.
  explicit Encoder(std::string* out) : out_(out) {}

  std::size_t bytes() const { return bytes_; }

  void u8(std::uint8_t v) { put(v, 1); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void f32(float v) { put(std::bit_cast<std::uint32_t>(v), 4); }
  void f64(double v) { put(std::bit_cast<std::uint64_t>(v), 8); }

  template <class Describe>
  void name(const std::string& s, Describe&& where) {
    require(name_problem(s).empty(), [&] { return at(where(), name_problem(s)); });
    u8(static_cast<std::uint8_t>(s.size()));
    if (out_ != nullptr) out_->append(s);
    bytes_ += s.size();
  }

  template <class List>
  std::size_t count(const List& list, std::size_t least, std::size_t capacity, std::size_t /*least_item_bytes*/,
                    const std::string& where, const std::string& noun) {
    const std::string problem = count_problem(list.size(), least, capacity, noun);
    require(problem.empty(), [&] { return at(where, problem); });
    u16(static_cast<std::uint16_t>(list.size()));
    return list.size();
  }

  template <class List>
  void sized(const List& list, std::size_t n, std::size_t /*item_bytes*/, const std::string& what,
             const std::string& rule) {
    require(list.size() == n, [&] { return what + " has " + str(list.size()) + " entries; " + rule + " = " + str(n); });
  }

  template <class Message>
  void require(bool ok, Message&& message) {
    if (!ok) throw std::invalid_argument(message());
  }

 private:
  void put(std::uint64_t v, std::size_t size) {
    if (out_ != nullptr) {
      for (std::size_t i = 0; i < size; ++i) out_->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
    }
    bytes_ += size;
  }

  std::string* out_;
  std::size_t bytes_ = 0;
};

// In the walk, T is Tables (decoding into it) or const Tables (encoding it), and the
// same for the nested structs.

template <class Io, class Names>
void walk_unique_name(Io& io, Names& names, std::size_t i, const std::string& singular) {
  io.name(names[i], [&] { return singular + " " + str(i); });
  for (std::size_t j = 0; j < i; ++j) {
    io.require(names[j] != names[i],
               [&] { return singular + " " + str(i) + " '" + names[i] + "' repeats " + singular + " " + str(j); });
  }
}

template <class Io, class Names>
void walk_labels(Io& io, Names& names, const std::string& singular) {
  const std::size_t n = io.count(names, 1, kMaxMarkers, kLeastNameBytes, "", singular + "s");
  for (std::size_t i = 0; i < n; ++i) walk_unique_name(io, names, i, singular);
}

// A list of distinct marker indices below `bound`.
template <class Io, class Indices>
void walk_indices(Io& io, Indices& indices, std::size_t bound, const std::string& where, const std::string& singular,
                  const std::string& target) {
  const std::size_t n = io.count(indices, 1, kMaxMarkers, kIndexBytes, where, singular + "s");
  for (std::size_t i = 0; i < n; ++i) {
    io.u16(indices[i]);
    io.require(indices[i] < bound, [&] {
      return at(where,
                singular + " " + str(i) + " is " + str(indices[i]) + ", not below the " + str(bound) + " " + target);
    });
    for (std::size_t j = 0; j < i; ++j) {
      io.require(indices[j] != indices[i], [&] {
        return at(where, singular + " " + str(i) + " (" + str(indices[i]) + ") repeats " + singular + " " + str(j));
      });
    }
  }
}

template <class Io, class Values, class Ok>
void walk_floats(Io& io, Values& values, std::size_t n, const std::string& what, const std::string& rule, Ok&& ok,
                 const char* allowed) {
  io.sized(values, n, kFloatBytes, what, rule);
  for (std::size_t i = 0; i < n; ++i) {
    io.f32(values[i]);
    io.require(ok(values[i]), [&] { return what + "[" + str(i) + "] is " + number(values[i]) + ", not " + allowed; });
  }
}

bool finite_or_nan(float v) { return !std::isinf(v); }
bool finite(double v) { return std::isfinite(v); }
bool finite_non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

template <class Io, class Value>
void walk_number(Io& io, Value& value, const std::string& what, bool (*ok)(double), const char* allowed) {
  if constexpr (sizeof(Value) == 8) {
    io.f64(value);
  } else {
    io.f32(value);
  }
  io.require(ok(value), [&] { return what + " is " + number(value) + ", not " + allowed; });
}

bool plausible_length(double v) { return std::isfinite(v) && v > 0.0 && v <= kMaxCoordinateMm; }
constexpr const char* kPlausibleLength = "finite, > 0 and <= 100000 (mm)";

template <class Io, class Subset>
void walk_subset(Io& io, Subset& subset, std::size_t index, const std::string& where) {
  const std::size_t mask = index + 1;
  const std::string what = where + ": subset " + str(index) + " (mask " + str(mask) + ")";
  walk_number(io, subset.intercept, what + " intercept", finite, "finite");
  for (std::size_t i = 0; i < kMaxVariables; ++i) {
    walk_number(io, subset.coefficient[i], what + " coefficient " + str(i), finite, "finite");
    io.require(((mask >> i) & 1U) != 0 || subset.coefficient[i] == 0.0, [&] {
      return what + " coefficient " + str(i) + " is " + number(subset.coefficient[i]) + ", but variable " + str(i) +
             " is not in the subset (must be 0)";
    });
  }
  walk_number(io, subset.r2, what + " r2", finite, "finite");
  walk_number(io, subset.residual_sd, what + " residual_sd", finite_non_negative, "finite and >= 0");
}

// One u32 of a list of the primitive's own actor frames (`list`[index]), which must lie
// in [actor_start, actor_end).
template <class Io, class Primitive>
std::uint32_t walk_frame_of_primitive(Io& io, const Primitive& p, auto& frame, const std::string& list,
                                      std::size_t index, const std::string& where) {
  io.u32(frame);
  io.require(frame >= p.actor_start && frame < p.actor_end, [&] {
    return where + ": " + list + "[" + str(index) + "] is frame " + str(frame) + ", outside the primitive's [" +
           str(p.actor_start) + ", " + str(p.actor_end) + ")";
  });
  return frame;
}

template <class Io, class Primitive>
void walk_by_objective(Io& io, Primitive& p, const std::string& where) {
  const std::size_t frames = p.actor_end - p.actor_start;
  io.sized(p.by_objective, frames, 4, where + ": by_objective", "actor_end - actor_start");
  std::vector<bool> seen(frames, false);
  for (std::size_t k = 0; k < frames; ++k) {
    const std::uint32_t frame = walk_frame_of_primitive(io, p, p.by_objective[k], "by_objective", k, where);
    io.require(!seen[frame - p.actor_start],
               [&] { return where + ": by_objective[" + str(k) + "] repeats frame " + str(frame); });
    seen[frame - p.actor_start] = true;
    if (k > 0) {
      const float before = p.objective[p.by_objective[k - 1] - p.actor_start];
      const float here = p.objective[frame - p.actor_start];
      io.require(here >= before, [&] {
        return where + ": by_objective is not sorted by objective at [" + str(k) + "] (frame " + str(frame) + ": " +
               number(here) + " mm after " + number(before) + " mm)";
      });
    }
  }
}

template <class Io, class Primitive>
void walk_reference_actor_frames(Io& io, Primitive& p, const std::string& where) {
  io.sized(p.reference_actor_frames, p.reference_frames, 4, where + ": reference_actor_frames", "reference_frames");
  for (std::size_t j = 0; j < p.reference_frames; ++j) {
    const std::uint32_t frame =
        walk_frame_of_primitive(io, p, p.reference_actor_frames[j], "reference_actor_frames", j, where);
    io.require(j == 0 || frame >= p.reference_actor_frames[j - 1], [&] {
      return where + ": reference_actor_frames[" + str(j) + "] is frame " + str(frame) + ", before the frame " +
             str(p.reference_actor_frames[j - 1]) + " of the reference frame before it";
    });
  }
}

template <class Io, class T, class Motion>
void walk_primitive(Io& io, T& t, Motion& motion, std::size_t index, const std::string& motion_where) {
  auto& p = motion.primitives[index];
  io.name(p.name, [&] { return motion_where + ": primitive " + str(index); });
  const std::string where = motion_where + ": primitive " + str(index) + " '" + p.name + "'";

  const std::uint32_t previous_end = index == 0 ? 0 : motion.primitives[index - 1].actor_end;
  io.u32(p.actor_start);
  io.require(p.actor_start >= previous_end, [&] {
    return where + ": starts at actor frame " + str(p.actor_start) + ", before the previous primitive ends (" +
           str(previous_end) + ")";
  });
  io.u32(p.actor_end);
  io.require(p.actor_end > p.actor_start,
             [&] { return where + ": actor frames [" + str(p.actor_start) + ", " + str(p.actor_end) + ") are empty"; });
  io.require(p.actor_end <= motion.actor_frames, [&] {
    return where + ": ends at actor frame " + str(p.actor_end) + ", beyond the motion's " + str(motion.actor_frames);
  });

  io.u16(p.objective_group);
  io.require(p.objective_group < t.actor_groups.size(), [&] {
    return where + ": objective group " + str(p.objective_group) + " is not below the " + str(t.actor_groups.size()) +
           " actor groups";
  });

  const std::size_t variables = io.count(p.variables, 1, kMaxVariables, kVariableBytes, where, "variables");
  for (std::size_t i = 0; i < variables; ++i) {
    auto& v = p.variables[i];
    io.u16(v.marker);
    io.require(v.marker < t.user_markers.size(), [&] {
      return where + ": variable " + str(i) + " marker " + str(v.marker) + " is not below the " +
             str(t.user_markers.size()) + " user markers";
    });
    io.u8(v.axis);
    io.require(v.axis < 3,
               [&] { return where + ": variable " + str(i) + " axis " + str(v.axis) + " is not 0, 1 or 2"; });
    for (std::size_t j = 0; j < i; ++j) {
      io.require(p.variables[j].marker != v.marker || p.variables[j].axis != v.axis,
                 [&] { return where + ": variable " + str(i) + " repeats variable " + str(j); });
    }
  }
  const std::size_t subsets = (std::size_t{1} << variables) - 1;
  io.sized(p.subsets, subsets, kSubsetBytes, where + ": subsets", "2^variables - 1");
  for (std::size_t s = 0; s < subsets; ++s) walk_subset(io, p.subsets[s], s, where);

  const std::size_t frames = p.actor_end - p.actor_start;
  walk_floats(
      io, p.objective, frames, where + ": objective", "actor_end - actor_start",
      [](float v) { return std::isfinite(v); }, "finite");
  walk_by_objective(io, p, where);

  io.u32(p.reference_frames);
  const std::string problem = count_problem(p.reference_frames, 1, kMaxReferenceFrames, "reference frames");
  io.require(problem.empty(), [&] { return where + ": " + problem; });
  walk_floats(io, p.reference, std::size_t{p.reference_frames} * t.user_markers.size() * 3, where + ": reference",
              "reference_frames x user markers x 3", finite_or_nan, "finite or NaN");
  walk_reference_actor_frames(io, p, where);

  walk_number(io, p.r2, where + ": r2", finite, "finite");
  walk_number(io, p.adjusted_r2, where + ": adjusted_r2", finite, "finite");
  walk_number(io, p.residual_sd, where + ": residual_sd", finite_non_negative, "finite and >= 0");
  walk_number(
      io, p.predictive_r2, where + ": predictive_r2", [](double v) { return !std::isinf(v); }, "finite or NaN");
}

template <class Io, class T>
void walk_motion(Io& io, T& t, std::size_t index) {
  auto& motion = t.motions[index];
  io.name(motion.name, [&] { return "motion " + str(index); });
  for (std::size_t j = 0; j < index; ++j) {
    io.require(t.motions[j].name != motion.name,
               [&] { return "motion " + str(index) + " '" + motion.name + "' repeats the name of motion " + str(j); });
  }
  const std::string where = "motion " + str(index) + " '" + motion.name + "'";

  io.u32(motion.actor_frames);
  const std::string problem = count_problem(motion.actor_frames, 1, kMaxActorFrames, "actor frames");
  io.require(problem.empty(), [&] { return where + ": " + problem; });
  walk_floats(io, motion.actor_positions, std::size_t{motion.actor_frames} * t.actor_markers.size() * 3,
              where + ": actor_positions", "actor_frames x actor markers x 3", finite_or_nan, "finite or NaN");

  const std::size_t primitives =
      io.count(motion.primitives, 1, kMaxPrimitivesPerMotion, kLeastPrimitiveBytes, where, "primitives");
  for (std::size_t p = 0; p < primitives; ++p) walk_primitive(io, t, motion, p, where);
}

template <class Io, class T>
void walk_tables(Io& io, T& t) {
  walk_number(
      io, t.rate_hz, "rate_hz", [](double v) { return std::isfinite(v) && v > 0.0 && v <= kMaxTablesRateHz; },
      "finite, > 0 and <= 2000 Hz");
  walk_labels(io, t.user_markers, "user marker");
  walk_indices(io, t.user_root_markers, t.user_markers.size(), "", "user root marker", "user markers");
  walk_number(io, t.user_reference_size_mm, "user_reference_size_mm", plausible_length, kPlausibleLength);
  const std::size_t pairs = io.count(t.user_size_pairs, 1, kMaxSizePairs, kSizePairBytes, "", "user size pairs");
  for (std::size_t i = 0; i < pairs; ++i) {
    auto& pair = t.user_size_pairs[i];
    const std::string where = "user size pair " + str(i);
    io.u16(pair.a);
    io.require(pair.a < t.user_markers.size(), [&] {
      return where + ": marker a " + str(pair.a) + " is not below the " + str(t.user_markers.size()) + " user markers";
    });
    io.u16(pair.b);
    io.require(pair.b < t.user_markers.size(), [&] {
      return where + ": marker b " + str(pair.b) + " is not below the " + str(t.user_markers.size()) + " user markers";
    });
    io.require(pair.a != pair.b, [&] { return where + ": joins marker " + str(pair.a) + " to itself"; });
    walk_number(io, pair.reference_length_mm, where + ": reference_length_mm", plausible_length, kPlausibleLength);
  }
  walk_labels(io, t.actor_markers, "actor marker");

  const std::size_t groups = io.count(t.actor_groups, 1, kMaxGroups, kLeastGroupBytes, "", "actor groups");
  io.sized(t.actor_group_markers, groups, 0, "actor_group_markers", "actor groups");
  for (std::size_t g = 0; g < groups; ++g) {
    walk_unique_name(io, t.actor_groups, g, "actor group");
    walk_indices(io, t.actor_group_markers[g], t.actor_markers.size(),
                 "actor group " + str(g) + " '" + t.actor_groups[g] + "'", "marker", "actor markers");
  }

  const std::size_t motions = io.count(t.motions, 1, kMaxMotions, kLeastMotionBytes, "", "motions");
  for (std::size_t m = 0; m < motions; ++m) walk_motion(io, t, m);
}

// Encodes the content; throws std::invalid_argument on the first broken rule.
std::string encode_content(const Tables& t) {
  Encoder counter(nullptr);
  walk_tables(counter, t);
  std::string content;
  content.reserve(counter.bytes());
  Encoder writer(&content);
  walk_tables(writer, t);
  return content;
}

void put_u32(std::string& out, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

}  // namespace

std::string validate_tables(const Tables& t) {
  try {
    Encoder counter(nullptr);
    walk_tables(counter, t);
  } catch (const std::invalid_argument& problem) {
    return problem.what();
  }
  return "";
}

std::string encode_tables(const Tables& t) {
  const std::string content = encode_content(t);
  std::string file;
  file.reserve(kHeaderBytes + content.size());
  file.append(kMagic);
  put_u32(file, kTablesVersion);
  put_u32(file, static_cast<std::uint32_t>(content.size()));
  put_u32(file, crc_of(content));
  file.append(content);
  return file;
}

Tables parse_tables(std::string_view bytes, const std::string& file) {
  ByteCursor in(bytes, file);
  const std::size_t magic_present = std::min(bytes.size(), kMagic.size());
  if (bytes.substr(0, magic_present) != kMagic.substr(0, magic_present)) {
    in.fail_at(0, "not a kata tables file (it does not start with the magic \"kata-tables\\0\")");
  }
  if (bytes.size() < kHeaderBytes) {
    in.fail_at(bytes.size(),
               "truncated: the header needs " + str(kHeaderBytes) + " bytes, the file has " + str(bytes.size()));
  }
  in.seek(kVersionOffset);
  const std::uint32_t version = in.u32(Endian::kLittle);
  if (version > kTablesVersion) {
    in.fail_at(kVersionOffset,
               "version " + str(version) + " is newer than this kata (reads version " + str(kTablesVersion) + ")");
  }
  if (version < kTablesVersion) {
    in.fail_at(kVersionOffset, "version " + str(version) + " is not a tables version (this kata reads version " +
                                   str(kTablesVersion) + ")");
  }
  const std::size_t declared = in.u32(Endian::kLittle);
  const std::size_t present = bytes.size() - kHeaderBytes;
  if (present < declared) {
    in.fail_at(bytes.size(), "truncated: the header (byte " + str(kContentBytesOffset) + ") declares " + str(declared) +
                                 " content bytes, the file has " + str(present));
  }
  if (present > declared) {
    in.fail_at(kHeaderBytes + declared,
               str(present - declared) + " bytes after the end of the content (the header, byte " +
                   str(kContentBytesOffset) + ", declares " + str(declared) + " content bytes)");
  }
  const std::uint32_t stored_crc = in.u32(Endian::kLittle);
  const std::uint32_t content_crc = crc_of(bytes.substr(kHeaderBytes));
  if (stored_crc != content_crc) {
    in.fail_at(kCrcOffset,
               "CRC mismatch (file says " + hex32(stored_crc) + ", content gives " + hex32(content_crc) + ")");
  }

  Tables tables;
  Decoder decoder(in);
  walk_tables(decoder, tables);
  if (in.remaining() != 0) in.fail(str(in.remaining()) + " bytes after the last motion, inside the declared content");
  return tables;
}

Tables read_tables(const std::string& path) {
  // The magic first: a large file of another kind is refused without being read.
  return parse_tables(read_file_bytes(path, kMaxInputFileBytes, kMagic,
                                      "not a kata tables file (it does not start with the magic \"kata-tables\\0\")"),
                      path);
}

}  // namespace kata
