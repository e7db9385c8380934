// The recognisers' step at the target size (10 motions x 3 primitives x 100
// reference frames x 30 markers; the whole frame step must stay under 50 us p99) and
// how it grows. Run in a Release build (build/release) for figures.
#include <benchmark/benchmark.h>

#include <limits>
#include <random>
#include <string>
#include <vector>

#include "engine/runtime/recogniser.hpp"
#include "tests/engine/runtime/recognition_tables.hpp"

namespace kata {
namespace {

// Live frames: reference frames of random primitives with 30 mm of noise and a marker
// occluded now and then, so that no branch is always taken.
std::vector<std::vector<double>> live_frames(const Tables& tables, std::size_t count) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 30.0);
  std::vector<std::vector<double>> frames;
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t m = rng() % tables.motions.size();
    const std::size_t p = rng() % tables.motions[m].primitives.size();
    auto frame = test::reference_frame(tables, m, p, rng() % tables.motions[m].primitives[p].reference_frames);
    for (double& v : frame) v += noise(rng);
    if (rng() % 5 == 0) frame[3 * (rng() % tables.user_markers.size())] = std::numeric_limits<double>::quiet_NaN();
    frames.push_back(std::move(frame));
  }
  return frames;
}

// Arguments: kind, motions (3 primitives each), reference frames per primitive, markers.
void BM_Recogniser(benchmark::State& state) {
  const auto kind = static_cast<RecogniserKind>(state.range(0));
  const Tables tables =
      test::recognition_tables(static_cast<std::size_t>(state.range(1)), 3, static_cast<std::uint32_t>(state.range(2)),
                               static_cast<std::size_t>(state.range(3)));
  RecogniserParams params;
  params.kind = kind;
  auto recogniser = make_recogniser(tables, params);
  const auto frames = live_frames(tables, 256);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(recogniser->step(frames[i++ % frames.size()]));
  }
  state.SetLabel(std::string(to_string(kind)));
}

void sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"kind", "motions", "frames", "markers"});
  for (int kind = 0; kind < 3; ++kind) {
    b->Args({kind, 10, 100, 30});  // the target size
    b->Args({kind, 5, 100, 30});   // half the motions
    b->Args({kind, 10, 50, 30});   // half the reference frames
    b->Args({kind, 10, 100, 15});  // half the markers
    b->Args({kind, 1, 100, 30});   // one motion: the reference data fits in a core's L2 cache
  }
}

BENCHMARK(BM_Recogniser)->Apply(sizes);

}  // namespace
}  // namespace kata
