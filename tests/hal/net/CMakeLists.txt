# UDP adapters over real sockets on loopback.
add_executable(hal_net_tests
  udp_pose_sink_test.cpp
  udp_marker_source_test.cpp
  endpoint_test.cpp
  no_allocation_test.cpp
)
# The allocation counter replaces the allocator of the whole binary (no_allocation_test).
target_link_libraries(hal_net_tests PRIVATE kata::hal_net kata::allocation_counter GTest::gtest_main kata_warnings)
kata_discover_tests(hal_net_tests LABELS unit)

# The control port over real UDP on loopback with the real HMAC-SHA256 (a binary of its
# own: the allocation counter replaces the allocator for the allocation test).
add_executable(hal_net_control_tests
  udp_control_receiver_test.cpp
  udp_control_receiver_allocation_test.cpp
)
target_link_libraries(hal_net_control_tests PRIVATE kata::hal_net kata::hal_crypto kata::allocation_counter
                      GTest::gtest_main kata_warnings)
kata_discover_tests(hal_net_control_tests LABELS unit)
