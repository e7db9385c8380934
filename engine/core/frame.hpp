#pragma once
// The run-time vocabulary: one capture of every marker, of fixed capacity, so that a
// frame can be copied through queues and the frame step without touching the heap.
#include <array>
#include <bitset>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace kata {

// Compile-time capacity of a frame. ReActor has 30 markers, the CMU/HDM05 protocol 41
// (+3 unlabelled), skeletons 31 joints: 64 holds them all with room to spare.
inline constexpr std::size_t kMaxMarkers = 64;

// A coordinate beyond this magnitude (100 m) is not a marker in a capture volume but a
// corrupt sample: it is treated like an occlusion.
inline constexpr float kMaxCoordinateMm = 100000.0f;

// Internal axis convention, everywhere inside kata: right-handed, Z up, millimetres
// (the convention of C3D and of most optical systems). Readers convert on load.
using Vec3f = Eigen::Vector3f;

// True when p can be used: finite and inside the plausible range.
inline bool is_plausible_position(const Vec3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()) && std::fabs(p.x()) <= kMaxCoordinateMm &&
         std::fabs(p.y()) <= kMaxCoordinateMm && std::fabs(p.z()) <= kMaxCoordinateMm;
}

struct Frame {
  std::array<Vec3f, kMaxMarkers> position_mm{};  // meaningful only where valid[i]
  std::bitset<kMaxMarkers> valid{};              // false: occluded, NaN or out of range
  std::uint16_t marker_count = 0;                // markers in use, <= kMaxMarkers
  std::int64_t capture_time_ns = 0;              // when the frame was captured
  std::uint64_t sequence = 0;                    // +1 per frame from the source

  // Stores p for marker i, marking it invalid when p is not plausible (NaN, inf, far).
  void set_marker(std::size_t i, const Vec3f& p) {
    const bool ok = is_plausible_position(p);
    position_mm[i] = ok ? p : Vec3f::Zero();
    valid[i] = ok;
  }
};

// Names of the markers (or, for skeletons, the joints acting as virtual markers), in
// the order of a frame's positions.
// The part of a label after its last ':' (the whole label when it has none).
std::string_view without_prefix(std::string_view label);

struct MarkerLayout {
  std::vector<std::string> labels;

  std::size_t count() const { return labels.size(); }
  // Index of label, or -1 when absent. Exact match.
  int index_of(const std::string& label) const;
  // Index of the marker meant by `wanted` (a tables' user marker): its exact label, else
  // the one label that names the same marker under another subject or asset prefix
  // (Vicon and Motive write "Bastian:LFHD", "male:LFHD", "RaceQuad:Marker1": the part
  // after the last ':' must be equal, with or without a prefix on either side). -1
  // when there is none, or several (two subjects' LFHD: ambiguous, never guessed).
  int find(const std::string& wanted) const;
};

}  // namespace kata
