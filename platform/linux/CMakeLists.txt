# Linux: the monotonic clock and deadline sleeps, real-time setup (memory locking,
# SCHED_FIFO from one thread table, affinity), the thread launcher, stop signals, and
# the service manager's notifications and journal (libsystemd).
# Includes engine headers only (its ports); POSIX, glibc and libsystemd below.
find_package(Threads REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(kata_platform
  monotonic_clock.cpp
  atomic_file.cpp
  realtime.cpp
  stop_signals.cpp
  service_notifier.cpp
)
add_library(kata::platform ALIAS kata_platform)
target_include_directories(kata_platform PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_platform PUBLIC kata::engine Threads::Threads PRIVATE PkgConfig::LIBSYSTEMD kata_warnings)
