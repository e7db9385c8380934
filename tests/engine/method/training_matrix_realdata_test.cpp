// The training matrix on the shared recordings (kata train --matrix runs the same
// code): a genuine take trains, with default settings, whoever performs it; a take of
// another motion is refused, naming its evidence. docs/method.md, "Training on anyone",
// gives the figures before and after.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/method/training_matrix.hpp"
#include "tests/support/mocap_data.hpp"

namespace kata {
namespace {

class TrainingMatrixRealData : public test::RealData {};

void print(const TrainingMatrix& m, MatrixPairKind kind) {
  const MatrixSummary s = m.summary(kind);
  std::vector<double> r2 = s.predictive_r2;
  std::sort(r2.begin(), r2.end());
  std::printf("  %-12s %4zu pairs, %4zu trained", matrix_pair_kind_name(kind), s.pairs, s.trained);
  if (!r2.empty())
    std::printf(", predictive R2 median %.3f (p10 %.3f, p90 %.3f)", r2[r2.size() / 2], r2[r2.size() / 10],
                r2[9 * r2.size() / 10]);
  for (const auto& [reason, count] : s.refusals) std::printf("; %s %zu", reason.c_str(), count);
  std::printf("\n");
  for (const MatrixPair& p : m.pairs) {
    if (p.kind == kind && p.trained == (kind == MatrixPairKind::kOtherMotion)) {
      std::printf("    %s: actor %s, user %s: %s\n", p.trained ? "trained" : "refused", m.takes[p.actor].path.c_str(),
                  m.takes[p.user].path.c_str(), p.message.c_str());
    }
  }
}

TEST_F(TrainingMatrixRealData, Hdm05KicksAndThrowsTrainOnAnyoneAndTheOtherMotionIsRefused) {
  std::vector<MatrixTake> takes = matrix_takes(path("asfamc/hdm05_kickLFront"), 30.0);
  for (MatrixTake& t : matrix_takes(path("asfamc/hdm05_throwBasketball"), 30.0)) takes.push_back(std::move(t));
  ASSERT_EQ(takes.size(), 27u);
  const TrainingMatrix m = run_training_matrix(std::move(takes), TrainingParams{});
  print(m, MatrixPairKind::kSelf);
  print(m, MatrixPairKind::kSameMotion);
  print(m, MatrixPairKind::kOtherMotion);
  const MatrixSummary self = m.summary(MatrixPairKind::kSelf), same = m.summary(MatrixPairKind::kSameMotion),
                      other = m.summary(MatrixPairKind::kOtherMotion);
  ASSERT_EQ(self.pairs, 27u);
  ASSERT_EQ(same.pairs, 216u + 54u);
  ASSERT_EQ(other.pairs, 2u * 18u * 9u);
  EXPECT_EQ(self.trained, self.pairs);
  // Before: 165 of 216 kicks and 27 of 54 throws. Measured now: every one.
  EXPECT_GE(static_cast<double>(same.trained), 0.98 * static_cast<double>(same.pairs));
  EXPECT_GE(static_cast<double>(other.pairs - other.trained), 0.98 * static_cast<double>(other.pairs));
  for (const MatrixPair& p : m.pairs) {
    if (p.kind != MatrixPairKind::kOtherMotion || p.trained) continue;
    EXPECT_EQ(p.refusal, TrainingRefusal::kDifferentMotion) << p.message;
    // The evidence, named: which parts each moves, and where the paths disagree most.
    EXPECT_NE(p.message.find("energy agreement"), std::string::npos) << p.message;
    EXPECT_NE(p.message.find("the user moves"), std::string::npos) << p.message;
    EXPECT_NE(p.message.find("worst at user frames"), std::string::npos) << p.message;
  }
  // Table 1 on the pairs' own frames (one take, as the paper's protocol): the share of
  // trained pairs across people whose every primitive reaches R^2 0.95, and the lowest.
  // Reported, not a goal of the matrix: a loose imitation (bk's knee-high kick against
  // bd's) trains, and its fit says how loose it was.
  double lowest = 1;
  std::size_t all_fit = 0;
  for (const MatrixPair& p : m.pairs) {
    if (!p.trained || p.kind != MatrixPairKind::kSameMotion) continue;
    lowest = std::min(lowest, p.min_r2);
    all_fit += p.min_r2 >= 0.95;
  }
  std::printf("  pairs across people with every primitive at R2 >= 0.95: %zu of %zu; lowest primitive R2 %.3f\n",
              all_fit, same.trained, lowest);
  EXPECT_GE(all_fit, same.trained * 3 / 4);
  EXPECT_GT(lowest, 0.5);
}

TEST_F(TrainingMatrixRealData, EveryCmuAndBandaiClipTrainsAgainstItself) {
  std::vector<MatrixTake> takes;
  const auto add = [&](const std::string& folder, double first_s, const std::vector<std::string>& names) {
    for (MatrixTake& t : matrix_takes(path(folder), 30.0, first_s)) {
      const bool wanted = names.empty() || std::any_of(names.begin(), names.end(), [&](const std::string& n) {
                            return t.path.find(n) != std::string::npos;
                          });
      if (wanted) takes.push_back(std::move(t));
    }
  };
  const std::vector<std::string> karate = {"135_04", "135_09", "135_11"};
  add("asfamc/cmu135", 0, karate);
  add("asfamc/cmu135", 4, karate);
  add("asfamc/cmu135", 5, karate);
  add("asfamc/cmu135", 6, karate);
  add("asfamc/cmu124", 0, {});
  add("bvh/bandai_namco", 0, {});
  ASSERT_EQ(takes.size(), 4u * 3u + 1u + 2u);
  const TrainingMatrix m = run_training_matrix(std::move(takes), TrainingParams{}, false);
  print(m, MatrixPairKind::kSelf);
  const MatrixSummary self = m.summary(MatrixPairKind::kSelf);
  EXPECT_EQ(self.pairs, 15u);
  EXPECT_EQ(self.trained, self.pairs);
}

}  // namespace
}  // namespace kata
