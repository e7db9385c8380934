# The simulated backends (hal/sim), the loop's timer driven by simulated time, and a
# run of the frame-path pieces under the allocation counter (platform/linux; it replaces
# this binary's allocator).
add_executable(hal_sim_tests
  simulated_backends_test.cpp
  no_allocation_test.cpp
)
target_link_libraries(hal_sim_tests PRIVATE kata::hal_sim kata::allocation_counter GTest::gtest_main kata_warnings)
kata_discover_tests(hal_sim_tests LABELS unit)
