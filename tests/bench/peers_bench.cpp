// Peers side by side: kata's retrieval by the regression index against the
// motion-matching search a user would otherwise pick, on the same database (every actor
// frame of the tables, tests/bench/peer_tables.hpp) and the same walk of queries.
//  - BM_IndexRetrieval: the retriever (kata's rules, engine/runtime/retriever) given the
//    motion and primitive the recogniser found and the regression's objective estimate:
//    a binary search of the primitive's index, then n candidates, O(log J + n).
//  - BM_PoseSearch: the nearest actor frame to the query pose over every actor frame of
//    every motion, exhaustively or by a k-d tree (nanoflann), on the whole pose or on a
//    reduced key-marker set (tests/bench/motion_matching.hpp says what each is).
//    features: 0 whole pose (3 x markers dimensions), 1 wrists and heels, positions and
//    velocities (24), 2 wrists alone (12). kd_tree: 0 exhaustive, 1 k-d tree.
// Counter truth_within_2 (pose search): the fraction of the first 256 queries answered with the true
// motion and an actor frame at most 2 frames from the truth, to show the peer does its
// job (held poses between punches are ambiguous to any pose search). The regression
// index of these tables is constructed (step_tables), so its accuracy is not compared.
// Arguments: motions (3 primitives each), reference frames per primitive (= actor frames
// per primitive), markers, then the retriever kind or the feature set and the search.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "engine/runtime/retriever.hpp"
#include "tests/bench/motion_matching.hpp"
#include "tests/bench/peer_tables.hpp"

namespace kata::bench {
namespace {

constexpr std::size_t kQueries = 2048;
constexpr std::size_t kTruthQueries = 256;  // the first of them, for truth_within_2 (cheap in a Debug smoke run)

struct PeerInput {
  Tables tables;
  std::vector<PeerQuery> queries;
};

// Built once per shape: the benchmarks of one shape share their database and queries.
const PeerInput& peer_input(std::size_t motions, std::uint32_t ref_frames, std::size_t markers) {
  static std::map<std::tuple<std::size_t, std::uint32_t, std::size_t>, std::unique_ptr<PeerInput>> cache;
  auto& slot = cache[{motions, ref_frames, markers}];
  if (!slot) {
    slot = std::make_unique<PeerInput>();
    slot->tables = peer_tables({motions, ref_frames, markers});
    slot->queries = peer_query_walk(slot->tables, kQueries);
  }
  return *slot;
}

const PeerInput& input_of(const benchmark::State& state) {
  return peer_input(static_cast<std::size_t>(state.range(0)), static_cast<std::uint32_t>(state.range(1)),
                    static_cast<std::size_t>(state.range(2)));
}

bool near_truth(const PeerQuery& q, std::size_t motion, std::uint32_t actor_frame) {
  return motion == q.motion && std::abs(static_cast<long>(actor_frame) - static_cast<long>(q.actor_frame)) <= 2;
}

void BM_IndexRetrieval(benchmark::State& state) {
  const PeerInput& input = input_of(state);
  RetrieverParams params;
  params.kind = static_cast<RetrieverKind>(state.range(3));
  const std::unique_ptr<Retriever> retriever = make_retriever(input.tables, params);
  std::size_t i = 0;
  for (auto _ : state) {
    const PeerQuery& q = input.queries[i];
    benchmark::DoNotOptimize(retriever->retrieve(q.motion, q.primitive, q.objective_mm));
    i = (i + 1) % input.queries.size();
  }
  state.counters["database_frames"] = static_cast<double>(state.range(0) * 3 * state.range(1));
  state.SetLabel(std::string(to_string(params.kind)));
}

void BM_PoseSearch(benchmark::State& state) {
  const PeerInput& input = input_of(state);
  const std::int64_t features = state.range(3);
  const bool kd_tree = state.range(4) == 1;
  const PoseDatabase database(input.tables, features == 0   ? whole_pose_features(input.tables)
                                            : features == 1 ? key_marker_features(input.tables, kWristsAndHeels)
                                                            : key_marker_features(input.tables, kWrists));
  std::vector<float> queries(input.queries.size() * database.dimensions());
  for (std::size_t q = 0; q < input.queries.size(); ++q) {
    database.features(input.queries[q].positions.data(), input.queries[q].previous_positions.data(),
                      &queries[q * database.dimensions()]);
  }
  std::unique_ptr<PoseKdTree> tree;
  if (kd_tree) tree = std::make_unique<PoseKdTree>(database);
  const auto search = [&](std::size_t q) {
    const float* query = &queries[q * database.dimensions()];
    return kd_tree ? tree->nearest(query) : nearest_by_brute_force(database, query);
  };
  double near = 0;
  for (std::size_t q = 0; q < kTruthQueries; ++q) {
    const PoseMatch match = search(q);
    near += near_truth(input.queries[q], database.motion(match.entry), database.actor_frame(match.entry));
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(search(i));
    i = (i + 1) % input.queries.size();
  }
  state.counters["truth_within_2"] = near / static_cast<double>(kTruthQueries);
  state.counters["database_frames"] = static_cast<double>(database.size());
  state.counters["dimensions"] = static_cast<double>(database.dimensions());
  const char* feature_name = features == 0 ? "whole pose" : features == 1 ? "wrists+heels" : "wrists";
  state.SetLabel(std::string(feature_name) + (kd_tree ? ", k-d tree" : ", brute force"));
}

// The target size (10 motions x 300 frames x 30 markers), then one size at a time.
constexpr int kMotions = 10, kRefFrames = 100, kMarkers = 30;

void sweep(benchmark::internal::Benchmark* b, const std::vector<int>& tail) {
  const auto args = [&](int motions, int frames, int markers) {
    std::vector<std::int64_t> a{motions, frames, markers};
    a.insert(a.end(), tail.begin(), tail.end());
    b->Args(a);
  };
  for (int motions : {1, 2, 5, 10, 16}) args(motions, kRefFrames, kMarkers);
  for (int frames : {25, 50, 200, 400}) args(kMotions, frames, kMarkers);
  for (int markers : {15, 20, 41}) args(kMotions, kRefFrames, markers);
}

void index_arguments(benchmark::internal::Benchmark* b) {
  b->ArgNames({"motions", "ref_frames", "markers", "retriever"});
  for (int kind : {0, 1}) b->Args({kMotions, kRefFrames, kMarkers, kind});
  sweep(b, {2});  // kata's default rule, kPredicted
}

void pose_arguments(benchmark::internal::Benchmark* b) {
  b->ArgNames({"motions", "ref_frames", "markers", "features", "kd_tree"});
  for (int features : {0, 1, 2}) {
    for (int kd : {0, 1}) sweep(b, {features, kd});
  }
}

BENCHMARK(BM_IndexRetrieval)->Apply(index_arguments)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_PoseSearch)->Apply(pose_arguments)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace kata::bench
