#pragma once
// A completed move, for games: the user finished a primitive of the recognised motion,
// or the whole motion. Produced on the control thread by the period processor and sent
// after that period's pose packet as a move-event packet (docs/protocol.md).
#include <cstdint>

#include "engine/runtime/pose_output.hpp"

namespace kata {

// MoveEvent::primitive for an event that reports the whole motion, not one primitive.
inline constexpr std::uint16_t kWholeMotion = 0xFFFE;

struct MoveEvent {
  std::uint16_t motion = kNoMotion;     // index into Tables::motions
  std::uint16_t primitive = kNoMotion;  // index into the motion's primitives, or kWholeMotion
  std::int64_t start_capture_ns = 0;    // capture time of the move's first frame (engine monotonic ns)
  std::int64_t end_capture_ns = 0;      // capture time of its last frame
  float peak_speed_mm_s = 0.0f;         // definition in docs/protocol.md, "Move events"
  float quality = 0.0f;                 // 0..1, 1 = matched the actor closely; same section
  friend bool operator==(const MoveEvent&, const MoveEvent&) = default;
};

}  // namespace kata
