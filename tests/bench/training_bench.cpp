// The regression training load of one user: 10 motions cut into 3 primitives each, 100
// aligned samples per primitive (10 motions x 300 frames) of 90 candidates (30 markers
// x 3 root-relative coordinates). Per primitive: screening + stepwise selection, then
// the fits of every subset of the chosen variables. The figure is the whole set.
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "engine/method/regression.hpp"
#include "engine/synth/minimum_jerk_actor.hpp"
#include "engine/synth/ordered_draws.hpp"

namespace kata {
namespace {

constexpr int kMotions = 10, kPrimitivesPerMotion = 3, kSamples = 100, kMarkers = 30;

struct TrainingSet {
  Eigen::MatrixXd candidates;  // samples x (3 * kMarkers), mm
  Eigen::VectorXd objective;   // actor's travel distance, mm
};

// One primitive: a third of the markers carry the stroke (a minimum-jerk displacement
// along a straight line plus a bow across it), the rest only sway and sensor noise. Each body
// part of the user runs a little ahead of or behind the actor, its own way, so no single
// coordinate is an exact function of y and the selection has work to do.
TrainingSet make_primitive(std::mt19937& rng) {
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> uniform(-1, 1), amplitude(150, 600);
  TrainingSet set{Eigen::MatrixXd(kSamples, 3 * kMarkers), Eigen::VectorXd(kSamples)};
  const double travel = amplitude(rng);
  std::vector<Eigen::Vector3d> base(kMarkers), stroke(kMarkers), bow(kMarkers);
  std::vector<double> lag(kMarkers), wobble(kMarkers), sway_cycles(kMarkers), sway_phase(kMarkers);
  std::vector<bool> moving(kMarkers);
  for (int m = 0; m < kMarkers; ++m) {
    base[m] = draw_vector3<Eigen::Vector3d>(uniform, rng) * 800;
    moving[m] = rng() % 3 == 0;
    stroke[m] = draw_vector3<Eigen::Vector3d>(uniform, rng) * amplitude(rng);
    bow[m] = draw_vector3<Eigen::Vector3d>(uniform, rng) * 60;
    lag[m] = 0.08 * uniform(rng);
    wobble[m] = 0.05 * uniform(rng);
    sway_cycles[m] = 1.5 + uniform(rng);
    sway_phase[m] = std::numbers::pi * uniform(rng);
  }
  for (int i = 0; i < kSamples; ++i) {
    const double tau = static_cast<double>(i) / (kSamples - 1);
    set.objective(i) = travel * minimum_jerk(tau);
    for (int m = 0; m < kMarkers; ++m) {
      const double user_tau = tau + lag[m] + wobble[m] * std::sin(2 * std::numbers::pi * tau);
      Eigen::Vector3d p = base[m];
      if (moving[m]) p += stroke[m] * minimum_jerk(user_tau) + bow[m] * std::sin(std::numbers::pi * user_tau);
      // Body sway, slow and different on each axis, and sensor noise.
      for (int axis = 0; axis < 3; ++axis) {
        const double sway = 20 * std::sin(2 * std::numbers::pi * sway_cycles[m] * tau + sway_phase[m] + axis);
        set.candidates(i, 3 * m + axis) = p[axis] + sway + 1.5 * normal(rng);
      }
    }
  }
  return set;
}

void BM_StepwiseSelection(benchmark::State& state) {
  std::mt19937 rng(2024);
  std::vector<TrainingSet> sets;
  for (int k = 0; k < kMotions * kPrimitivesPerMotion; ++k) sets.push_back(make_primitive(rng));
  const StepwiseParams params;
  double variables = 0, r2 = 0;
  for (auto _ : state) {
    variables = r2 = 0;
    for (const TrainingSet& set : sets) {
      const StepwiseResult result = select_stepwise(set.candidates, set.objective, params);
      if (!result.fit.variables.empty()) {
        const std::vector<RegressionFit> subsets = fit_all_subsets(set.candidates, set.objective, result.fit.variables);
        benchmark::DoNotOptimize(subsets.data());
      }
      variables += static_cast<double>(result.fit.variables.size());
      r2 += result.fit.r2;
    }
  }
  const auto count = static_cast<double>(sets.size());
  state.counters["primitives"] = count;
  state.counters["mean_variables"] = variables / count;
  state.counters["mean_r2"] = r2 / count;
}
BENCHMARK(BM_StepwiseSelection)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace kata
