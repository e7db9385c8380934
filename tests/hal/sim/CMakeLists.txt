# The simulated backends (hal/sim), the loop's timer driven by simulated time, and a
# run of the frame-path pieces under an allocation counter (this binary replaces the
# global operator new).
add_executable(hal_sim_tests
  simulated_backends_test.cpp
  no_allocation_test.cpp
)
target_link_libraries(hal_sim_tests PRIVATE kata::hal_sim GTest::gtest_main kata_warnings)
gtest_discover_tests(hal_sim_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
