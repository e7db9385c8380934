#pragma once
// The embedded default: a synthetic actor that kata generates itself, so that every
// command can be shown without a data file. A stick figure wearing the 41 markers of
// the CMU/HDM05 protocol (same labels, no prefix) performs a right straight punch from
// a guard: each joint angle moves by minimum-jerk strokes (Flash & Hogan 1985:
// s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5), so every body part's speed is the
// bell-shaped profile the method expects. Right-handed, Z up, mm; it faces +Y.
#include <vector>

#include "engine/core/recording.hpp"

namespace kata {

struct SynthActorOptions {
  double rate_hz = 120.0;  // the rate of the CMU and HDM05 recordings
  int repetitions = 1;     // punches, one after another with rest between
};

// One stroke of one joint angle: from the value it has at `start_s` to `target`,
// over `duration_s`, along the minimum-jerk profile.
struct MinimumJerkStroke {
  int dof;  // index into the actor's joint angles
  double start_s;
  double duration_s;
  double delta_deg;  // change of the angle over the stroke
};

// The punch's strokes, for tests that need the true boundaries: moving intervals are
// the unions of overlapping strokes.
std::vector<MinimumJerkStroke> punch_strokes(const SynthActorOptions& options);

// Total duration of the generated recording (s).
double punch_duration_s(const SynthActorOptions& options);

Recording synthesize_punch_actor(const SynthActorOptions& options = {});

// The minimum-jerk position profile, 0 at tau <= 0 and 1 at tau >= 1.
double minimum_jerk(double tau);

}  // namespace kata
