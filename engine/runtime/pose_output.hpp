#pragma once
// What the frame step decides for one live frame: which actor frame to show. The
// control loop turns it into a pose packet (docs/protocol.md); `kata eval` into a CSV row.
#include <cstdint>

namespace kata {

// Flag bits, the same as the pose packet's flags byte.
enum PoseFlag : std::uint8_t {
  kPoseValid = 1u << 0,     // estimate and actor frame are meaningful
  kPoseSwitched = 1u << 1,  // the recognised motion changed at this frame
  kPoseDegraded = 1u << 2,  // some selected markers were occluded: a subset regression was used
  kPoseNoInput = 1u << 3,   // no usable input this period (no frame, or every marker invalid)
  kPoseDemo = 1u << 4,      // not the user's: the kiosk plays the actor's motion (attract, calibrate)
  kPoseRest = 1u << 5,      // the actor frame is one of the motion's rests (before, between or after its primitives)
};

inline constexpr std::uint16_t kNoMotion = 0xFFFF;

struct PoseOutput {
  std::uint16_t motion = kNoMotion;     // index into Tables::motions
  std::uint16_t primitive = kNoMotion;  // index into that motion's primitives
  std::uint32_t actor_frame = 0;        // 0-based frame of the motion's actor recording at the tables' rate
  float estimate = 0.0f;                // objective estimate y^, mm
  float score = 0.0f;                   // the retrieval rule's score of the chosen frame (lower is better)
  std::uint8_t flags = kPoseNoInput;
  std::int64_t capture_time_ns = 0;  // copied from the input frame
  std::uint64_t input_sequence = 0;  // copied from the input frame
  // What the move detector (engine/runtime/move_detector.hpp) scores a move with; not
  // sent in the pose packet. Meaningful only when the flags say a primitive was
  // recognised (kPoseValid or kPoseDegraded):
  //  - the recogniser's distance of the chosen primitive at this frame (Recognition::
  //    distance: RMS marker distance between the user's normalised pose and the best
  //    matching frame of the primitive's reference pattern, mm at the tables'
  //    reference body size);
  //  - the subset regression the estimate came from: its mask (bit i = the primitive's
  //    variable i; PrimitiveTable::subsets[mask - 1]), 0 when there is no estimate.
  float recognition_distance_mm = 0.0f;
  std::uint8_t regression_subset = 0;
};

}  // namespace kata
