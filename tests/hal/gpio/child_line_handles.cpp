// Preloaded (after umockdev's preload) into a child process that uses an
// EmulatedGpioChip of its parent: before main, opens every emulated line-handle node
// through umockdev, so that the handler serves their ioctls, and announces each
// descriptor's number, which the parent's handler then hands out for line requests of
// this process (see emulated_gpio_handles.hpp). Does nothing in any other process
// (the shell popen starts, for one), so it can sit in LD_PRELOAD of the whole tree.
#include <errno.h>
#include <fcntl.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "emulated_gpio_handles.hpp"

namespace {

[[gnu::constructor]] void open_and_announce_line_handles() {
  const char* program = std::getenv(kata::test::kGpioChildProgramVariable);
  if (program == nullptr || std::strcmp(program, program_invocation_short_name) != 0) return;
  for (unsigned slot = 0; slot < kata::test::kGpioHandleSlots; ++slot) {
    const std::string node = kata::test::kGpioHandleNodePrefix + std::to_string(slot);
    int fd = ::open(node.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0 || ::ioctl(fd, kata::test::kGpioAnnounceHandleFd, &fd) != 0) {
      // The test sees the child fail to request its lines; this says why.
      std::fprintf(stderr, "child_line_handles: cannot open or announce %s: %s\n", node.c_str(), std::strerror(errno));
      return;
    }
  }
}

}  // namespace
