#pragma once
// What EmulatedGpioChip (emulated_gpio_chip.cpp) and its child-process preload
// (child_line_handles.cpp) agree on. The kernel answers a line request with a new
// descriptor in the caller's process; umockdev's handler cannot create one there, so
// line requests hand out descriptors of pre-opened emulated nodes. In the test process
// the emulation opens them itself; a child process (the kata binary) opens them at
// start through the preload and announces each one's number to the handler.
#include <linux/ioctl.h>

namespace kata::test {

inline constexpr unsigned kGpioHandleSlots = 24;
inline constexpr const char* kGpioHandleNodePrefix = "/dev/kata-gpio-handle";
// The child's announcement on handle node N: "my descriptor of you is *arg" (an int).
inline constexpr unsigned long kGpioAnnounceHandleFd = _IOW('K', 0x7f, int);
// The preload acts only in a process whose short name equals this variable's value.
inline constexpr const char* kGpioChildProgramVariable = "KATA_TEST_GPIO_CHILD";

}  // namespace kata::test
