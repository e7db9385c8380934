# The simulated backends (hal/sim), and the loop's timer driven by simulated time.
add_executable(hal_sim_tests
  simulated_backends_test.cpp
)
target_link_libraries(hal_sim_tests PRIVATE kata::hal_sim GTest::gtest_main kata_warnings)
gtest_discover_tests(hal_sim_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
