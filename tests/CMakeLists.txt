find_package(GTest REQUIRED)
include(GoogleTest)

# kata_discover_tests(<target> LABELS <label>... [TIMEOUT <s>] [RESOURCE_LOCK <name>...]
#                     [TEST_FILTER <filter>] [DISCOVERY_TIMEOUT <s>])
# gtest_discover_tests for every gtest binary here, because its own PROPERTIES flattens
# list values (CMake 3.25): `LABELS "cli;realdata" TIMEOUT 120` came out as LABELS cli and
# a property named realdata, TIMEOUT and RESOURCE_LOCK silently dropped (two .deb tests
# ran at once and met dpkg's lock). The properties are set instead by a script that
# ctest runs after the discovered tests are included, one set_tests_properties per test,
# with the lists whole. The test CTestProperties (tests/ctest_properties.cmake) checks
# the outcome.
function(kata_discover_tests target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "TIMEOUT;TEST_FILTER;DISCOVERY_TIMEOUT" "LABELS;RESOURCE_LOCK")
  if(arg_UNPARSED_ARGUMENTS OR NOT arg_LABELS)
    message(FATAL_ERROR "kata_discover_tests(${target}): LABELS needed; not understood: ${arg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT arg_DISCOVERY_TIMEOUT)
    set(arg_DISCOVERY_TIMEOUT 60)
  endif()
  set(filter "")
  if(arg_TEST_FILTER)
    set(filter TEST_FILTER "${arg_TEST_FILTER}")
  endif()
  gtest_discover_tests(${target} ${filter} DISCOVERY_TIMEOUT ${arg_DISCOVERY_TIMEOUT} TEST_LIST ${target}_discovered)
  set(properties "LABELS [==[${arg_LABELS}]==]")
  if(arg_TIMEOUT)
    string(APPEND properties " TIMEOUT ${arg_TIMEOUT}")
  endif()
  if(arg_RESOURCE_LOCK)
    string(APPEND properties " RESOURCE_LOCK [==[${arg_RESOURCE_LOCK}]==]")
  endif()
  set(script "${CMAKE_CURRENT_BINARY_DIR}/${target}_properties.cmake")
  file(WRITE "${script}"
       "foreach(test IN LISTS ${target}_discovered)\n  set_tests_properties(\"\${test}\" PROPERTIES ${properties})\nendforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
endfunction()

# Helpers the tests share: where the real recordings are, the real-data switching
# sequence (CMU 135 karate).
add_library(kata_test_support STATIC
  support/mocap_data.cpp
  support/karate_sequence.cpp
)
target_link_libraries(kata_test_support PUBLIC kata::engine GTest::gtest PRIVATE kata_plan kata_warnings)
target_compile_definitions(kata_test_support PRIVATE KATA_MOCAP_DIR_DEFAULT="${KATA_MOCAP_DIR}"
                                                     KATA_TEST_PLANS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/plans")

# Unit tests: no file outside the repository needed.
add_executable(engine_tests
  engine/core/recording_test.cpp
  engine/core/resample_test.cpp
  engine/io/text_cursor_test.cpp
  engine/io/c3d_test.cpp
  engine/io/asf_amc_test.cpp
  engine/io/bvh_test.cpp
  engine/io/trc_csv_test.cpp
  engine/io/read_file_test.cpp
  engine/kinematics/skeleton_test.cpp
  engine/synth/minimum_jerk_actor_test.cpp
  engine/synth/synthetic_user_test.cpp
  engine/method/segmentation_test.cpp
  engine/method/objective_test.cpp
  engine/method/regression_test.cpp
  engine/tables/tables_test.cpp
  engine/method/alignment_test.cpp
  engine/method/marker_groups_test.cpp
)
target_link_libraries(engine_tests PRIVATE kata_test_support kata::platform ZLIB::ZLIB GTest::gtest_main kata_warnings)
kata_discover_tests(engine_tests LABELS unit)

# Tests on the real recordings of ../shared/data/mocap (label: realdata). They fail,
# saying where they looked, when the data is absent.
add_executable(engine_realdata_tests
  engine/io/c3d_realdata_test.cpp
  engine/io/asf_amc_realdata_test.cpp
  engine/io/bvh_realdata_test.cpp
  engine/method/segmentation_realdata_test.cpp
  engine/method/training_realdata_test.cpp
  engine/method/alignment_realdata_test.cpp
  engine/method/training_matrix_realdata_test.cpp
  engine/method/found_groups_realdata_test.cpp
  engine/synth/synthetic_user_realdata_test.cpp
)
target_link_libraries(engine_realdata_tests PRIVATE kata_test_support kata::platform GTest::gtest_main kata_warnings)
kata_discover_tests(engine_realdata_tests LABELS realdata)

# Suites that keep their own CMakeLists.txt (binaries of their own: the allocation
# counter that replaces the allocator, a device emulator that wraps the process).
foreach(_suite engine/runtime engine/protocol engine/loop engine/kiosk hal/sim hal/net hal/serial hal/reactor hal/gpio
               hal/replay hal/crypto hal/natnet hal/osc hal/web platform tools/instrument tools/bench)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_suite}/CMakeLists.txt")
    add_subdirectory(${_suite})
  endif()
endforeach()

# The run-time core stands alone: no include or symbol of the offline libraries
# (tests/layering/runtime_alone.cmake).
get_target_property(_runtime_sources kata_runtime SOURCES)
list(TRANSFORM _runtime_sources PREPEND "engine/")
add_test(NAME layering_runtime_stands_alone
         COMMAND ${CMAKE_COMMAND} -DSOURCE_ROOT=${KATA_SOURCE_ROOT} "-DRUNTIME_SOURCES=${_runtime_sources}"
                 -DRUNTIME_LIBRARY=$<TARGET_FILE:kata_runtime> -DNM=${CMAKE_NM}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/layering/runtime_alone.cmake)
set_tests_properties(layering_runtime_stands_alone PROPERTIES LABELS unit)
add_test(NAME layering_engine_without_os
         COMMAND ${CMAKE_COMMAND} -DSOURCE_ROOT=${KATA_SOURCE_ROOT} -P ${CMAKE_CURRENT_SOURCE_DIR}/layering/engine_without_os.cmake)
set_tests_properties(layering_engine_without_os PROPERTIES LABELS unit)

add_subdirectory(bench)
add_subdirectory(fuzz)
add_subdirectory(tools)
add_subdirectory(package)
add_subdirectory(service)
add_subdirectory(docs)

# The properties above as ctest reads them (tests/ctest_properties.cmake): labels,
# locks and timeouts that a mangled list would lose without a word.
add_test(NAME CTestProperties COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR}
                                      -P ${CMAKE_CURRENT_SOURCE_DIR}/ctest_properties.cmake)
set_tests_properties(CTestProperties PROPERTIES LABELS unit TIMEOUT 60)
