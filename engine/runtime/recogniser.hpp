#pragma once
// Recognition (method section 8): which primitive of which motion the user is
// performing, from the normalised coordinates of the live frame. Every recogniser is
// built once from the tables (all its arrays sized there) and then stepped once per
// frame without allocating, throwing or locking. One contract test runs against all.
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "engine/tables/tables.hpp"

namespace kata {

// A primitive of the tables, flattened over motions: candidate c of a recogniser.
struct PrimitiveRef {
  std::uint16_t motion = 0;
  std::uint16_t primitive = 0;
};

struct Recognition {
  bool valid = false;                 // false until the recogniser has decided anything
  PrimitiveRef primitive;             // the recognised primitive
  std::uint32_t reference_frame = 0;  // best-matching frame of its reference pattern
  float distance = 0.0f;              // mean per-valid-marker distance of that match, mm
};

class Recogniser {
 public:
  virtual ~Recogniser() = default;
  virtual std::string_view name() const = 0;
  // Forgets all history (a new user, a new sequence).
  virtual void reset() noexcept = 0;
  // One live frame: coordinates[3 m + axis] as root_relative_coordinates gives them for
  // the tables' user markers (NaN = invalid). A frame with every marker invalid must not
  // change the decision. noexcept, no allocation.
  virtual Recognition step(std::span<const double> coordinates) noexcept = 0;
};

enum class RecogniserKind {
  kInstant,    // the paper's equation 2: the current frame only
  kOnePassDp,  // Ney 1984, decided by trace-back with a lag
  kSmoothed,   // kata's: the instant matcher's speed without its spurious switches
};

struct RecogniserParams {
  RecogniserKind kind = RecogniserKind::kSmoothed;
  int one_pass_dp_lag = 3;  // frames between the input and the trace-back decision
  // kSmoothed (smoothed_matcher.hpp): the weight a in [0, 1) of the past in each
  // path's cost (an exponentially forgotten mean of d, memory about 1 / (1 - a)
  // frames), and how many mm another motion's cost must undercut the current one's by
  // before the recognised motion changes (0: none; docs/runtime.md shows what a margin
  // costs in delay).
  float smoothed_memory = 0.95f;
  float smoothed_switch_margin_mm = 0.0f;
  // kSmoothed: the primitive within the recognised motion is chosen on pose and
  // velocity (smoothed_matcher.hpp); the velocity difference counts as the pose
  // difference it would make over this horizon, s. 0 = pose only (as the motion).
  // docs/runtime.md ("Recognition") has what 0.25 s and 0.5 s measured.
  float smoothed_velocity_horizon_s = 0.25f;
};

// Builds a recogniser over every primitive's reference pattern. tables must have passed
// validate_tables and outlive the recogniser. Allocates (load time only). Throws
// std::invalid_argument, naming the parameter, for parameters out of range.
std::unique_ptr<Recogniser> make_recogniser(const Tables& tables, const RecogniserParams& params);

std::string_view to_string(RecogniserKind kind);

}  // namespace kata
