#pragma once
// Comparing the actor's poses in the tables: how far apart two actor frames look.
#include <cstddef>

#include "engine/tables/tables.hpp"

namespace kata {

// The distance between actor frames a and b of motion `motion` (both < its
// actor_frames): the mean over the actor markers valid in both of the distance between
// their positions, each pose centred on the mean of its own valid markers, mm. Two
// frames that look alike count as alike wherever the actor stood. NaN when no marker is
// valid in both. No allocation, no exception.
double actor_pose_distance_mm(const Tables& tables, std::size_t motion, std::size_t a, std::size_t b) noexcept;

}  // namespace kata
