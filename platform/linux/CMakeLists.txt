# Linux: the monotonic clock and deadline sleeps, real-time setup (memory locking,
# SCHED_FIFO from one thread table, affinity), the thread launcher, stop signals, and
# the service manager's notifications and journal (libsystemd).
# Includes engine headers only (its ports); POSIX, glibc and libsystemd below.
find_package(Threads REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(kata_platform
  monotonic_clock.cpp
  realtime.cpp
  stop_signals.cpp
  service_notifier.cpp
)
add_library(kata::platform ALIAS kata_platform)
target_include_directories(kata_platform PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_platform PUBLIC kata::engine Threads::Threads PRIVATE PkgConfig::LIBSYSTEMD kata_warnings)

# The control datagram's crypto: HMAC-SHA256 by OpenSSL's libcrypto and the key file
# (docs/control.md). A library of its own, so only what signs or checks commands links
# libcrypto.
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
add_library(kata_platform_crypto
  hmac_sha256.cpp
  control_key.cpp
)
add_library(kata::platform_crypto ALIAS kata_platform_crypto)
target_include_directories(kata_platform_crypto PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_platform_crypto PUBLIC kata::engine OpenSSL::Crypto PRIVATE kata_warnings)

# The process's heap allocation counter (allocation_counter.hpp): replaces operator new
# and, with glibc outside sanitizers, interposes the malloc family of every binary that
# calls it (kata eval and bench, the zero-allocation tests). Its own library, so only
# the binaries that count carry the replacement.
add_library(kata_allocation_counter STATIC allocation_counter.cpp)
add_library(kata::allocation_counter ALIAS kata_allocation_counter)
target_include_directories(kata_allocation_counter PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_allocation_counter PRIVATE kata_warnings)
