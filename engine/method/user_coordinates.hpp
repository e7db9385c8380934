#pragma once
// The candidate coordinates of one user frame: what training regresses on and what the
// run time's frame step feeds the regressions and the recognisers. One function for
// both, so the run time normalises a live frame exactly as training did.
#include <cstdint>
#include <span>

#include "engine/core/frame.hpp"

namespace kata {

// Writes, for every marker m < frame.marker_count, its position relative to the root
// (the mean of the valid root markers) times `scale`, at out[3 m + axis], mm (scaled).
// A marker that is invalid, or every marker when no root marker is valid, gives NaN.
// `scale` maps the live user's body size onto the size the tables were trained at
// (1 = no normalisation). Requires out.size() >= 3 * frame.marker_count. No allocation,
// no exception: the frame step calls it every period.
void root_relative_coordinates(const Frame& frame, std::span<const std::uint16_t> root_markers, double scale,
                               std::span<double> out) noexcept;

}  // namespace kata
