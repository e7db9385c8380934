# The serial sink over real termios on pty pairs (openpty).
add_executable(hal_serial_tests
  serial_pose_sink_test.cpp
)
# The allocation counter replaces the allocator of the whole binary.
target_link_libraries(hal_serial_tests PRIVATE kata::hal_serial kata::allocation_counter util GTest::gtest_main
                      kata_warnings)
kata_discover_tests(hal_serial_tests LABELS unit)
