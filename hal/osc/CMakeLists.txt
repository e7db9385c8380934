# OSC out (docs/display.md): the pose and move events as OSC messages over UDP, encoded
# with liblo (Debian liblo-dev). Skipped, with a message, when liblo is not installed.
pkg_check_modules(LIBLO IMPORTED_TARGET liblo)
if(NOT LIBLO_FOUND)
  message(STATUS "hal/osc: liblo not found (liblo-dev): kata_hal_osc is not built, --sink osc: is refused")
  return()
endif()
add_library(kata_hal_osc osc_sink.cpp)
add_library(kata::hal_osc ALIAS kata_hal_osc)
target_link_libraries(kata_hal_osc PUBLIC kata::engine kata::hal_net PRIVATE PkgConfig::LIBLO kata_warnings)
