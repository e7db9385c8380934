#pragma once
// How a link adapter (hal/net, hal/serial) reports a fault: one line per kind of fault,
// the first time it happens (counters carry the rest). A plain function pointer, so an
// adapter can hold it without allocating; tests install one that records the lines.
namespace kata {

using LinkLogFn = void (*)(const char* line) noexcept;

// Writes the line and a newline to stderr.
void log_link_to_stderr(const char* line) noexcept;

}  // namespace kata
