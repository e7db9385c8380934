#pragma once
// CSV output: one row per frame, `frame,time_s,<label>_x,<label>_y,<label>_z,...` in mm,
// kata's axes; an invalid marker leaves its three fields empty.
#include <string>

#include "engine/core/recording.hpp"

namespace kata {

// The text of the file; the tools write it with platform/linux/atomic_file.
std::string format_csv(const Recording& recording);

}  // namespace kata
