// The training time of a kiosk calibration: one user imitates each of the
// motions once, and kata::train (the whole offline pipeline `kata train` runs:
// segmentation, objective choice, DTW pairing, stepwise selection, every subset fit)
// turns them into tables while the user waits. Compared with the frame period at 30 Hz
// (33.3 ms) as counters: frame_periods = wall time / frame period, frame_periods_cpu the
// same in the thread's CPU time (preemption by other processes excluded).
//
// Each motion: the embedded minimum-jerk actor punching `repetitions` times at 30 Hz
// (1.6 s per punch + 0.6 s of rest: 2 repetitions = 3.8 s, 115 frames), and a synthetic
// user (engine/synth) imitating it. One user: the same body for every motion (no
// per-segment jitter), each take with its own tempo change, noise and lag draw (seed).
// Markers: the first `markers` in tests/bench/peer_tables.hpp's group round-robin order,
// for actor and user alike.
// Arguments: motions, repetitions per motion, markers.
//
// BM_KioskCalibrationTrainer: what a kiosk visitor waits for, the way the
// kiosk does it: engine/kiosk's CalibrationTrainer on two motions (right punch and its
// mirror, `repetitions` punches each: 2 = 3.8 s, 115 frames per motion, plus the
// 0.6 s lag recorded after) whose recordings the control side filled with a synthetic
// visitor (body 0.8 of the actor's, tests/engine/kiosk/kiosk_installation.hpp). Each
// iteration is one whole hand-over: request, copy out, kata::train with the sync
// protocol, the FrameStep built in a slot, the result polled and the slot taken and
// released. Run with --benchmark_repetitions=20 (docs/kiosk.md): the mean, median,
// min, max and standard deviation are the distribution over repetitions (one run when
// the smoke test calls it). Counter ms = wall milliseconds per calibration.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <string>
#include <vector>

#include "engine/core/resample.hpp"
#include "engine/kiosk/calibration_trainer.hpp"
#include "engine/method/marker_groups.hpp"
#include "engine/method/training.hpp"
#include "engine/synth/minimum_jerk_actor.hpp"
#include "engine/synth/synthetic_user.hpp"
#include "tests/bench/peer_tables.hpp"
#include "tests/engine/kiosk/kiosk_installation.hpp"

namespace kata::bench {
namespace {

constexpr double kRateHz = 30.0;

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

std::vector<TrainingMotion> kiosk_session(int motions, int repetitions, std::size_t markers) {
  SynthActorOptions options;
  options.rate_hz = kRateHz;
  options.repetitions = repetitions;
  const Recording actor = synthesize_punch_actor(options);
  const ResolvedGroups groups = resolve_groups(*builtin_group_set("cmu41"), actor.layout());
  std::vector<std::string> labels = marker_preference_order(actor.layout());
  labels.resize(markers);
  std::vector<TrainingMotion> session;
  for (int m = 0; m < motions; ++m) {
    SyntheticUserParams user;
    user.seed = static_cast<std::uint32_t>(m + 1);
    user.segment_scale_jitter = 0.0;  // one body for every motion
    session.push_back({"motion" + std::to_string(m),
                       select_markers(actor, labels),
                       {select_markers(synthesize_user(actor, groups, user).user, labels)}});
  }
  return session;
}

void BM_KioskCalibration(benchmark::State& state) {
  const int motions = static_cast<int>(state.range(0)), repetitions = static_cast<int>(state.range(1));
  const std::vector<TrainingMotion> session =
      kiosk_session(motions, repetitions, static_cast<std::size_t>(state.range(2)));
  const TrainingParams params;
  double wall_s = 0, cpu_s = 0;
  std::size_t primitives = 0;
  for (auto _ : state) {
    const double cpu_start = thread_cpu_s();
    const auto start = std::chrono::steady_clock::now();
    const TrainingResult result = train(session, params);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    cpu_s += thread_cpu_s() - cpu_start;
    primitives = 0;
    for (const MotionTable& m : result.tables.motions) primitives += m.primitives.size();
    benchmark::DoNotOptimize(result.tables.motions.data());
  }
  const auto iterations = static_cast<double>(state.iterations());
  state.counters["frame_periods"] = wall_s / iterations * kRateHz;
  state.counters["frame_periods_cpu"] = cpu_s / iterations * kRateHz;
  state.counters["primitives"] = static_cast<double>(primitives);
  state.counters["frames_per_motion"] = static_cast<double>(session.front().actor.frame_count());
}

void kiosk_arguments(benchmark::internal::Benchmark* b) {
  b->ArgNames({"motions", "repetitions", "markers"});
  for (int motions : {1, 2, 5, 10}) b->Args({motions, 2, 30});  // 10: the kiosk calibration
  for (int repetitions : {1, 4, 8}) b->Args({2, repetitions, 30});
  for (int markers : {15, 20, 41}) b->Args({2, 2, markers});
}

BENCHMARK(BM_KioskCalibration)->Apply(kiosk_arguments)->Unit(benchmark::kMillisecond);

void BM_KioskCalibrationTrainer(benchmark::State& state) {
  const test::KioskInstallation installation = test::build_kiosk_installation(static_cast<int>(state.range(0)));
  const KioskOptions options;
  CalibrationTrainer trainer(installation.tables, options, FrameStepParams{});
  // The control side's part, once: the visitor's frames recorded as the kiosk records them.
  for (std::size_t i = 0; i < trainer.session_motions(); ++i) {
    const SyntheticUser visitor =
        test::kiosk_visitor(installation, trainer.session_motion(i), 101 + static_cast<std::uint32_t>(i));
    trainer.begin_recording(i);
    for (std::size_t f = 0; f < trainer.recording_capacity(i); ++f) {
      trainer.record(i, f, visitor.user.frame(std::min(f, visitor.user.frame_count() - 1)));
    }
  }
  std::uint32_t generation = 0;
  double wall_s = 0, cpu_s = 0;
  for (auto _ : state) {
    const double cpu_start = thread_cpu_s();
    const auto start = std::chrono::steady_clock::now();
    ++generation;
    if (!trainer.request_training(generation) || !trainer.train_pending()) {
      state.SkipWithError("the trainer took no job");
      break;
    }
    const CalibrationResult r = trainer.poll(generation);
    if (!r.ready || r.outcome != CalibrationOutcome::kVisitorTables || trainer.take(r.slot, generation) == nullptr) {
      state.SkipWithError((std::string("calibration: ") + describe(r.outcome) + ": " + trainer.last_problem()).c_str());
      break;
    }
    trainer.release(r.slot);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    cpu_s += thread_cpu_s() - cpu_start;
  }
  const auto iterations = static_cast<double>(state.iterations());
  state.counters["ms"] = wall_s / iterations * 1e3;
  state.counters["frame_periods"] = wall_s / iterations * kRateHz;
  state.counters["frame_periods_cpu"] = cpu_s / iterations * kRateHz;
  state.counters["min_r2"] = static_cast<double>(trainer.last_min_r2());
  state.counters["frames_per_motion"] = static_cast<double>(trainer.recording_capacity(0));
}

BENCHMARK(BM_KioskCalibrationTrainer)
    ->ArgName("repetitions")
    ->Arg(1)
    ->Arg(2)
    ->ComputeStatistics("min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); })
    ->ComputeStatistics("max", [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); })
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace kata::bench
