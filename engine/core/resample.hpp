#pragma once
// Offline reshaping of a recording: a new rate, a subset of markers, a range of frames.
#include <cstddef>
#include <string>
#include <vector>

#include "engine/core/recording.hpp"

namespace kata {

// Samples the recording at k / target_hz for k = 0, 1, ... up to its last frame, by
// linear interpolation between the two neighbouring frames. Where the time falls on a
// frame (120 Hz -> 30 Hz: every 4th) that frame is taken as it is. A marker
// interpolated from an invalid neighbour is invalid. No low-pass filter: optical
// mocap at 120 Hz has little content above 15 Hz (say otherwise when it does).
// Throws std::invalid_argument when target_hz is not positive.
Recording resample(const Recording& recording, double target_hz);

// How many frames resample() gives for `frames` frames at rate_hz brought to target_hz
// (both > 0): one per k / target_hz up to the last frame's time.
std::size_t resampled_frame_count(std::size_t frames, double rate_hz, double target_hz);

// The markers named in `labels`, in that order, labelled `renamed` where that is given
// (one new label per selected marker: another system's names for the same places).
// Throws std::invalid_argument naming an unknown label and the labels there are, or a
// label that would appear twice.
Recording select_markers(const Recording& recording, const std::vector<std::string>& labels,
                         const std::vector<std::string>& renamed = {});

// Frames [first, last) (clamped to the recording).
Recording slice_frames(const Recording& recording, std::size_t first, std::size_t last);

// Every marker turned about the vertical (Z) axis through the origin by `degrees`,
// counter-clockwise seen from above: the same take as a capture system whose axes lie
// otherwise in the room would have recorded it. Validity is kept. Throws
// std::invalid_argument when degrees is not finite.
Recording turn_about_vertical(const Recording& recording, double degrees);

}  // namespace kata
