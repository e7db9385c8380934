# The kiosk modes: the state machine, presence, options and the trainer's
# hand-over (kiosk_tests), and
# whole sessions over the simulated HAL with the control thread's allocation count
# (kiosk_session_tests: the allocation counter replaces the allocator, so it is a binary
# of its own).
add_executable(kiosk_tests kiosk_machine_test.cpp calibration_trainer_test.cpp)
target_link_libraries(kiosk_tests PRIVATE kata::engine kata::platform GTest::gtest_main Threads::Threads kata_warnings)
kata_discover_tests(kiosk_tests LABELS unit DISCOVERY_TIMEOUT 120)

add_executable(kiosk_session_tests kiosk_session_test.cpp)
target_link_libraries(kiosk_session_tests PRIVATE kata::allocation_counter kata::engine kata::hal_sim kata::platform GTest::gtest_main
                      Threads::Threads kata_warnings)
kata_discover_tests(kiosk_session_tests LABELS unit DISCOVERY_TIMEOUT 120)
