# Tests of the `kata` command line, run as a user would run it (a child process).
add_executable(kata_cli_tests kata_cli_test.cpp)
target_link_libraries(kata_cli_tests PRIVATE kata_test_support nlohmann_json::nlohmann_json GTest::gtest_main kata_warnings)
# A cross build runs the tests under the emulator (toolchain/); the kata the test starts
# as a child process needs it too.
list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " _kata_emulator)
target_compile_definitions(kata_cli_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                                                  KATA_EMULATOR="${_kata_emulator}")
add_dependencies(kata_cli_tests kata)
gtest_discover_tests(kata_cli_tests PROPERTIES LABELS "cli;realdata" DISCOVERY_TIMEOUT 60)

# The frame step measured through `kata eval`'s own evaluation (tools/kata/eval_run) on
# real recordings; a binary of its own because kata_eval interposes malloc.
add_executable(kata_eval_realdata_tests eval_realdata_test.cpp)
target_link_libraries(kata_eval_realdata_tests PRIVATE kata_eval kata_test_support GTest::gtest_main kata_warnings)
gtest_discover_tests(kata_eval_realdata_tests PROPERTIES LABELS realdata DISCOVERY_TIMEOUT 60)

# `kata run` end to end on loopback UDP and a pty pair, with real recordings.
add_executable(kata_run_tests kata_run_test.cpp)
target_link_libraries(kata_run_tests PRIVATE kata_test_support Threads::Threads GTest::gtest_main kata_warnings)
target_compile_definitions(kata_run_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                                                  KATA_EMULATOR="${_kata_emulator}")
add_dependencies(kata_run_tests kata)
gtest_discover_tests(kata_run_tests PROPERTIES LABELS "cli;realdata" DISCOVERY_TIMEOUT 60)

# `kata bench` on a real recording through the real loop and loopback UDP: the JSON
# report's fields and their consistency, never wall-clock figures.
add_executable(kata_bench_tests kata_bench_test.cpp)
target_link_libraries(kata_bench_tests PRIVATE kata_test_support nlohmann_json::nlohmann_json GTest::gtest_main kata_warnings)
target_compile_definitions(kata_bench_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                                                    KATA_EMULATOR="${_kata_emulator}")
add_dependencies(kata_bench_tests kata)
gtest_discover_tests(kata_bench_tests PROPERTIES LABELS "cli;realdata" DISCOVERY_TIMEOUT 60)
