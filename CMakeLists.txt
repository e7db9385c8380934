cmake_minimum_required(VERSION 3.25)
project(kata VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Real-time engine that shows an expert actor's version of a user's motion")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(KATA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(KATA_FUZZ "Build libFuzzer targets (needs clang)" OFF)
set(KATA_SANITIZE "" CACHE STRING "Sanitizers for the whole build: address;undefined or thread")
cmake_path(SET _default_mocap_dir NORMALIZE "${CMAKE_SOURCE_DIR}/../shared/data/mocap")
set(KATA_MOCAP_DIR "${_default_mocap_dir}" CACHE PATH
    "Real mocap recordings the tests read (the environment variable KATA_MOCAP_DIR overrides it)")

# Dependencies: Debian packages only (tools/setup-debian.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(PkgConfig REQUIRED)

# Warnings as errors on our own code only: an interface target every kata target links.
add_library(kata_warnings INTERFACE)
target_compile_options(kata_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)
# GCC 12 at -O2/-O3 reports std::string concatenation inside libstdc++ as an
# overlapping memcpy (GCC bug 105651, fixed in GCC 13): a false positive in the
# library's code, so it stays a warning there rather than failing the build.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(kata_warnings INTERFACE -Wno-error=restrict)
endif()
# Clang reports an `omp simd` loop it did not vectorise (-Wpass-failed) — under the
# fuzz preset's instrumentation the distance kernel's and the recognisers' loops are
# not: a missed optimisation in an instrumented build, not a defect, so not an error.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  target_compile_options(kata_warnings INTERFACE -Wno-error=pass-failed)
endif()

if(KATA_SANITIZE)
  string(REPLACE ";" "," _sanitizers "${KATA_SANITIZE}")
  add_compile_options(-fsanitize=${_sanitizers} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_sanitizers})
endif()

# Every include is rooted at the top of the tree ("engine/io/c3d.hpp"), so an include
# line says which layer it reaches into.
set(KATA_SOURCE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}")

add_subdirectory(engine)
add_subdirectory(platform)
add_subdirectory(hal)
add_subdirectory(tools)

if(KATA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
