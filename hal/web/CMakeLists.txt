# The WebSocket sink and the reference web display's HTTP server (docs/display.md), on
# civetweb (Debian libcivetweb-dev). Skipped, with a message, when civetweb is not
# installed. Found by header and library: Debian 12's civetweb CMake package also
# names the civetweb program (package civetweb), and fails without it.
find_path(CIVETWEB_INCLUDE_DIR civetweb.h)
find_library(CIVETWEB_LIBRARY civetweb)
if(NOT CIVETWEB_INCLUDE_DIR OR NOT CIVETWEB_LIBRARY)
  message(STATUS "hal/web: civetweb not found (libcivetweb-dev): kata_hal_web is not built, --sink ws: is refused")
  return()
endif()
add_library(kata_hal_web web_display_server.cpp)
add_library(kata::hal_web ALIAS kata_hal_web)
target_include_directories(kata_hal_web SYSTEM PRIVATE ${CIVETWEB_INCLUDE_DIR})
target_link_libraries(kata_hal_web PUBLIC kata::engine PRIVATE ${CIVETWEB_LIBRARY} kata_warnings)
