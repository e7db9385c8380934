# engine/ is the method and its vocabulary: it includes no operating-system header
# (POSIX, Linux), so it builds for any target and every system call is platform/'s or
# an adapter's in hal/ (docs/architecture.md). Run by ctest (label unit):
#   cmake -DSOURCE_ROOT=... -P engine_without_os.cmake
cmake_minimum_required(VERSION 3.25)
file(GLOB_RECURSE sources RELATIVE "${SOURCE_ROOT}" "${SOURCE_ROOT}/engine/*.cpp" "${SOURCE_ROOT}/engine/*.hpp")
set(problems "")
foreach(file IN LISTS sources)
  file(STRINGS "${SOURCE_ROOT}/${file}" includes REGEX "^#include <(unistd|fcntl|poll|pthread|time|signal|dlfcn|termios)\\.h>|^#include <(sys|linux|netinet|arpa)/")
  foreach(line IN LISTS includes)
    list(APPEND problems "${file}: ${line}")
  endforeach()
endforeach()
list(LENGTH sources count)
if(problems)
  list(JOIN problems "\n  " text)
  message(FATAL_ERROR "engine/ includes operating-system headers:\n  ${text}")
endif()
message(STATUS "engine/: ${count} files, no operating-system header")
