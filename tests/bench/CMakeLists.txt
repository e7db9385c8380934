# Benchmarks of the offline training and of the run time (Google Benchmark). Run the
# binary for figures, in a Release build (build/release): times from a Debug or
# sanitizer build mean nothing. docs/benchmarks.md says how each figure is made.
# The ctest entry (label bench-smoke) only checks that every benchmark still runs; no
# test asserts a time, since the machine it runs on is shared.
find_package(benchmark REQUIRED)
find_package(nanoflann REQUIRED)  # header-only k-d tree (Debian libnanoflann-dev), for the motion-matching peer

# The peers kata is compared with: baselines for the benchmarks, not engine code.
add_library(kata_bench_peers STATIC
  motion_matching.cpp
  peer_tables.cpp
)
target_link_libraries(kata_bench_peers PUBLIC kata::engine PRIVATE nanoflann::nanoflann kata_warnings)

add_executable(kata_benchmarks
  training_bench.cpp
  frame_step_bench.cpp
  recogniser_bench.cpp
  peers_bench.cpp
  kiosk_training_bench.cpp
  display_bench.cpp
)
target_link_libraries(kata_benchmarks PRIVATE kata::engine kata_bench_peers kata_display benchmark::benchmark benchmark::benchmark_main kata_warnings)

add_test(NAME bench_smoke COMMAND kata_benchmarks --benchmark_min_time=0.01
                                  "--benchmark_filter=-BM_PoseSearch|BM_IndexRetrieval|BM_KioskCalibration")
set_tests_properties(bench_smoke PROPERTIES LABELS bench-smoke TIMEOUT 300)
# The peers at one size each (every feature set, search and rule): their full sweeps
# take minutes in a Debug build, where the figures mean nothing anyway.
add_test(NAME bench_smoke_peers COMMAND kata_benchmarks --benchmark_min_time=0.01
         "--benchmark_filter=^(BM_PoseSearch|BM_IndexRetrieval)/motions:10/ref_frames:100/markers:30/|^BM_KioskCalibration/motions:1/|^BM_KioskCalibrationTrainer/repetitions:1$")
set_tests_properties(bench_smoke_peers PROPERTIES LABELS bench-smoke TIMEOUT 300)

# The peers answer what the benchmarks claim (k-d tree = exhaustive search, ...).
add_executable(bench_peer_tests motion_matching_test.cpp)
target_link_libraries(bench_peer_tests PRIVATE kata_bench_peers GTest::gtest_main kata_warnings)
kata_discover_tests(bench_peer_tests LABELS unit)
