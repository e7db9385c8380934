// The motion-matching peer of the benchmarks answers what it claims: the k-d tree finds
// exactly the row the exhaustive search finds, the features are what the header says,
// and the peer tables are what the benchmarks assume.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>

#include "tests/bench/motion_matching.hpp"
#include "tests/bench/peer_tables.hpp"

namespace kata::bench {
namespace {

// A small shape keeps the test quick; the search code does not depend on the size.
const Tables& small_tables() {
  static const Tables tables = peer_tables({4, 40, 30});
  return tables;
}

TEST(PeerTables, ActorFramesAreSyntheticTakesNotStraightSweeps) {
  const Tables& t = small_tables();
  ASSERT_EQ(t.motions.size(), 4u);
  ASSERT_EQ(t.actor_markers.size(), 30u);
  EXPECT_EQ(validate_tables(t), "");
  EXPECT_EQ(t.actor_markers[0], "LFHD");  // group round-robin: the head's first marker,
  EXPECT_EQ(t.actor_markers[2], "LFWT");  // the pelvis' first, ...
  for (const MotionTable& m : t.motions) {
    ASSERT_EQ(m.actor_frames, 3u * 40u);
    for (float v : m.actor_positions) ASSERT_TRUE(std::isfinite(v));
  }
  // Two performers differ: motion 0 and motion 1 are not the same poses.
  double difference = 0;
  for (std::size_t i = 0; i < t.motions[0].actor_positions.size(); ++i) {
    difference =
        std::max(difference, std::abs(double{t.motions[0].actor_positions[i]} - t.motions[1].actor_positions[i]));
  }
  EXPECT_GT(difference, 50.0);
  EXPECT_THROW(peer_tables({4, 40, 14}), std::invalid_argument);
  EXPECT_THROW(peer_tables({17, 40, 30}), std::invalid_argument);
}

TEST(PoseDatabase, HoldsEveryActorFrameWithTheDocumentedFeatures) {
  const Tables& t = small_tables();
  const PoseDatabase whole(t, whole_pose_features(t));
  EXPECT_EQ(whole.size(), 4u * 120u);
  EXPECT_EQ(whole.dimensions(), 90u);
  // Row of motion 2 frame 7: marker 5 relative to the mean of the pelvis markers.
  const std::size_t entry = 2 * 120 + 7;
  EXPECT_EQ(whole.motion(entry), 2);
  EXPECT_EQ(whole.actor_frame(entry), 7u);
  const float* pose = &t.motions[2].actor_positions[7 * 30 * 3];
  const PoseFeatureSpec spec = whole_pose_features(t);
  ASSERT_EQ(spec.root_markers.size(), 2u);  // LFWT and RFWT are among the first 30, LBWT and RBWT not
  for (int axis = 0; axis < 3; ++axis) {
    double root = 0;
    for (std::uint16_t r : spec.root_markers) root += pose[r * 3 + axis];
    root /= 2;
    EXPECT_NEAR(whole.row(entry)[5 * 3 + axis], pose[5 * 3 + axis] - root, 1e-3);
  }
  const PoseDatabase key(t, key_marker_features(t, kWristsAndHeels));
  EXPECT_EQ(key.dimensions(), 24u);  // 4 markers x (position + velocity) x 3 axes
  EXPECT_EQ(PoseDatabase(t, key_marker_features(t, kWrists)).dimensions(), 12u);
  // Velocity of the first key marker (LWRA) at motion 2 frame 7: its root-relative
  // displacement since frame 6, mm per frame.
  const float* before = pose - 30 * 3;
  std::size_t lwra = 0;
  while (t.actor_markers[lwra] != "LWRA") ++lwra;
  for (int axis = 0; axis < 3; ++axis) {
    double root = 0, previous_root = 0;
    for (std::uint16_t r : spec.root_markers) {
      root += pose[r * 3 + axis] / 2.0;
      previous_root += before[r * 3 + axis] / 2.0;
    }
    EXPECT_NEAR(key.row(entry)[axis], pose[lwra * 3 + axis] - root, 1e-3);
    EXPECT_NEAR(key.row(entry)[12 + axis], (pose[lwra * 3 + axis] - root) - (before[lwra * 3 + axis] - previous_root),
                1e-3);
  }
}

TEST(PoseDatabase, RefusesAnIncompletePoseSaying) {
  Tables t = small_tables();
  t.motions[1].actor_positions[3 * 30 * 3 + 4] = std::nanf("");
  try {
    PoseDatabase database(t, whole_pose_features(t));
    FAIL() << "an invalid marker was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("motion 1 'motion1' frame 3"), std::string::npos) << e.what();
  }
  Tables no_wrists = small_tables();
  for (std::string& label : no_wrists.actor_markers) {
    if (label == "RWRA") label = "X";
  }
  EXPECT_THROW(key_marker_features(no_wrists, kWrists), std::invalid_argument);
}

// An exact copy of a database row is found at distance 0, by both searches.
TEST(PoseSearch, FindsARowItself) {
  const Tables& t = small_tables();
  const PoseDatabase database(t, whole_pose_features(t));
  const PoseKdTree tree(database);
  for (std::size_t entry : {0u, 77u, 250u, 479u}) {
    const PoseMatch brute = nearest_by_brute_force(database, database.row(entry));
    const PoseMatch kd = tree.nearest(database.row(entry));
    EXPECT_EQ(brute.squared_distance, 0.0f);
    EXPECT_EQ(kd.squared_distance, 0.0f);
    // A row may have an exact twin (a held pose); then either is right.
    EXPECT_EQ(nearest_by_brute_force(database, database.row(brute.entry)).squared_distance, 0.0f);
  }
}

// The benchmarks' claim: the k-d tree is exact, so both searches answer every query with
// the same row (distinct noisy queries: no ties), on both feature sets.
TEST(PoseSearch, KdTreeAgreesWithBruteForceOnTheBenchmarkQueries) {
  const Tables& t = small_tables();
  const std::vector<PeerQuery> queries = peer_query_walk(t, 300);
  for (const PoseFeatureSpec& spec :
       {whole_pose_features(t), key_marker_features(t, kWristsAndHeels), key_marker_features(t, kWrists)}) {
    const PoseDatabase database(t, spec);
    const PoseKdTree tree(database);
    std::vector<float> query(database.dimensions());
    std::set<std::size_t> distinct;
    for (const PeerQuery& q : queries) {
      database.features(q.positions.data(), q.previous_positions.data(), query.data());
      const PoseMatch brute = nearest_by_brute_force(database, query.data());
      const PoseMatch kd = tree.nearest(query.data());
      ASSERT_EQ(kd.entry, brute.entry) << "dimensions " << database.dimensions() << ", motion " << q.motion << " frame "
                                       << q.actor_frame;
      EXPECT_NEAR(kd.squared_distance, brute.squared_distance, 1e-4 * brute.squared_distance);
      distinct.insert(brute.entry);
    }
    EXPECT_GT(distinct.size(), 100u);  // the queries walk the database, not one spot of it
  }
}

// The peer is a fair one: with 10 mm of noise the whole-pose search lands on the true
// motion within 2 frames of the truth for 146 of these 300 queries (measured). The rest
// fall in held poses (the rest and the hold between punches), which look alike at every
// frame of the hold: a pose search has no time context there. It never answers a row
// further from the query than the true frame's own row (it is exact).
TEST(PoseSearch, WholePoseFindsTheTrueFrameWhereThePoseTellsIt) {
  const Tables& t = small_tables();
  const PoseDatabase database(t, whole_pose_features(t));
  const std::vector<PeerQuery> queries = peer_query_walk(t, 300);
  std::vector<float> query(database.dimensions());
  int near = 0;
  for (const PeerQuery& q : queries) {
    database.features(q.positions.data(), q.previous_positions.data(), query.data());
    const PoseMatch m = nearest_by_brute_force(database, query.data());
    near += database.motion(m.entry) == q.motion &&
            std::abs(static_cast<int>(database.actor_frame(m.entry)) - static_cast<int>(q.actor_frame)) <= 2;
    const float* truth = database.row(std::size_t{q.motion} * 120 + q.actor_frame);
    float truth_distance = 0;
    for (std::size_t d = 0; d < database.dimensions(); ++d)
      truth_distance += (truth[d] - query[d]) * (truth[d] - query[d]);
    EXPECT_LE(m.squared_distance, truth_distance * (1 + 1e-5f));
  }
  EXPECT_GE(near, 140);
}

}  // namespace
}  // namespace kata::bench
