// The frame step's cost (one step for 10 motions x 3 primitives x 100 reference
// frames x 30 markers under 50 us p99). Every step is timed on its own into a buffer
// sized before the loop, so the p50/p99/max counters are per-step figures, not a mean:
// p50_us/p99_us/max_us in the thread's CPU time (what the step costs; preemption by
// other processes excluded), p99_wall_us on the steady clock (what a loop on this
// machine, as loaded as it is, would see). On a virtual machine where the thread CPU
// clock is a system call (1.4-3.6 us per read on the development machine) about one
// read's worth of it falls inside each timed step: see docs/runtime.md.
// Arguments: motions, reference frames per primitive, markers, recogniser kind
// (0 instant, 1 One Pass DP, 2 smoothed); 3 primitives per motion, kata's retriever.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/runtime/frame_step.hpp"
#include "engine/runtime/move_detector.hpp"
#include "engine/synth/ordered_draws.hpp"
#include "tests/engine/runtime/step_tables.hpp"

namespace {

using kata::test::StepTablesShape;

constexpr std::size_t kPrimitives = 3;
constexpr std::size_t kInputFrames = 4096;  // a noisy walk through every primitive, replayed in a loop

double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

std::vector<kata::Frame> inputs(const StepTablesShape& shape) {
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0.0f, 5.0f);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<kata::Frame> frames;
  std::size_t m = 0, p = 0;
  double s = 0;
  for (std::size_t i = 0; i < kInputFrames; ++i) {
    s += 1.0 / 40.0;
    if (s > 1.0) {
      s = 0;
      p = (p + 1) % shape.primitives;
      if (p == 0) m = (m + 1) % shape.motions;
    }
    kata::Frame f = kata::test::step_user_frame(shape, m, p, s);
    for (std::size_t u = 0; u < shape.markers; ++u) {
      f.set_marker(u, f.position_mm[u] + kata::draw_vector3<kata::Vec3f>(noise, rng));
    }
    if (uniform(rng) < 0.1) f.valid[1] = false;  // a selected marker occluded now and then
    frames.push_back(f);
  }
  return frames;
}

// One step per iteration on tables of the given shape; pattern_floor as
// FrameStepParams::pattern_floor (BM_FrameStepWithoutPatternFloor: the A/B of it).
void frame_step_benchmark(benchmark::State& state, bool pattern_floor) {
  StepTablesShape shape;
  shape.motions = static_cast<std::size_t>(state.range(0));
  shape.primitives = kPrimitives;
  shape.frames = static_cast<std::uint32_t>(state.range(1));
  shape.markers = static_cast<std::size_t>(state.range(2));
  shape.variables = 3;
  const kata::Tables tables = kata::test::step_tables(shape);
  kata::FrameStepParams params;
  params.recogniser.kind = static_cast<kata::RecogniserKind>(state.range(3));
  params.pattern_floor = pattern_floor;
  kata::FrameStep step(tables, params);
  const std::vector<kata::Frame> frames = inputs(shape);
  for (std::size_t i = 0; i < 200; ++i) benchmark::DoNotOptimize(step.step(frames[i]));  // warm caches

  std::vector<double> cpu_us, wall_us;
  cpu_us.reserve(1u << 20);
  wall_us.reserve(1u << 20);
  std::size_t i = 0;
  for (auto _ : state) {
    const double cpu_start = thread_cpu_us();
    const auto start = std::chrono::steady_clock::now();
    kata::PoseOutput out = step.step(frames[i]);
    const auto end = std::chrono::steady_clock::now();
    const double cpu_end = thread_cpu_us();
    benchmark::DoNotOptimize(out);
    if (cpu_us.size() < cpu_us.capacity()) {
      cpu_us.push_back(cpu_end - cpu_start);
      wall_us.push_back(std::chrono::duration<double, std::micro>(end - start).count());
    }
    i = (i + 1) % frames.size();
  }
  std::sort(cpu_us.begin(), cpu_us.end());
  std::sort(wall_us.begin(), wall_us.end());
  const auto quantile = [](const std::vector<double>& sorted, double q) {
    return sorted.empty() ? 0.0 : sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(q * sorted.size()))];
  };
  state.counters["p50_us"] = quantile(cpu_us, 0.5);
  state.counters["p99_us"] = quantile(cpu_us, 0.99);
  state.counters["max_us"] = quantile(cpu_us, 1.0);
  state.counters["p99_wall_us"] = quantile(wall_us, 0.99);
  state.SetLabel(std::string(kata::to_string(params.recogniser.kind)));
}

void BM_FrameStep(benchmark::State& state) { frame_step_benchmark(state, true); }
void BM_FrameStepWithoutPatternFloor(benchmark::State& state) { frame_step_benchmark(state, false); }

void frame_step_arguments(benchmark::internal::Benchmark* b) {
  b->ArgNames({"motions", "ref_frames", "markers", "recogniser"});
  for (int recogniser : {0, 1, 2}) b->Args({10, 100, 30, recogniser});  // the target size
  for (int motions : {1, 3, 5, 16}) b->Args({motions, 100, 30, 2});
  for (int frames : {25, 50, 200, 400}) b->Args({10, frames, 30, 2});
  for (int markers : {10, 20, 41, 64}) b->Args({10, 100, markers, 2});
  // The paper's instant matcher against the One Pass DP baseline over the same ranges
  // (docs/benchmarks.md, "Peers side by side", fits how each grows).
  for (int recogniser : {0, 1}) {
    for (int motions : {1, 3, 5, 16}) b->Args({motions, 100, 30, recogniser});
    for (int frames : {25, 50, 200, 400}) b->Args({10, frames, 30, recogniser});
    for (int markers : {10, 20, 41, 64}) b->Args({10, 100, markers, recogniser});
  }
}

// The move detector alone (engine/runtime/move_detector.hpp), per frame, after the frame
// step of the target tables (10 motions x 3 primitives x 100 frames x 30 markers, the
// smoothed recogniser): observe() and next_event() on the step's outputs, precomputed.
void BM_MoveDetector(benchmark::State& state) {
  StepTablesShape shape;
  shape.motions = 10;
  shape.primitives = kPrimitives;
  shape.frames = 100;
  shape.markers = 30;
  const kata::Tables tables = kata::test::step_tables(shape);
  kata::FrameStep step(tables, kata::FrameStepParams{});
  step.set_coordinate_scale(1.0);
  std::vector<kata::Frame> frames = inputs(shape);
  std::vector<kata::PoseOutput> poses;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i].capture_time_ns = static_cast<std::int64_t>(i) * 33'333'333;
    poses.push_back(step.step(frames[i]));
  }
  kata::MoveDetector detector(tables);
  std::size_t i = 0;
  std::uint64_t events = 0;
  kata::MoveEvent event;
  for (auto _ : state) {
    detector.observe(poses[i], frames[i]);
    while (detector.next_event(event)) ++events;
    if (++i == frames.size()) {
      i = 0;
      detector.reset();  // the replay starts over: its capture times too
    }
  }
  benchmark::DoNotOptimize(events);
  state.counters["events"] = static_cast<double>(events);
}
BENCHMARK(BM_MoveDetector);

// The retrieval rules alone, for the default tables (10 motions x 3 primitives x 100
// frames x 30 markers): the part of the step after recognition and estimation.
void BM_Retrieve(benchmark::State& state) {
  StepTablesShape shape;
  shape.motions = 10;
  shape.primitives = kPrimitives;
  shape.frames = 100;
  shape.markers = 30;
  const kata::Tables tables = kata::test::step_tables(shape);
  kata::RetrieverParams params;
  params.kind = static_cast<kata::RetrieverKind>(state.range(0));
  const std::unique_ptr<kata::Retriever> retriever = kata::make_retriever(tables, params);
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 15.0);
  std::vector<double> estimates;
  for (int k = 0; k < 1000; ++k) estimates.push_back(std::fmod(10.0 * k * 0.7, 990.0) + noise(rng));
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(retriever->retrieve(3, 1, estimates[i]));
    i = (i + 1) % estimates.size();
  }
  state.SetLabel(std::string(kata::to_string(params.kind)));
}

BENCHMARK(BM_Retrieve)->ArgName("retriever")->DenseRange(0, 2)->Unit(benchmark::kNanosecond);

BENCHMARK(BM_FrameStep)->Apply(frame_step_arguments)->Unit(benchmark::kMicrosecond);
// The paper's retrieval alone, at the target size only: what the pattern floor costs.
BENCHMARK(BM_FrameStepWithoutPatternFloor)
    ->ArgNames({"motions", "ref_frames", "markers", "recogniser"})
    ->Args({10, 100, 30, 0})
    ->Args({10, 100, 30, 1})
    ->Args({10, 100, 30, 2})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
