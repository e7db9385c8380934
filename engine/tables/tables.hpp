#pragma once
// The tables file: everything `kata train` learns offline and the real-time engine
// loads once at start and never recomputes (actor poses indexed by the objective
// variable, the regressions of every variable subset, the recognition patterns, the
// body-size reference).
// Byte layout, checks and versioning: docs/tables-format.md.
//
// Units: positions and the objective variable in millimetres, root-relative where the
// field says so; frame indices at Tables::rate_hz. A NaN coordinate marks an invalid
// (occluded) marker; it is the only non-finite value the file may hold.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/frame.hpp"

namespace kata {

// The layout version this kata writes and the only one it reads. A file of a newer
// version is refused, never guessed at.
inline constexpr std::uint32_t kTablesVersion = 3;

// Compile-time capacities: the loader refuses a file beyond any of them, so the engine
// can size its buffers once at start. Marker counts are bounded by kMaxMarkers.
inline constexpr std::size_t kMaxMotions = 16;
inline constexpr std::size_t kMaxPrimitivesPerMotion = 32;  // the most that keeps a full tables file under 1 GiB
inline constexpr std::size_t kMaxVariables = 6;
inline constexpr std::size_t kMaxActorFrames = 8192;      // per motion
inline constexpr std::size_t kMaxReferenceFrames = 2048;  // per primitive
inline constexpr std::size_t kMaxGroups = 32;
inline constexpr std::size_t kMaxNameLength = 63;  // bytes, every name and label
inline constexpr std::size_t kMaxSizePairs = 32;   // the body-size measure's marker pairs
// The fastest frame rate a tables file may state: the full rate of the fastest optical
// marker cameras (2 kHz). A larger one is refused before anything is sized by it
// (kata eval resamples a recording to it: 1 MHz made a 10 s take 2.7 GB).
inline constexpr double kMaxTablesRateHz = 2000.0;

// A root-relative coordinate of the user: user marker `marker` (index into
// Tables::user_markers), axis 0 = x, 1 = y, 2 = z.
struct VariableRef {
  std::uint16_t marker = 0;
  std::uint8_t axis = 0;
};

// The regression on one subset of a primitive's variables, for frames where only those
// are valid: y (mm) = intercept (mm) + sum of coefficient[i] (mm per mm) x variable i
// (mm) over the variables i in the subset. Coefficients of variables outside the
// subset (and beyond the primitive's variable count) are exactly 0.
struct SubsetRegression {
  double intercept = 0.0;
  std::array<double, kMaxVariables> coefficient{};
  float r2 = 0.0f;           // coefficient of determination on the training pairs
  float residual_sd = 0.0f;  // mm, >= 0
};

// Two user markers on one rigid body part (their distance held still over the training
// takes): the body-size measure compares their live distance with reference_length_mm,
// the distance at the tables' reference size (engine/runtime/user_coordinates.hpp).
struct SizePair {
  std::uint16_t a = 0, b = 0;        // indices into Tables::user_markers, a != b
  float reference_length_mm = 0.0f;  // mm, finite, > 0, <= kMaxCoordinateMm
};

// One moving primitive (simple motion) of a motion.
struct PrimitiveTable {
  std::string name;
  std::uint32_t actor_start = 0;       // first actor frame of the primitive
  std::uint32_t actor_end = 0;         // one past its last actor frame: frames [start, end)
  std::uint16_t objective_group = 0;   // index into Tables::actor_groups: the group whose travel is y
  std::vector<VariableRef> variables;  // 1..kMaxVariables, distinct
  // 2^variables.size() - 1 regressions; subsets[mask - 1] uses the variables whose bit
  // is set in mask (bit i = variables[i]); the last one uses them all.
  std::vector<SubsetRegression> subsets;
  std::vector<float> objective;  // mm, finite: y of actor frame actor_start + k at [k]
  // The actor frames [start, end) in ascending order of objective (ties in any order):
  // a permutation of [start, end), absolute frame indices of the motion.
  std::vector<std::uint32_t> by_objective;
  std::uint32_t reference_frames = 0;  // 1..kMaxReferenceFrames
  // The user's reference pattern for recognition: [frame][user marker][axis], that is
  // reference_frames x user_markers x 3 values, root-relative mm at the reference
  // body size (Tables::user_reference_size_mm), NaN = invalid.
  std::vector<float> reference;
  // The actor frame training paired with each reference frame (the median of the DTW
  // or sync pairs of that user frame): reference_frames entries, each in [actor_start,
  // actor_end), never decreasing. The recogniser's matched reference frame stands for
  // this actor frame (a user's take is not a uniformly stretched copy of the actor's).
  std::vector<std::uint32_t> reference_actor_frames;
  // Training report of the full-subset regression: r2 and adjusted_r2 (unitless),
  // residual_sd (mm, >= 0), predictive_r2 (on held-out takes; NaN when not measured).
  float r2 = 0.0f;
  float adjusted_r2 = 0.0f;
  float residual_sd = 0.0f;
  float predictive_r2 = 0.0f;
};

// One recorded motion of the actor and its primitives.
struct MotionTable {
  std::string name;                // unique among the motions
  std::uint32_t actor_frames = 0;  // 1..kMaxActorFrames
  // [frame][actor marker][axis]: actor_frames x actor_markers x 3 values, mm in kata's
  // axes (Z up), NaN = invalid marker.
  std::vector<float> actor_positions;
  // 1..kMaxPrimitivesPerMotion moving primitives in time order, non-overlapping
  // (start of one >= end of the previous), inside [0, actor_frames).
  std::vector<PrimitiveTable> primitives;
};

struct Tables {
  double rate_hz = 0.0;  // Hz, finite, > 0 and <= kMaxTablesRateHz: every frame index refers to this rate
  // Labels a live frame must carry, in this order (1..kMaxMarkers, distinct): the user
  // marker indices of VariableRef and of the reference patterns.
  std::vector<std::string> user_markers;
  // 1..kMaxMarkers distinct indices into user_markers: the mean of these markers is the
  // root that every user coordinate is taken relative to.
  std::vector<std::uint16_t> user_root_markers;
  // The reference body size every user coordinate of these tables is scaled to (the
  // regressions' variables and the reference patterns): mm, finite, > 0, <=
  // kMaxCoordinateMm; kata train writes the sum of the size pairs' reference lengths.
  // The run time measures a live user's body size on user_size_pairs
  // (engine/runtime/user_coordinates.hpp) and scales the coordinates by
  // user_reference_size_mm / that size.
  float user_reference_size_mm = 0.0f;
  std::vector<SizePair> user_size_pairs;   // 1..kMaxSizePairs
  std::vector<std::string> actor_markers;  // 1..kMaxMarkers distinct labels
  std::vector<std::string> actor_groups;   // 1..kMaxGroups distinct group names
  // One entry per actor group: 1..kMaxMarkers distinct indices into actor_markers.
  std::vector<std::vector<std::uint16_t>> actor_group_markers;
  std::vector<MotionTable> motions;  // 1..kMaxMotions
};

// "" when t satisfies every rule of docs/tables-format.md (the loader's checks), else
// the first problem found, in words ("motion 1 'kick': ...").
std::string validate_tables(const Tables& t);

// The file's bytes. Throws std::invalid_argument with validate_tables' message when t
// is inconsistent. The engine writes no file: kata's tools write these bytes with
// platform/linux/atomic_file, and a program embedding the run time stores them its way.
std::string encode_tables(const Tables& t);

// Parses a whole tables file. Throws InputError naming `file`, the byte offset and
// what is wrong (bad magic, newer version, truncation, CRC mismatch, a count beyond a
// capacity, an inconsistency). Never allocates more than the input can describe.
Tables parse_tables(std::string_view bytes, const std::string& file);

// Reads and parses the file at path (InputError as parse_tables, or naming the path
// when it cannot be read).
Tables read_tables(const std::string& path);

// The file's first bytes ("kata-tables" and a NUL): how a tool tells a tables file from
// a recording.
inline constexpr std::string_view kTablesMagic{"kata-tables\0", 12};

}  // namespace kata
