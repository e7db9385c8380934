# GPIO through libgpiod, v1 API (Debian's libgpiod-dev 1.6): the button (debounced in
# software), the status LED and the latency pin. Skipped, with a message, when the
# library is not installed.
pkg_check_modules(LIBGPIOD IMPORTED_TARGET libgpiod>=1.6)
if(NOT LIBGPIOD_FOUND)
  message(STATUS "hal/gpio: libgpiod (v1, >= 1.6) not found: kata_hal_gpio is not built")
  return()
endif()
if(LIBGPIOD_VERSION VERSION_GREATER_EQUAL 2)
  message(FATAL_ERROR "hal/gpio speaks libgpiod's v1 API; found ${LIBGPIOD_VERSION} (v2). "
                      "Port hal/gpio/libgpiod_gpio.cpp, the one file that uses it.")
endif()
add_library(kata_hal_gpio
  libgpiod_gpio.cpp
)
add_library(kata::hal_gpio ALIAS kata_hal_gpio)
target_include_directories(kata_hal_gpio PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_hal_gpio PUBLIC kata::engine PRIVATE PkgConfig::LIBGPIOD kata_warnings)
