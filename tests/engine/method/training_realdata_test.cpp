// Training on real people (HDM05 actors bd, bk, dg): the paper's Table 1 in-sample, the
// predictive accuracy on takes left out, pooling takes, the null control, and the
// refusals of bad training input.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/resample.hpp"
#include "engine/io/asf_amc.hpp"
#include "engine/method/alignment.hpp"
#include "engine/method/body_size_reference.hpp"
#include "engine/method/evaluation.hpp"
#include "engine/method/found_groups.hpp"
#include "engine/method/training.hpp"
#include "engine/synth/synthetic_user.hpp"
#include "platform/linux/atomic_file.hpp"
#include "tests/support/mocap_data.hpp"

namespace kata {
namespace {

struct Take {
  const char* folder;
  const char* actor;  // bd, bk, dg
  const char* clip;   // e.g. "kickLFront1Reps_007"
};

class TrainingRealData : public test::RealData {
 protected:
  Recording load(const Take& t) {
    const std::string dir = std::string("asfamc/") + t.folder + "/";
    const AsfSkeleton skeleton = read_asf(path(dir + "HDM_" + t.actor + ".asf"));
    return resample(read_amc(path(dir + "HDM_" + t.actor + "_" + t.clip + "_120.amc"), skeleton, kDefaultAmcRateHz),
                    30.0);
  }
  // The actor frame each user frame corresponds to, by the same DTW training uses.
  static std::vector<double> aligned_truth(const Recording& take, const Recording& actor) {
    const TrainingParams params;
    const ResolvedGroups ga = resolve_groups(*guess_group_set(actor.layout()), actor.layout());
    const ResolvedGroups gu = resolve_groups(*guess_group_set(take.layout()), take.layout());
    const FramePairs pairs = align_dtw(group_series(take, gu, params.alignment_window),
                                       group_series(actor, ga, params.alignment_window), params.dtw);
    std::vector<double> truth(take.frame_count(), -1.0);
    for (std::size_t i = 0; i < pairs.size(); ++i)
      truth[pairs.user_frame[i]] = static_cast<double>(pairs.actor_frame[i]);
    return truth;
  }
  static std::vector<double> pooled_errors(const TrainingResult& r, const Recording& actor,
                                           const std::vector<Recording>& held_out,
                                           std::vector<double>* per_take_median = nullptr) {
    std::vector<double> all;
    for (const Recording& take : held_out) {
      const RetrievalScore s = score_retrieval(r.tables, 0, take, aligned_truth(take, actor));
      all.insert(all.end(), s.errors.begin(), s.errors.end());
      if (per_take_median) per_take_median->push_back(s.median_error);
    }
    return all;
  }
  static double median(std::vector<double> v) {
    if (v.empty()) return std::numeric_limits<double>::infinity();
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  }
};

// Training as for a synthetic user (engine/synth): its truth is the phase of the
// actor's motion (a kick at 60 % of the actor's range is at its top when the actor is
// at the actor's), so it is paired by phase, not by pose (training's default, which the
// independent truth of real takes follows; docs/method.md section 6).
TrainingParams by_phase() {
  TrainingParams params;
  params.dtw.path = DtwPath::kPhase;
  return params;
}

const char* kKick = "hdm05_kickLFront";
const char* kThrow = "hdm05_throwBasketball";

// Table 1 of the paper, measured as the paper did: in-sample, one imitation take per
// user and motion, the actor bd, the users bk and dg (skeletons unlike the actor's).
TEST_F(TrainingRealData, TableOneEveryPrimitiveFitsWithRSquaredAtLeast095) {
  struct Case {
    const char* motion;
    Take actor, user;
  };
  const std::vector<Case> cases = {
      {"front_kick", {kKick, "bd", "kickLFront1Reps_001"}, {kKick, "bk", "kickLFront1Reps_007"}},
      {"front_kick", {kKick, "bd", "kickLFront1Reps_001"}, {kKick, "dg", "kickLFront1Reps_013"}},
      {"throw", {kThrow, "bd", "throwBasketball_001"}, {kThrow, "bk", "throwBasketball_004"}},
      {"throw", {kThrow, "bd", "throwBasketball_001"}, {kThrow, "dg", "throwBasketball_007"}},
  };
  std::printf("  %-10s %-4s %-9s %-16s %-52s %6s %6s %6s\n", "motion", "user", "frames", "objective", "variables", "R2",
              "adjR2", "sd mm");
  // The paper's users imitated the animation as it played, so its pairs are by time:
  // the phase of the motion (DtwPath::kPhase stands in for that here). Training's
  // default pairs by pose (docs/method.md section 6); its figures are printed too, and
  // docs/benchmarks.md has both.
  for (const DtwPath path : {DtwPath::kPhase, DtwPath::kPose}) {
    const bool papers = path == DtwPath::kPhase;
    std::printf("  pairs by %s%s\n", papers ? "phase (the paper's protocol)" : "pose (training's default)",
                papers ? ": the goal R2 >= 0.95" : "");
    for (const Case& c : cases) {
      TrainingMotion m{c.motion, load(c.actor), {load(c.user)}};
      TrainingParams params;
      params.dtw.path = path;
      const TrainingResult r = train({m}, params);
      ASSERT_FALSE(r.motions[0].primitives.empty());
      for (const PrimitiveReport& p : r.motions[0].primitives) {
        std::string vars;
        for (const std::string& v : p.variables) vars += (vars.empty() ? "" : " ") + v;
        std::printf("  %-10s %-4s %3zu-%-5zu %-16s %-52s %6.3f %6.3f %6.1f\n", c.motion, c.user.actor, p.start, p.end,
                    p.objective_group.c_str(), vars.c_str(), p.r2, p.adjusted_r2, p.residual_sd);
        if (papers) {
          EXPECT_GE(p.r2, 0.95) << c.motion << " " << c.user.actor << " " << p.start;
        } else {
          // Measured: every primitive >= 0.977 but dg's first throw primitive, 0.949.
          EXPECT_GE(p.r2, 0.94) << c.motion << " " << c.user.actor << " " << p.start;
        }
        EXPECT_GE(p.variables.size(), 2u);
        EXPECT_LE(p.variables.size(), 6u);
      }
    }
  }
}

// Table 1 again with the users' body parts found from their data (engine/method/
// found_groups) instead of the built-in asf grouping: the same primitives, no R^2 lower
// by more than 0.01. Measured (docs/method.md): 15 of the 16 within 0.01 either way;
// bk's last throw primitive fits better with the found parts (0.984 -> 0.995).
TEST_F(TrainingRealData, TableOneWithGroupsFoundFromTheDataMatchesTheBuiltInGrouping) {
  const std::vector<std::pair<Take, Take>> cases = {
      {{kKick, "bd", "kickLFront1Reps_001"}, {kKick, "bk", "kickLFront1Reps_007"}},
      {{kKick, "bd", "kickLFront1Reps_001"}, {kKick, "dg", "kickLFront1Reps_013"}},
      {{kThrow, "bd", "throwBasketball_001"}, {kThrow, "bk", "throwBasketball_004"}},
      {{kThrow, "bd", "throwBasketball_001"}, {kThrow, "dg", "throwBasketball_007"}},
  };
  for (const auto& [actor_take, user_take] : cases) {
    TrainingMotion m{"motion", load(actor_take), {load(user_take)}};
    TrainingParams found;
    found.user_groups = find_groups({&m.users.front()}).set;
    const TrainingResult with_builtin = train({m}, TrainingParams{}), with_found = train({m}, found);
    const auto& a = with_builtin.motions[0].primitives;
    const auto& b = with_found.motions[0].primitives;
    ASSERT_EQ(a.size(), b.size()) << user_take.clip;
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].start, b[i].start);
      EXPECT_GE(b[i].r2, a[i].r2 - 0.01) << user_take.clip << " primitive " << a[i].start;
      std::printf("  %-22s %3zu-%-3zu R2 built-in %.4f found %.4f\n", user_take.clip, a[i].start, a[i].end, a[i].r2,
                  b[i].r2);
    }
  }
}

// Several motions in one tables file, written and read back whole.
TEST_F(TrainingRealData, SeveralMotionsGoIntoOneTablesFile) {
  const TrainingMotion kick{
      "front_kick", load({kKick, "bd", "kickLFront1Reps_001"}), {load({kKick, "bk", "kickLFront1Reps_007"})}};
  const TrainingMotion throw_{
      "throw", load({kThrow, "bd", "throwBasketball_001"}), {load({kThrow, "bk", "throwBasketball_004"})}};
  const TrainingResult r = train({kick, throw_}, TrainingParams{});
  ASSERT_EQ(r.tables.motions.size(), 2u);
  EXPECT_EQ(r.tables.motions[0].name, "front_kick");
  EXPECT_EQ(r.tables.motions[1].name, "throw");
  EXPECT_EQ(r.tables.motions[0].actor_frames, kick.actor.frame_count());
  const std::string file = ::testing::TempDir() + "/two_motions.tables";
  write_file_atomically(file, encode_tables(r.tables));
  const Tables back = read_tables(file);
  ASSERT_EQ(back.motions.size(), 2u);
  EXPECT_EQ(back.motions[1].primitives.size(), r.tables.motions[1].primitives.size());
  EXPECT_EQ(back.user_markers, r.tables.user_markers);
  for (std::size_t m = 0; m < 2; ++m) {
    for (std::size_t p = 0; p < back.motions[m].primitives.size(); ++p) {
      const PrimitiveTable& a = back.motions[m].primitives[p];
      const PrimitiveTable& b = r.tables.motions[m].primitives[p];
      EXPECT_EQ(a.by_objective, b.by_objective);
      EXPECT_EQ(a.subsets.size(), (std::size_t{1} << a.variables.size()) - 1);
      EXPECT_EQ(a.subsets.back().intercept, b.subsets.back().intercept);
    }
  }
}

// What matters: trained on two takes of a user, the retrieval on that user's other
// takes lands within a median of 2 frames of the aligned actor frame.
TEST_F(TrainingRealData, TwoTakesOfAUserPredictTheirOtherTakes) {
  struct Case {
    const char* user;
    std::vector<const char*> train, test;
  };
  const std::vector<Case> cases = {
      {"bk",
       {"kickLFront1Reps_007", "kickLFront1Reps_008"},
       {"kickLFront1Reps_009", "kickLFront1Reps_010", "kickLFront1Reps_011", "kickLFront1Reps_012"}},
      {"dg",
       {"kickLFront1Reps_013", "kickLFront1Reps_014"},
       {"kickLFront1Reps_015", "kickLFront1Reps_016", "kickLFront1Reps_017", "kickLFront1Reps_018"}},
  };
  const Recording actor = load({kKick, "bd", "kickLFront1Reps_001"});
  for (const Case& c : cases) {
    TrainingMotion m{"front_kick", actor, {}};
    for (const char* clip : c.train) m.users.push_back(load({kKick, c.user, clip}));
    const TrainingResult r = train({m}, TrainingParams{});
    std::vector<Recording> held_out;
    for (const char* clip : c.test) held_out.push_back(load({kKick, c.user, clip}));
    std::vector<double> per_take;
    const double med = median(pooled_errors(r, actor, held_out, &per_take));
    std::printf("  user %s: trained on 2 takes, held-out median error %.1f frames (per take:", c.user, med);
    for (double v : per_take) std::printf(" %.1f", v);
    std::printf("); predictive R2 per primitive:");
    for (const PrimitiveReport& p : r.motions[0].primitives) std::printf(" %.3f", p.predictive_r2);
    std::printf("\n");
    // Goal: a median within 2 frames. Measured: bk 2.0 (was 4.0 before the
    // body-size normalisation and the cross-take selection), dg 0.0.
    EXPECT_LE(med, 2.0) << c.user;
  }
}

// Synthetic users with known ground truth: a regression trained on one synthetic user
// retrieves, on a second one of another body size, the true actor frame. Ten pairs of
// users (seeds 1/2, 3/4, ... 19/20; body scale 0.85 trained, 1.15 applied; range of
// motion 0.6, time warp, lag, 3 mm noise, segments jittered by 10 %): one pair is an
// anecdote, the goal is about users in general.
TEST_F(TrainingRealData, SyntheticUserOfAnotherBodySizeRetrievesTheTrueFrame) {
  const Recording actor = load({kKick, "bd", "kickLFront1Reps_001"});
  const ResolvedGroups groups = resolve_groups(*guess_group_set(actor.layout()), actor.layout());
  std::vector<double> errors, self_errors;
  std::printf("  trained on a user of body scale 0.85, applied to one of 1.15, median error per pair:");
  for (std::uint32_t pair = 0; pair < 10; ++pair) {
    SyntheticUserParams small, tall;
    small.seed = 1 + 2 * pair;
    small.body_scale = 0.85;
    tall.seed = 2 + 2 * pair;
    tall.body_scale = 1.15;
    const SyntheticUser a = synthesize_user(actor, groups, small);
    const SyntheticUser b = synthesize_user(actor, groups, tall);
    const TrainingResult r = train({TrainingMotion{"front_kick", actor, {a.user}}}, by_phase());
    const RetrievalScore s = score_retrieval(r.tables, 0, b.user, b.actor_frame);
    // The same tables on the user they were trained on: what the DTW pairing allows.
    const RetrievalScore self = score_retrieval(r.tables, 0, a.user, a.actor_frame);
    EXPECT_GT(s.frames, 10u) << "pair " << pair;
    // The measured sizes stand in the ratio of the body scales, up to the segments'
    // jitter (each segment +/- 10 %, which the median over the size pairs narrows).
    EXPECT_NEAR(body_size_mm(b.user, r.tables) / body_size_mm(a.user, r.tables) / (1.15 / 0.85), 1.0, 0.1)
        << "pair " << pair;
    errors.insert(errors.end(), s.errors.begin(), s.errors.end());
    self_errors.insert(self_errors.end(), self.errors.begin(), self.errors.end());
    std::printf(" %.2f", s.median_error);
    if (pair == 0) {
      // The pair this test used alone before: 5.2 frames without body-size
      // normalisation, 2.2 with it but DTW pairs matched by equal direction changes.
      EXPECT_LE(s.median_error, 1.1);
    }
  }
  const double pooled = median(errors), self = median(self_errors);
  std::printf("; pooled %.2f frames (%zu frames); on the training users themselves %.2f\n", pooled, errors.size(),
              self);
  // Goal: a median within 1 frame. Measured 0.68 pooled over the ten pairs
  // (per pair 0.40 to 1.45: two of ten pairs are above 1 on their own).
  EXPECT_LE(pooled, 1.0);
  EXPECT_LE(self, 0.5);
}

// The recognition pattern's reference frames name the actor frames training paired them
// with, not a uniform stretch of the primitive: a user whose tempo changes within a move
// (time warp 0.5: the actor's clock runs at 0.5 to 1.5 times the user's) is at another
// place of the actor's primitive than the same fraction of their own frames says.
TEST_F(TrainingRealData, TheReferencePatternNamesTheActorFramesItWasPairedWith) {
  const Recording actor = load({kKick, "bd", "kickLFront1Reps_001"});
  const ResolvedGroups groups = resolve_groups(*guess_group_set(actor.layout()), actor.layout());
  std::vector<double> paired_errors, stretch_errors;
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    SyntheticUserParams params;
    params.seed = seed;
    params.time_warp = 0.5;
    const SyntheticUser user = synthesize_user(actor, groups, params);
    const TrainingResult r = train({TrainingMotion{"front_kick", actor, {user.user}}}, by_phase());
    const std::vector<PrimitiveTable>& primitives = r.tables.motions[0].primitives;
    ASSERT_EQ(primitives.size(), r.motions[0].primitives.size());
    for (std::size_t p = 0; p < primitives.size(); ++p) {
      const PrimitiveTable& table = primitives[p];
      const PrimitiveReport& report = r.motions[0].primitives[p];
      ASSERT_EQ(report.reference_user_frames.size(), table.reference_frames);
      ASSERT_EQ(table.reference_actor_frames.size(), table.reference_frames);
      const std::size_t frames = table.reference_frames;
      for (std::size_t j = 0; j < frames; ++j) {
        const double truth = user.actor_frame[report.reference_user_frames[j]];
        if (truth < table.actor_start || truth > table.actor_end - 1) continue;  // the lag, or a neighbour's frame
        const double stretch =
            table.actor_start + std::round(static_cast<double>(j) / std::max<std::size_t>(1, frames - 1) *
                                           (table.actor_end - table.actor_start - 1));
        paired_errors.push_back(std::fabs(table.reference_actor_frames[j] - truth));
        stretch_errors.push_back(std::fabs(stretch - truth));
      }
    }
  }
  const double paired = median(paired_errors), stretched = median(stretch_errors);
  double paired_mean = 0, stretched_mean = 0;
  for (std::size_t i = 0; i < paired_errors.size(); ++i) {
    paired_mean += paired_errors[i] / static_cast<double>(paired_errors.size());
    stretched_mean += stretch_errors[i] / static_cast<double>(stretch_errors.size());
  }
  std::printf(
      "  reference frames' actor frame against the synthetic truth (%zu frames): paired median %.2f mean %.2f, "
      "uniform stretch median %.2f mean %.2f\n",
      paired_errors.size(), paired, paired_mean, stretched, stretched_mean);
  ASSERT_GT(paired_errors.size(), 50u);
  // Measured: 125 frames, paired median 0.45 and mean 0.49 frames, the stretch 0.75 and
  // 0.84 (what the recogniser's matched frame stood for before tables version 3).
  EXPECT_LE(paired, 1.0);
  EXPECT_LT(paired_mean, 0.75 * stretched_mean);
}

// The body-size measure does not depend on the pose: on a skeleton (bone lengths fixed)
// every take of one person gives the same size whatever the first second shows, and a
// person with longer bones a larger one.
TEST_F(TrainingRealData, BodySizeIsTheSameForEveryTakeOfOnePerson) {
  const Recording first = load({kKick, "bk", "kickLFront1Reps_007"});
  const BodySizeReference reference = choose_body_size_reference({&first});
  ASSERT_GE(reference.pairs.size(), 4u);
  for (const char* clip : {"kickLFront1Reps_008", "kickLFront1Reps_010", "kickLFront1Reps_012"}) {
    const double size = body_size_mm(load({kKick, "bk", clip}), reference.pairs, reference.reference_size_mm);
    EXPECT_NEAR(size / reference.reference_size_mm, 1.0, 1e-3) << clip;
  }
  // Occlusion: a third of the pairs' markers hidden for the whole calibration still
  // measures the same size (the median over the pairs left).
  Recording hidden(first.layout(), first.rate_hz());
  std::vector<char> hide(first.marker_count(), 0);
  for (std::size_t i = 0; i < reference.pairs.size(); i += 3) hide[reference.pairs[i].a] = 1;
  for (std::size_t f = 0; f < first.frame_count(); ++f) {
    std::vector<Vec3f> p;
    std::vector<bool> v;
    for (std::size_t m = 0; m < first.marker_count(); ++m) {
      p.push_back(first.position(f, m));
      v.push_back(!hide[m] && first.valid(f, m));
    }
    hidden.append_frame(p, v);
  }
  EXPECT_NEAR(body_size_mm(hidden, reference.pairs, reference.reference_size_mm) / reference.reference_size_mm, 1.0,
              1e-3);
  // Everything hidden: the calibration fails (NaN), and coordinate_scale says so.
  Recording dark(first.layout(), first.rate_hz());
  for (std::size_t f = 0; f < first.frame_count(); ++f) {
    dark.append_frame(std::vector<Vec3f>(first.marker_count(), Vec3f::Zero()),
                      std::vector<bool>(first.marker_count(), false));
  }
  EXPECT_TRUE(std::isnan(body_size_mm(dark, reference.pairs, reference.reference_size_mm)));
  Tables t;
  t.user_reference_size_mm = static_cast<float>(reference.reference_size_mm);
  EXPECT_TRUE(std::isnan(coordinate_scale(t, std::numeric_limits<double>::quiet_NaN())));
  EXPECT_DOUBLE_EQ(coordinate_scale(t, 2.0 * t.user_reference_size_mm), 0.5);
}

// Pooling several takes works at least as well as one take (measured on the takes
// neither training set contains).
TEST_F(TrainingRealData, PooledTakesWorkAtLeastAsWellAsOne) {
  const Recording actor = load({kKick, "bd", "kickLFront1Reps_001"});
  std::vector<Recording> held_out;
  for (const char* clip : {"kickLFront1Reps_010", "kickLFront1Reps_011", "kickLFront1Reps_012"}) {
    held_out.push_back(load({kKick, "bk", clip}));
  }
  TrainingMotion one{"front_kick", actor, {load({kKick, "bk", "kickLFront1Reps_007"})}};
  TrainingMotion three = one;
  three.users.push_back(load({kKick, "bk", "kickLFront1Reps_008"}));
  three.users.push_back(load({kKick, "bk", "kickLFront1Reps_009"}));
  const double single = median(pooled_errors(train({one}, TrainingParams{}), actor, held_out));
  const double pooled = median(pooled_errors(train({three}, TrainingParams{}), actor, held_out));
  std::printf("  held-out median error: one take %.1f frames, three takes pooled %.1f frames\n", single, pooled);
  EXPECT_LE(pooled, single);
}

// The null control: with a few dozen frames and 90 candidates, stepwise selection finds
// a high in-sample R^2 even from coordinates of a different motion (the user's throw
// paired frame by frame with the actor's kick objective); on a second throw take the
// same regression predicts nothing.
TEST_F(TrainingRealData, NullControlCoordinatesOfAnotherMotionFitInSampleButDoNotPredict) {
  const Recording actor = load({kKick, "bd", "kickLFront1Reps_001"});
  const TrainingResult kick =
      train({TrainingMotion{"front_kick", actor, {load({kKick, "bk", "kickLFront1Reps_007"})}}}, TrainingParams{});
  const PrimitiveTable& p = kick.tables.motions[0].primitives[0];
  const auto rows_of = [&](const Recording& throw_take) {
    std::vector<std::size_t> root(kick.tables.user_root_markers.begin(), kick.tables.user_root_markers.end());
    const std::size_t n = p.actor_end - p.actor_start;
    Eigen::MatrixXd x(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(3 * throw_take.marker_count()));
    for (std::size_t i = 0; i < n; ++i) {
      // Frames of the throw spread evenly over the primitive's length.
      const std::size_t f = i * (throw_take.frame_count() - 1) / (n - 1);
      Eigen::VectorXd row(x.cols());
      root_relative_coordinates(throw_take, f, root, row);
      x.row(static_cast<Eigen::Index>(i)) = row.transpose();
    }
    return x;
  };
  Eigen::VectorXd y(static_cast<Eigen::Index>(p.objective.size()));
  for (std::size_t i = 0; i < p.objective.size(); ++i) y[static_cast<Eigen::Index>(i)] = p.objective[i];
  StepwiseParams lenient;
  lenient.min_single_r2 = 0;  // let stepwise see every coordinate, as a careless fit would
  const StepwiseResult fit = select_stepwise(rows_of(load({kThrow, "bk", "throwBasketball_004"})), y, lenient);
  const double held_out = predictive_r2(fit.fit, rows_of(load({kThrow, "bk", "throwBasketball_005"})), y);
  std::printf("  null control (%zu samples): in-sample R2 %.3f with %zu variables, predictive R2 %.3f\n",
              static_cast<std::size_t>(y.size()), fit.fit.r2, fit.fit.variables.size(), held_out);
  EXPECT_GE(fit.fit.r2, 0.9);
  EXPECT_LT(held_out, 0.5);
  EXPECT_GT(fit.fit.r2 - held_out, 0.4);
}

TEST_F(TrainingRealData, BadTrainingInputGetsClearMessages) {
  const Recording actor = load({kKick, "bd", "kickLFront1Reps_001"});
  const Recording user = load({kKick, "bk", "kickLFront1Reps_007"});
  // Too short to segment.
  try {
    train({TrainingMotion{"k", slice_frames(actor, 0, 5), {user}}}, TrainingParams{});
    FAIL() << "no error";
  } catch (const TrainingError& e) {
    EXPECT_EQ(e.reason(), TrainingRefusal::kBadInput) << e.what();
  }
  // No bell waveform: the actor stands still (the first frame, held).
  Recording still(actor.layout(), actor.rate_hz());
  for (std::size_t f = 0; f < 60; ++f) {
    std::vector<Vec3f> p;
    std::vector<bool> v;
    for (std::size_t m = 0; m < actor.marker_count(); ++m) {
      p.push_back(actor.position(0, m));
      v.push_back(true);
    }
    still.append_frame(p, v);
  }
  try {
    train({TrainingMotion{"k", still, {user}}}, TrainingParams{});
    FAIL() << "no error";
  } catch (const TrainingError& e) {
    EXPECT_EQ(e.reason(), TrainingRefusal::kNoMovingPrimitive) << e.what();
    EXPECT_NE(std::string(e.what()).find("no moving primitive"), std::string::npos) << e.what();
  }
  // A user take that does not resemble the actor: a throw against a kick.
  try {
    train({TrainingMotion{"k", actor, {load({kThrow, "bk", "throwBasketball_004"})}}}, TrainingParams{});
    FAIL() << "no error";
  } catch (const TrainingError& e) {
    EXPECT_EQ(e.reason(), TrainingRefusal::kDifferentMotion) << e.what();
    EXPECT_NE(std::string(e.what()).find("motion 'k', user take"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("energy agreement"), std::string::npos) << e.what();
  }
  // A constant marker (one that moves rigidly with the root) is never selected.
  Recording stiff(user.layout(), user.rate_hz());
  const auto root = resolve_groups(*guess_group_set(user.layout()), user.layout()).markers[2];  // pelvis
  const std::size_t frozen = static_cast<std::size_t>(user.layout().index_of("lfingers"));
  for (std::size_t f = 0; f < user.frame_count(); ++f) {
    std::vector<Vec3f> p;
    std::vector<bool> v;
    Vec3f centre = Vec3f::Zero();
    for (std::size_t m : root) centre += user.position(f, m) / static_cast<float>(root.size());
    for (std::size_t m = 0; m < user.marker_count(); ++m) {
      p.push_back(m == frozen ? Vec3f(centre + Vec3f(100, 200, 300)) : user.position(f, m));
      v.push_back(true);
    }
    stiff.append_frame(p, v);
  }
  const TrainingResult r = train({TrainingMotion{"k", actor, {stiff}}}, TrainingParams{});
  for (const PrimitiveReport& p : r.motions[0].primitives) {
    for (const std::string& v : p.variables) EXPECT_EQ(v.rfind("lfingers", 0), std::string::npos) << v;
  }
}

}  // namespace
}  // namespace kata
