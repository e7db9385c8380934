# The process's allocation counter (tools/instrument/allocation_counter): a binary of its
# own, since linking it replaces the process's allocator.
add_executable(allocation_counter_tests allocation_counter_test.cpp)
target_link_libraries(allocation_counter_tests PRIVATE kata::allocation_counter GTest::gtest_main Threads::Threads
                      kata_warnings)
kata_discover_tests(allocation_counter_tests LABELS unit)
