#pragma once
// The one way kata writes a file (tables, recordings, reports, pictures), so that a
// crash or a power cut never leaves half of it: into a temporary file in the same
// folder, fsync'ed, then renamed over the target. The engine formats bytes
// (encode_tables, format_trc, format_csv) and writes no file; the tools write them here.
#include <string>
#include <string_view>

namespace kata {

// Throws InputError naming the path when the file cannot be written.
void write_file_atomically(const std::string& path, std::string_view contents);

}  // namespace kata
