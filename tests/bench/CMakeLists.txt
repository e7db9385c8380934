# Benchmarks of the offline training and of the frame step (Google Benchmark). Run the
# binary for figures, in a Release build (build/release): times from a Debug or
# sanitizer build mean nothing.
# The ctest entry (label bench-smoke) only checks that every benchmark still runs; no
# test asserts a time, since the machine it runs on is shared.
find_package(benchmark REQUIRED)

add_executable(kata_benchmarks
  training_bench.cpp
  frame_step_bench.cpp
)
target_link_libraries(kata_benchmarks PRIVATE kata::engine benchmark::benchmark benchmark::benchmark_main kata_warnings)

add_test(NAME bench_smoke COMMAND kata_benchmarks --benchmark_min_time=0.01)
set_tests_properties(bench_smoke PROPERTIES LABELS bench-smoke TIMEOUT 300)
