# platform/linux against the real kernel: the monotonic clock and deadline sleeps,
# real-time setup (run as root here; the unprivileged path in a child that drops root),
# stop signals, the service manager notifications. Only orderings are asserted, never wall-clock bounds.
add_executable(platform_tests
  monotonic_clock_test.cpp
  realtime_test.cpp
  stop_signals_test.cpp
  service_notifier_test.cpp
)
target_link_libraries(platform_tests PRIVATE kata::platform GTest::gtest_main kata_warnings)
gtest_discover_tests(platform_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The control datagram's crypto (platform/linux: HMAC-SHA256, the key file). A binary of
# its own: it replaces OpenSSL's allocator before main to count its allocations.
add_executable(platform_crypto_tests
  hmac_sha256_test.cpp
  control_key_test.cpp
)
target_link_libraries(platform_crypto_tests PRIVATE kata::platform_crypto GTest::gtest_main kata_warnings)
gtest_discover_tests(platform_crypto_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The process's allocation counter (platform/linux/allocation_counter): a binary of its
# own, since linking it replaces the process's allocator.
add_executable(platform_allocation_tests allocation_counter_test.cpp)
target_link_libraries(platform_allocation_tests PRIVATE kata::allocation_counter GTest::gtest_main Threads::Threads
                      kata_warnings)
gtest_discover_tests(platform_allocation_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
