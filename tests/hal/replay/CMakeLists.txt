# ReplaySource (hal/replay): unit tests on simulated time and one on a real AMC file.
add_executable(replay_tests replay_source_test.cpp)
target_link_libraries(replay_tests PRIVATE kata::hal_replay kata::hal_sim kata_test_support GTest::gtest_main kata_warnings)
kata_discover_tests(replay_tests LABELS unit realdata)
