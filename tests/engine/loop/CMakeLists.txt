# The loop's building blocks: the SPSC queue, the counters, the deadline schedule and
# the loop's health. Binary loop_tests; the SpscSoak tests are the long variants of the
# stress tests (labels soak + long: the default test presets leave them out).
add_executable(loop_tests
  spsc_queue_test.cpp
  counters_test.cpp
  deadline_schedule_test.cpp
  loop_health_test.cpp
)
target_link_libraries(loop_tests PRIVATE kata::engine GTest::gtest_main Threads::Threads kata_warnings)
kata_discover_tests(loop_tests LABELS unit TEST_FILTER "-SpscSoak.*")
add_test(NAME SpscSoak COMMAND loop_tests --gtest_filter=SpscSoak.*)
set_tests_properties(SpscSoak PROPERTIES LABELS "soak;long" TIMEOUT 1800)

# The control loop wired over the simulated backends: deterministic, one
# thread driving every activity on simulated time.
add_executable(control_loop_tests control_loop_test.cpp label_mapped_source_test.cpp)
# hal_net and hal_serial: the move-event test runs the loop over a real UDP socket and a pty.
target_link_libraries(control_loop_tests PRIVATE kata::engine kata::hal_sim kata::hal_net kata::hal_serial kata::platform
                      GTest::gtest_main kata_warnings)
kata_discover_tests(control_loop_tests LABELS unit)

# The loop's zero-allocation proof: the allocation counter (platform/linux) replaces the
# allocator, so it is a binary of its own.
add_executable(control_loop_allocation_tests control_loop_allocation_test.cpp)
target_link_libraries(control_loop_allocation_tests PRIVATE kata::allocation_counter kata::engine kata::hal_sim kata::hal_replay
                      kata::platform GTest::gtest_main kata_warnings)
kata_discover_tests(control_loop_allocation_tests LABELS unit)

# Several sinks at once: the fanout and the queued sink (with the allocation counter).
add_executable(sink_fanout_tests sink_fanout_test.cpp)
target_link_libraries(sink_fanout_tests PRIVATE kata::allocation_counter kata::engine kata::hal_sim kata::platform
                      Threads::Threads GTest::gtest_main kata_warnings)
kata_discover_tests(sink_fanout_tests LABELS unit)
