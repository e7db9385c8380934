# GPIO through libgpiod, v1 (Debian 12's 1.6) or v2 (2.x: Debian 13, Ubuntu 24.04),
# whichever pkg-config finds: the button (debounced in software), the status LED and
# the latency pin. One file per API behind gpiod_lines.hpp; the rest is shared.
# Skipped, with a message, when the library is not installed.
pkg_check_modules(LIBGPIOD IMPORTED_TARGET libgpiod>=1.6)
if(NOT LIBGPIOD_FOUND)
  message(STATUS "hal/gpio: libgpiod (>= 1.6) not found: kata_hal_gpio is not built")
  return()
endif()
if(LIBGPIOD_VERSION VERSION_GREATER_EQUAL 3)
  message(FATAL_ERROR "hal/gpio speaks libgpiod's v1 and v2 APIs; found ${LIBGPIOD_VERSION}. "
                      "Add hal/gpio/gpiod_lines_v${LIBGPIOD_VERSION_MAJOR}.cpp if its API changed.")
endif()
if(LIBGPIOD_VERSION VERSION_GREATER_EQUAL 2)
  set(KATA_LIBGPIOD_API 2)
else()
  set(KATA_LIBGPIOD_API 1)
endif()
message(STATUS "hal/gpio: libgpiod ${LIBGPIOD_VERSION}, API v${KATA_LIBGPIOD_API} (gpiod_lines_v${KATA_LIBGPIOD_API}.cpp)")
add_library(kata_hal_gpio
  libgpiod_gpio.cpp
  gpiod_lines_v${KATA_LIBGPIOD_API}.cpp
)
add_library(kata::hal_gpio ALIAS kata_hal_gpio)
target_include_directories(kata_hal_gpio PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_hal_gpio PUBLIC kata::engine PRIVATE PkgConfig::LIBGPIOD kata_warnings)
