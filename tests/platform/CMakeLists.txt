# platform/linux against the real kernel: the monotonic clock and deadline sleeps,
# real-time setup (run as root here; the unprivileged path in a child that drops root),
# stop signals, the service manager notifications, the atomic file writer. Only orderings are asserted, never wall-clock bounds.
add_executable(platform_tests
  monotonic_clock_test.cpp
  realtime_test.cpp
  stop_signals_test.cpp
  service_notifier_test.cpp
  atomic_file_test.cpp
)
target_link_libraries(platform_tests PRIVATE kata::platform GTest::gtest_main kata_warnings)
kata_discover_tests(platform_tests LABELS unit)

