# kata bench's machinery (tools/bench): the bare periodic loop on the simulated clock and
# the bootstrap of its ratios.
add_executable(bench_machinery_tests
  bare_periodic_loop_test.cpp
  window_bootstrap_test.cpp
  run_record_test.cpp
)
target_link_libraries(bench_machinery_tests PRIVATE kata_bench kata::hal_sim GTest::gtest_main kata_warnings)
kata_discover_tests(bench_machinery_tests LABELS unit)
