# cmake -P script behind the test package_install_and_consume (see CMakeLists.txt):
#  1. cmake --install BUILD_DIR into a fresh prefix;
#  2. the installed headers are exactly engine/kata.hpp and what it includes,
#     transitively (none missing, none extra), and the kata binary is installed;
#  3. configure the consumer in a fresh build directory with CMAKE_PREFIX_PATH = the
#     prefix (same generator, compiler, build type), build it;
#  4. run it: `write` then `run` on a tables file, asserting its output; then `run` on
#     a file that is not a tables file, which must fail with the loader's error naming the file.
# Any failure ends the script with FATAL_ERROR (the test fails) saying which step.
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/../../cmake/include_closure.cmake)

foreach(_var BUILD_DIR WORK_DIR CONSUMER_SOURCE GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${_var} OR "${${_var}}" STREQUAL "")
    message(FATAL_ERROR "install_and_consume.cmake: -D${_var}= is required")
  endif()
endforeach()

set(_prefix "${WORK_DIR}/prefix")
set(_consumer_build "${WORK_DIR}/consumer-build")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _out)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "package test: ${what} failed (${_rc}):\n${_out}")
  endif()
  set(step_output "${_out}" PARENT_SCOPE)
endfunction()

# 1. install
run_step("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${_prefix}")

# 2. the installed tree
if(NOT EXISTS "${_prefix}/bin/kata")
  message(FATAL_ERROR "package test: the kata binary is not installed at ${_prefix}/bin/kata")
endif()
# Everything under include/kata, nothing beside it.
file(GLOB _top RELATIVE "${_prefix}/include" "${_prefix}/include/*")
if(NOT _top STREQUAL "kata")
  message(FATAL_ERROR "package test: include/ should hold kata/ alone; it holds: ${_top}")
endif()
file(GLOB_RECURSE _installed RELATIVE "${_prefix}/include/kata" "${_prefix}/include/kata/*")
kata_include_closure("${_prefix}/include/kata" FILES "engine/kata.hpp" OUT _closure MISSING _missing)
if(_missing)
  message(FATAL_ERROR "package test: ${_missing} included by the public headers but not installed")
endif()
set(_extra ${_installed})
list(REMOVE_ITEM _extra ${_closure})
if(_extra)
  message(FATAL_ERROR "package test: installed headers no public header includes: ${_extra}")
endif()
list(LENGTH _closure _public_count)
message(STATUS "package test: ${_public_count} public headers installed, the closure of engine/kata.hpp")

# 3. the consumer, against the prefix only
set(_configure ${CMAKE_COMMAND} -S "${CONSUMER_SOURCE}" -B "${_consumer_build}" -G "${GENERATOR}"
               "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" "-DCMAKE_PREFIX_PATH=${_prefix}"
               # Only the prefix: no package registry entry may stand in for it.
               -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
if(BUILD_TYPE)
  list(APPEND _configure "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}")
endif()
if(TOOLCHAIN_FILE)
  list(APPEND _configure "-DCMAKE_TOOLCHAIN_FILE=${TOOLCHAIN_FILE}")
endif()
if(CONSUMER_FLAGS)
  list(APPEND _configure "-DCMAKE_CXX_FLAGS=${CONSUMER_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${CONSUMER_FLAGS}")
endif()
run_step("configuring the consumer" ${_configure})
string(FIND "${step_output}" "kata package: ${_prefix}/" _at)
if(_at EQUAL -1)
  message(FATAL_ERROR "package test: the consumer did not find kata in ${_prefix}:\n${step_output}")
endif()
run_step("building the consumer" ${CMAKE_COMMAND} --build "${_consumer_build}")

# 3b. the same consumer built by pkg-config's flags alone (no CMake package)
if(PKG_CONFIG AND NOT TOOLCHAIN_FILE)
  file(GLOB_RECURSE _pc "${_prefix}/*/kata-runtime.pc")
  if(NOT _pc)
    message(FATAL_ERROR "package test: kata-runtime.pc is not installed")
  endif()
  list(GET _pc 0 _pc)
  cmake_path(GET _pc PARENT_PATH _pc_dir)
  set(ENV{PKG_CONFIG_PATH} "${_pc_dir}")
  run_step("pkg-config kata-runtime" ${PKG_CONFIG} --static --cflags --libs kata-runtime)
  string(STRIP "${step_output}" _pc_flags)
  separate_arguments(_pc_flags UNIX_COMMAND "${_pc_flags}")
  separate_arguments(_extra_flags UNIX_COMMAND "${CONSUMER_FLAGS}")
  run_step("building the consumer with pkg-config's flags"
           ${CXX_COMPILER} -std=c++20 -Wall -Wextra -Wpedantic -Werror ${_extra_flags}
           "${CONSUMER_SOURCE}/main.cpp" -o "${WORK_DIR}/kata_consumer_pc" ${_pc_flags})
  run_step("kata_consumer (pkg-config build) write" "${WORK_DIR}/kata_consumer_pc" write "${WORK_DIR}/pc.tables")
  run_step("kata_consumer (pkg-config build) run" "${WORK_DIR}/kata_consumer_pc" run "${WORK_DIR}/pc.tables")
  string(FIND "${step_output}" "loop: 21 frames stepped, 21 packets out, 21 on their actor frame" _at)
  if(_at EQUAL -1)
    message(FATAL_ERROR "package test: the pkg-config build's output is wrong:\n${step_output}")
  endif()
  message(STATUS "package test: the consumer built from pkg-config kata-runtime runs")
endif()

# 4. run it
separate_arguments(_emulator UNIX_COMMAND "${EMULATOR}")
set(_consumer ${_emulator} "${_consumer_build}/kata_consumer")
set(_tables "${WORK_DIR}/reach.tables")
run_step("kata_consumer write" ${_consumer} write "${_tables}")
run_step("kata_consumer run" ${_consumer} run "${_tables}")
message(STATUS "kata_consumer run:\n${step_output}")
foreach(_expected "tables: 1 motion(s), 3 user markers, 30 Hz"
                  "step: 21 of 21 frames on their actor frame"
                  "loop: 21 frames stepped, 21 packets out, 21 on their actor frame")
  string(FIND "${step_output}" "${_expected}" _at)
  if(_at EQUAL -1)
    message(FATAL_ERROR "package test: kata_consumer's output lacks \"${_expected}\"")
  endif()
endforeach()

# A file that is not a tables file: the loader's InputError reaches the consumer
# (exit 2, the file named).
set(_bad "${WORK_DIR}/not-tables.tables")
file(WRITE "${_bad}" "this is not a kata tables file\n")
execute_process(COMMAND ${_consumer} run "${_bad}" RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _out)
if(NOT _rc EQUAL 2 OR NOT _out MATCHES "not-tables.tables")
  message(FATAL_ERROR "package test: a bad tables file should fail with exit 2 naming it; got ${_rc}:\n${_out}")
endif()
message(STATUS "package test: bad file refused: ${_out}")
