#pragma once
// TRC (the Motion Analysis / OpenSim marker text format): read and write. Written with
// Units mm in kata's axes (Z up); read back with its units converted to mm. Missing
// coordinates (empty fields) are invalid markers.
#include <string>
#include <string_view>

#include "engine/core/recording.hpp"

namespace kata {

Recording parse_trc(std::string_view text, const std::string& file);
Recording read_trc(const std::string& path);
// The text of a TRC file named `file_name` (its header names it); the tools write it
// with platform/linux/atomic_file.
std::string format_trc(const Recording& recording, const std::string& file_name);

}  // namespace kata
