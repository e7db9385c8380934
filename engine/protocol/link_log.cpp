#include "engine/protocol/link_log.hpp"

#include <cstdio>

namespace kata {

void log_link_to_stderr(const char* line) noexcept { std::fprintf(stderr, "%s\n", line); }

}  // namespace kata
