# Linux: the monotonic clock and deadline sleeps, real-time setup (memory locking,
# SCHED_FIFO from one thread table, affinity), the thread launcher, stop signals.
# Includes engine headers only (its ports); POSIX and glibc below.
find_package(Threads REQUIRED)
add_library(kata_platform
  monotonic_clock.cpp
  realtime.cpp
  stop_signals.cpp
)
add_library(kata::platform ALIAS kata_platform)
target_include_directories(kata_platform PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_platform PUBLIC kata::engine Threads::Threads PRIVATE kata_warnings)
