#pragma once
// The one way kata writes a file (tables, recordings, reports, pictures), so that a
// crash or a power cut never leaves half of it: into a temporary file in the same
// folder, fsync'ed, then renamed over the target. The engine formats bytes
// (encode_tables, format_trc, format_csv) and writes no file; the tools write them here.
#include <chrono>
#include <string>
#include <string_view>

namespace kata {

// Throws InputError naming the path when the file cannot be written. Removes first the
// stale temporaries of `path` (remove_stale_temporaries).
void write_file_atomically(const std::string& path, std::string_view contents);

// Removes what a writer of `path` killed before its rename (a power cut, SIGKILL) left
// beside it: regular files named "<path>.tmp-<16 hex digits>" last written more than
// `older_than` ago (a write takes seconds; a younger one may be another writer's at
// work). Links and other names are left alone; errors are ignored (best effort).
void remove_stale_temporaries(const std::string& path, std::chrono::seconds older_than = std::chrono::minutes(10));

}  // namespace kata
