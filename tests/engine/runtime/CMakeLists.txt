# Run-time suite. One line per test file in each list, so that parallel work
# on the recognisers and the frame step merges without conflicts.
add_executable(runtime_tests
  retriever_test.cpp
  frame_step_test.cpp
  frame_step_occlusion_test.cpp
  frame_step_continuity_test.cpp
  recogniser_contract_test.cpp
  recognition_metrics_test.cpp
  reference_distances_test.cpp
  move_detector_test.cpp
  step_work_test.cpp
)
target_link_libraries(runtime_tests PRIVATE kata_test_support kata::platform GTest::gtest_main kata_warnings)
kata_discover_tests(runtime_tests LABELS unit)

# The frame step's zero-allocation proof: the allocation counter replaces the global
# allocators, so it is a binary of its own.
add_executable(runtime_allocation_tests frame_step_allocation_test.cpp)
target_link_libraries(runtime_allocation_tests PRIVATE kata::engine kata::allocation_counter GTest::gtest_main
                      kata_warnings)
kata_discover_tests(runtime_allocation_tests LABELS unit)

# On the real recordings of ../shared/data/mocap (label: realdata).
add_executable(runtime_realdata_tests
  recognition_realdata_test.cpp
  move_detector_realdata_test.cpp
)
target_link_libraries(runtime_realdata_tests PRIVATE kata_test_support GTest::gtest_main kata_warnings)
kata_discover_tests(runtime_realdata_tests LABELS realdata)
