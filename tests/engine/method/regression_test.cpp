// Regression and variable selection on synthetic data whose true model is known: OLS
// against a hand-solved case, rank deficiency, the paper's screening, stepwise
// selection (collinearity, limits, termination), pooled takes, the subset fits the run
// time falls back on, and the null control that shows what in-sample R^2 hides.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <Eigen/QR>

#include <gtest/gtest.h>

#include "engine/method/regression.hpp"

namespace kata {
namespace {

using Verdict = CandidateScreen::Verdict;

struct Samples {
  Samples(Eigen::Index samples, Eigen::Index candidates) : X(samples, candidates), y(samples) {}
  Eigen::MatrixXd X;
  Eigen::VectorXd y;
};

// Normal draws from a seeded generator, so that every test's data is reproducible.
class Gaussian {
 public:
  explicit Gaussian(std::uint32_t seed) : rng_(seed) {}
  double operator()(double sd = 1) { return sd * normal_(rng_); }
  std::mt19937& engine() { return rng_; }

 private:
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0, 1};
};

// The message of the std::invalid_argument `call` throws ("" when it throws none).
template <typename Call>
std::string invalid_argument_message(Call call) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

bool has_step(const StepwiseResult& r, const std::string& start) {
  return std::any_of(r.steps.begin(), r.steps.end(), [&](const std::string& s) { return s.rfind(start, 0) == 0; });
}

std::string joined(const std::vector<std::string>& steps) {
  std::string out;
  for (const std::string& s : steps) out += s + "\n";
  return out;
}

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// The known model: progress t through the motion drives x5 and x9 (each with its own
// variation of 20 and 80 mm), y = 3 + 2 x5 - 0.5 x9 + noise (2 mm). The other
// candidates are independent of y, with spreads from 0.3 mm to 200 mm.
constexpr double kIntercept = 3, kB5 = 2, kB9 = -0.5, kNoise = 2;

Samples known_model(std::uint32_t seed, int n = 120, int candidates = 60) {
  Gaussian normal(seed);
  std::uniform_real_distribution<double> progress(-0.5, 0.5), log_spread(std::log(0.3), std::log(200.0));
  Samples s(n, candidates);
  Eigen::VectorXd spread(candidates);
  for (int j = 0; j < candidates; ++j) spread(j) = std::exp(log_spread(normal.engine()));
  for (int i = 0; i < n; ++i) {
    const double t = progress(normal.engine());
    for (int j = 0; j < candidates; ++j) s.X(i, j) = normal(spread(j));
    s.X(i, 5) = 100 * t + normal(20);
    s.X(i, 9) = -400 * t + normal(80);
    s.y(i) = kIntercept + kB5 * s.X(i, 5) + kB9 * s.X(i, 9) + normal(kNoise);
  }
  return s;
}

TEST(RegressionFitOls, MatchesTheHandSolvedTwoVariableCase) {
  // x1 = 1..5 and x2 = (1, 3, 2, 5, 4) centre to (-2, -1, 0, 1, 2) and (-2, 0, -1, 2, 1):
  // S11 = S22 = 10, S12 = 8; y = (3, 5, 6, 10, 11) centres to (-4, -2, -1, 3, 4) with
  // S1y = 21, S2y = 19, Syy = 46. [10 8; 8 10] b = [21; 19] gives b = (29/18, 11/18),
  // intercept 7 - 3 (29 + 11) / 18 = 1/3, SSE = 46 - (29 * 21 + 11 * 19) / 18 = 5/9.
  Eigen::MatrixXd X(5, 3);
  X << 1, 100, 1,  //
      3, -7, 2,    //
      2, 40, 3,    //
      5, 0, 4,     //
      4, 12, 5;
  Eigen::VectorXd y(5);
  y << 3, 5, 6, 10, 11;
  const RegressionFit fit = fit_ols(X, y, {2, 0});  // x1 is column 2, x2 column 0
  ASSERT_EQ(fit.variables, (std::vector<int>{2, 0}));
  ASSERT_EQ(fit.coefficients.size(), 2u);
  EXPECT_NEAR(fit.coefficients[0], 29.0 / 18, 1e-12);
  EXPECT_NEAR(fit.coefficients[1], 11.0 / 18, 1e-12);
  EXPECT_NEAR(fit.intercept, 1.0 / 3, 1e-12);
  EXPECT_NEAR(fit.r2, 1 - (5.0 / 9) / 46, 1e-12);
  EXPECT_NEAR(fit.adjusted_r2, 1 - (5.0 / 9) / 46 * 4 / 2, 1e-12);
  EXPECT_NEAR(fit.residual_sd, std::sqrt(5.0 / 18), 1e-12);
  EXPECT_EQ(fit.samples, 5u);
  const Eigen::VectorXd row = Eigen::Vector3d(2, -1000, 10);  // x1 = 10, x2 = 2; column 1 unused
  EXPECT_NEAR(fit.predict(row), 1.0 / 3 + 29.0 / 18 * 10 + 11.0 / 18 * 2, 1e-12);
}

TEST(RegressionFitOls, WithoutVariablesIsTheMean) {
  const Samples s = known_model(3, 30, 10);
  const RegressionFit fit = fit_ols(s.X, s.y, {});
  EXPECT_TRUE(fit.variables.empty());
  EXPECT_NEAR(fit.intercept, s.y.mean(), 1e-9);
  EXPECT_EQ(fit.r2, 0.0);
  EXPECT_NEAR(fit.residual_sd, std::sqrt((s.y.array() - s.y.mean()).square().sum() / 29), 1e-9);
  EXPECT_NEAR(fit.predict(s.X.row(0).transpose()), s.y.mean(), 1e-9);
}

TEST(RegressionFitOls, LargeOffsetsDoNotCostAccuracy) {
  // Coordinates 5 m from the origin with a 10 mm spread: the normal equations would
  // square a condition number near 1e6; the centred QR does not care.
  const Samples s = known_model(4, 50, 10);
  Eigen::MatrixXd shifted = s.X;
  shifted.col(5).array() += 5000;
  const RegressionFit a = fit_ols(s.X, s.y, {5, 9}), b = fit_ols(shifted, s.y, {5, 9});
  EXPECT_NEAR(a.coefficients[0], b.coefficients[0], 1e-9);
  EXPECT_NEAR(a.coefficients[1], b.coefficients[1], 1e-9);
  EXPECT_NEAR(a.intercept - 5000 * a.coefficients[0], b.intercept, 1e-6);
  EXPECT_NEAR(a.r2, b.r2, 1e-12);
}

TEST(RegressionFitOls, ReportsRankDeficiencyInsteadOfSolvingIt) {
  Samples s = known_model(5, 40, 12);
  s.X.col(2) = s.X.col(0) + s.X.col(1);  // exactly dependent
  s.X.col(3) = 2.5 * s.X.col(0).array() - 40;
  s.X.col(4).setConstant(812.5);
  std::string message = invalid_argument_message([&] { fit_ols(s.X, s.y, {0, 1, 2}); });
  EXPECT_NE(message.find("x0, x1, x2 are linearly dependent (rank 2 of 3"), std::string::npos) << message;
  message = invalid_argument_message([&] { fit_ols(s.X, s.y, {3, 0}); });
  EXPECT_NE(message.find("linearly dependent"), std::string::npos) << message;
  message = invalid_argument_message([&] { fit_ols(s.X, s.y, {0, 4}); });
  EXPECT_NE(message.find("x4 is constant"), std::string::npos) << message;
  message = invalid_argument_message([&] { fit_ols(s.X, s.y, {0, 0}); });
  EXPECT_NE(message.find("x0 given twice"), std::string::npos) << message;
  message = invalid_argument_message([&] { fit_ols(s.X, s.y, {0, 12}); });
  EXPECT_NE(message.find("x12 is outside"), std::string::npos) << message;
  // Any two of the three dependent columns are fine.
  EXPECT_NO_THROW(fit_ols(s.X, s.y, {0, 2}));
  EXPECT_NO_THROW(fit_ols(s.X, s.y, {1, 2}));
}

TEST(RegressionFitOls, RejectsBadInput) {
  Samples s = known_model(6, 10, 10);
  EXPECT_THROW(fit_ols(s.X, s.y.head(9), {0}), std::invalid_argument);
  EXPECT_THROW(fit_ols(s.X.topRows(3), s.y.head(3), {0, 1}), std::invalid_argument);  // no residual dof
  EXPECT_NO_THROW(fit_ols(s.X.topRows(4), s.y.head(4), {0, 1}));
  s.X(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(invalid_argument_message([&] { fit_ols(s.X, s.y, {1}); }).find("x1 has a non-finite"), std::string::npos);
  EXPECT_NO_THROW(fit_ols(s.X, s.y, {0}));  // an unused column may hold anything
  s.y(2) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(fit_ols(s.X, s.y, {0}), std::invalid_argument);
}

TEST(RegressionStepwise, RecoversTheKnownModelAmongSixtyCandidates) {
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Samples s = known_model(seed);
    const StepwiseResult r = select_stepwise(s.X, s.y, StepwiseParams{});
    ASSERT_EQ(r.fit.variables, (std::vector<int>{5, 9})) << joined(r.steps);
    EXPECT_GT(r.fit.r2, 0.95);
    // Standard errors here are about 0.009 (x5), 0.0023 (x9) and 0.18 mm (intercept):
    // the bounds are 4 to 5 of them.
    EXPECT_NEAR(r.fit.coefficients[0], kB5, 0.04);
    EXPECT_NEAR(r.fit.coefficients[1], kB9, 0.01);
    EXPECT_NEAR(r.fit.intercept, kIntercept, 0.8);
    EXPECT_NEAR(r.fit.residual_sd, kNoise, 0.4);
    ASSERT_EQ(r.screen.size(), 60u);
    for (int j = 0; j < 60; ++j) {
      EXPECT_EQ(r.screen[static_cast<std::size_t>(j)].verdict == Verdict::kKept, j == 5 || j == 9) << "x" << j;
    }
    EXPECT_TRUE(has_step(r, "enter x5")) << joined(r.steps);
    EXPECT_TRUE(has_step(r, "enter x9")) << joined(r.steps);
    // The stepwise fit is the OLS fit of what it chose.
    const RegressionFit direct = fit_ols(s.X, s.y, {5, 9});
    EXPECT_NEAR(direct.coefficients[0], r.fit.coefficients[0], 1e-10);
    EXPECT_NEAR(direct.r2, r.fit.r2, 1e-12);
  }
}

// x7 = 2 x5 + 0.01 mm of noise: on its own as good as x5, and after x5 it adds only
// that noise.
Samples with_twin(std::uint32_t seed, double y_share_of_twin_noise) {
  Samples s = known_model(seed);
  Gaussian normal(seed + 100);
  for (Eigen::Index i = 0; i < s.X.rows(); ++i) {
    const double noise = normal(0.01);
    s.X(i, 7) = 2 * s.X(i, 5) + noise;
    s.y(i) += y_share_of_twin_noise * noise;
  }
  return s;
}

TEST(RegressionStepwise, NeverEntersACollinearTwinTogetherWithItsOriginal) {
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Samples s = with_twin(seed, 0.0);
    const StepwiseResult r = select_stepwise(s.X, s.y, StepwiseParams{});
    EXPECT_EQ(r.screen[7].verdict, Verdict::kKept);
    EXPECT_FALSE(contains(r.fit.variables, 5) && contains(r.fit.variables, 7)) << joined(r.steps);
    EXPECT_TRUE(contains(r.fit.variables, 5) || contains(r.fit.variables, 7)) << joined(r.steps);
    EXPECT_TRUE(contains(r.fit.variables, 9)) << joined(r.steps);
    EXPECT_GT(r.fit.r2, 0.95);
  }
}

TEST(RegressionStepwise, BlocksATwinWhoseNoiseHappensToFitY) {
  // y shares the twin's 0.01 mm noise (times 100: 1 mm), so after x5 the twin has a large
  // partial F, and entering both would give coefficients of about +-100 that amplify
  // any marker jitter at run time. The guard keeps it out and says so.
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Samples s = with_twin(seed, 100.0);
    const StepwiseResult r = select_stepwise(s.X, s.y, StepwiseParams{});
    EXPECT_FALSE(contains(r.fit.variables, 5) && contains(r.fit.variables, 7)) << joined(r.steps);
    EXPECT_TRUE(has_step(r, "block x7: R^2 on the selected 1.0000 > 0.9000") ||
                has_step(r, "block x5: R^2 on the selected 1.0000 > 0.9000"))
        << joined(r.steps);
    // The control: with the guard at 1 the pair goes in together.
    StepwiseParams unguarded;
    unguarded.max_collinearity_r2 = 1.0;
    const StepwiseResult u = select_stepwise(s.X, s.y, unguarded);
    EXPECT_TRUE(contains(u.fit.variables, 5) && contains(u.fit.variables, 7)) << joined(u.steps);
  }
}

TEST(RegressionStepwise, ScreeningVerdicts) {
  Gaussian normal(11);
  const int n = 80;
  Samples s(n, 7);
  Eigen::MatrixXd& X = s.X;
  Eigen::VectorXd& y = s.y;
  for (int i = 0; i < n; ++i) {
    y(i) = 5.0 * i;                         // 0 .. 395 mm
    X(i, 0) = 300 + 0.4 * y(i) + normal();  // good
    X(i, 1) = normal(50);                   // unrelated: low R^2
    X(i, 2) = -120 + 0.004 * y(i);          // follows y exactly but moves 1.6 mm: low variance
    X(i, 3) = 42.0;                         // constant
    X(i, 4) = normal();                     // gets a NaN
    X(i, 5) = 0.2 * y(i);                   // gets an infinity
    X(i, 6) = normal(0.1);                  // unrelated and still: low R^2 comes first
  }
  X(17, 4) = std::numeric_limits<double>::quiet_NaN();
  X(3, 5) = -std::numeric_limits<double>::infinity();
  const StepwiseResult r = select_stepwise(X, y, StepwiseParams{});
  ASSERT_EQ(r.screen.size(), 7u);
  EXPECT_EQ(r.screen[0].verdict, Verdict::kKept);
  EXPECT_EQ(r.screen[1].verdict, Verdict::kLowR2);
  EXPECT_EQ(r.screen[2].verdict, Verdict::kLowVariance);
  EXPECT_EQ(r.screen[3].verdict, Verdict::kConstant);
  EXPECT_EQ(r.screen[4].verdict, Verdict::kNonFinite);
  EXPECT_EQ(r.screen[5].verdict, Verdict::kNonFinite);
  EXPECT_EQ(r.screen[6].verdict, Verdict::kLowR2);
  EXPECT_NEAR(r.screen[0].single_r2, fit_ols(X, y, {0}).r2, 1e-12);
  EXPECT_LT(r.screen[1].single_r2, 0.6);
  EXPECT_NEAR(r.screen[2].single_r2, 1.0, 1e-9);
  // Variance of 0.004 * 5 i over i = 0..79: 0.02^2 * 80 * 81 / 12 mm^2.
  EXPECT_NEAR(r.screen[2].variance, 0.0004 * 80 * 81 / 12, 1e-9);
  EXPECT_EQ(r.screen[3].single_r2, 0.0);
  EXPECT_EQ(r.screen[3].variance, 0.0);
  EXPECT_TRUE(std::isnan(r.screen[4].single_r2) && std::isnan(r.screen[4].variance));
  EXPECT_EQ(r.fit.variables, (std::vector<int>{0}));
  EXPECT_EQ(r.steps.front(), "screen: 7 candidates, 1 kept, 2 low R^2, 1 low variance, 1 constant, 2 non-finite");
  // The variance rule is the caller's to tune: at 0.1 mm^2 the still marker is kept.
  StepwiseParams loose;
  loose.min_variance = 0.1;
  EXPECT_EQ(select_stepwise(X, y, loose).screen[2].verdict, Verdict::kKept);
  EXPECT_STREQ(verdict_name(Verdict::kLowVariance), "low variance");
}

TEST(RegressionStepwise, RespectsMaxVariables) {
  // Eight independent candidates, each worth half the one before; all screening off.
  Gaussian normal(21);
  Samples s(200, 8);
  for (int i = 0; i < 200; ++i) {
    s.y(i) = normal();
    for (int j = 0; j < 8; ++j) {
      s.X(i, j) = normal(10);
      s.y(i) += std::ldexp(64.0, -j) * s.X(i, j);
    }
  }
  StepwiseParams p;
  p.min_single_r2 = 0;
  for (std::size_t limit = 1; limit <= kMaxRegressionVariables; ++limit) {
    SCOPED_TRACE("max_variables " + std::to_string(limit));
    p.max_variables = limit;
    const StepwiseResult r = select_stepwise(s.X, s.y, p);
    ASSERT_EQ(r.fit.variables.size(), limit) << joined(r.steps);
    for (std::size_t j = 0; j < limit; ++j) {
      EXPECT_TRUE(contains(r.fit.variables, static_cast<int>(j))) << joined(r.steps);
    }
    EXPECT_EQ(r.steps.back(), "stop: max_variables (" + std::to_string(limit) + ") selected");
  }
  p.max_variables = kMaxRegressionVariables + 1;
  EXPECT_THROW(select_stepwise(s.X, s.y, p), std::invalid_argument);
  p.max_variables = 0;
  EXPECT_THROW(select_stepwise(s.X, s.y, p), std::invalid_argument);
}

TEST(RegressionStepwise, RejectsBadInputAndParameters) {
  const Samples s = known_model(31, 30, 10);
  const StepwiseParams p;
  EXPECT_NE(invalid_argument_message([&] { select_stepwise(s.X, s.y.head(29), p); }).find("30 samples but y has 29"),
            std::string::npos);
  EXPECT_NE(invalid_argument_message([&] { select_stepwise(s.X.topRows(6), s.y.head(6), p); }).find("at least 7"),
            std::string::npos);
  EXPECT_NO_THROW(select_stepwise(s.X.topRows(7), s.y.head(7), p));
  const Eigen::VectorXd still = Eigen::VectorXd::Constant(30, 250.0);
  EXPECT_NE(invalid_argument_message([&] { select_stepwise(s.X, still, p); }).find("y is constant"), std::string::npos);
  Eigen::VectorXd y = s.y;
  y(4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(select_stepwise(s.X, y, p), std::invalid_argument);
  StepwiseParams bad;
  bad.f_remove = bad.f_enter;  // equal thresholds would let a variable go in and out forever
  EXPECT_THROW(select_stepwise(s.X, s.y, bad), std::invalid_argument);
  bad = StepwiseParams{};
  bad.min_single_r2 = 1.5;
  EXPECT_THROW(select_stepwise(s.X, s.y, bad), std::invalid_argument);
  bad = StepwiseParams{};
  bad.max_collinearity_r2 = 0;
  EXPECT_THROW(select_stepwise(s.X, s.y, bad), std::invalid_argument);
  const std::vector<int> short_takes(29, 0);
  EXPECT_THROW(select_stepwise(s.X, s.y, p, &short_takes), std::invalid_argument);
  const std::vector<int> singletons = [] {
    std::vector<int> t(30);
    for (int i = 0; i < 30; ++i) t[static_cast<std::size_t>(i)] = i / 2;  // takes of 2 samples never count
    return t;
  }();
  EXPECT_THROW(select_stepwise(s.X, s.y, p, &singletons), std::invalid_argument);
}

TEST(RegressionStepwise, TerminatesWhenEveryCandidateIsTheSameConstant) {
  const Samples s = known_model(41, 50, 30);
  const Eigen::MatrixXd X = Eigen::MatrixXd::Constant(50, 30, 123.0);
  const StepwiseResult r = select_stepwise(X, s.y, StepwiseParams{});
  for (const CandidateScreen& c : r.screen) EXPECT_EQ(c.verdict, Verdict::kConstant);
  EXPECT_TRUE(r.fit.variables.empty());
  EXPECT_EQ(r.steps.back(), "stop: no candidate survives screening");
  EXPECT_NEAR(r.fit.intercept, s.y.mean(), 1e-9);
  EXPECT_NEAR(r.fit.predict(X.row(0).transpose()), s.y.mean(), 1e-9);
  EXPECT_EQ(r.fit.samples, 50u);
}

TEST(RegressionStepwise, TerminatesWhenEveryCandidateIsTheSameColumn) {
  const Samples s = known_model(42, 50, 10);
  const Eigen::MatrixXd X = s.X.col(9).replicate(1, 40);
  const StepwiseResult r = select_stepwise(X, s.y, StepwiseParams{});
  EXPECT_EQ(r.fit.variables, (std::vector<int>{0})) << joined(r.steps);
  EXPECT_EQ(std::count_if(r.steps.begin(), r.steps.end(),
                          [](const std::string& step) { return step.rfind("block", 0) == 0; }),
            39);
  EXPECT_EQ(r.steps.back(), "stop: no admissible candidate left");
}

TEST(RegressionStepwise, TerminatesWhenYIsOrthogonalToEveryCandidate) {
  // y made exactly orthogonal to the span of the centred candidates: every F is 0.
  Samples s = known_model(43, 60, 20);
  const Eigen::MatrixXd centred = s.X.rowwise() - s.X.colwise().mean();
  Eigen::VectorXd y = s.y.array() - s.y.mean();
  y -= centred * centred.colPivHouseholderQr().solve(y);
  y.array() += 700;
  StepwiseParams p;
  p.min_single_r2 = 0;
  const StepwiseResult r = select_stepwise(s.X, y, p);
  for (const CandidateScreen& c : r.screen) EXPECT_LT(c.single_r2, 1e-20);
  EXPECT_TRUE(r.fit.variables.empty()) << joined(r.steps);
  EXPECT_EQ(r.steps.size(), 2u) << joined(r.steps);
  EXPECT_NE(r.steps.back().find("F=0.00 < f_enter"), std::string::npos) << r.steps.back();
  EXPECT_NEAR(r.fit.intercept, 700, 1e-9);
}

TEST(RegressionStepwise, TerminatesOnNoiseWithPermissiveThresholds) {
  // Every candidate independent of y, nothing screened out, thresholds that let almost
  // anything in: the selection stops at max_variables and stays bounded.
  Gaussian normal(44);
  Samples s(30, 120);
  s.y = Eigen::VectorXd::NullaryExpr(30, [&] { return normal(); });
  s.X = Eigen::MatrixXd::NullaryExpr(30, 120, [&] { return normal(); });
  StepwiseParams p;
  p.min_single_r2 = 0;
  p.min_variance = 0;
  p.f_enter = 0.01;
  p.f_remove = 0.005;
  p.max_variables = 6;
  const StepwiseResult r = select_stepwise(s.X, s.y, p);
  EXPECT_EQ(r.fit.variables.size(), 6u) << joined(r.steps);
  EXPECT_LT(r.steps.size(), 120u);
}

// Two takes of one motion whose candidate sits at offsets 400 mm apart (the user stood
// differently): within each take it follows y closely, pooled it does not.
TEST(RegressionStepwise, PerTakeR2KeepsACandidateThatPoolingHides) {
  Gaussian normal(51);
  const int first = 40, second = 60, n = first + second;
  Samples s(n, 3);
  Eigen::MatrixXd& X = s.X;
  Eigen::VectorXd& y = s.y;
  std::vector<int> take(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const bool in_second = i >= first;
    const int frame = in_second ? i - first : i;
    take[static_cast<std::size_t>(i)] = in_second ? 8 : 3;
    y(i) = 500.0 * frame / ((in_second ? second : first) - 1);  // 0 .. 500 mm in each take
    X(i, 0) = 0.5 * y(i) + (in_second ? 400 : 0) + normal(5);
    X(i, 1) = normal(60);
    X(i, 2) = -0.8 * y(i) + 100 + normal(5);  // same in both takes
  }
  const StepwiseResult pooled = select_stepwise(X, y, StepwiseParams{});
  const StepwiseResult per_take = select_stepwise(X, y, StepwiseParams{}, &take);
  EXPECT_LT(pooled.screen[0].single_r2, 0.6);
  EXPECT_EQ(pooled.screen[0].verdict, Verdict::kLowR2);
  EXPECT_GT(per_take.screen[0].single_r2, 0.9);
  EXPECT_EQ(per_take.screen[0].verdict, Verdict::kKept);
  // The per-take value is the sample-weighted mean of the takes' own single regressions.
  const double r2_first = fit_ols(X.topRows(first), y.head(first), {0}).r2;
  const double r2_second = fit_ols(X.bottomRows(second), y.tail(second), {0}).r2;
  EXPECT_GT(std::min(r2_first, r2_second), 0.9);
  EXPECT_NEAR(per_take.screen[0].single_r2, (first * r2_first + second * r2_second) / n, 1e-12);
  // Candidates that pooling does not hurt get the same verdict either way.
  EXPECT_EQ(pooled.screen[1].verdict, Verdict::kLowR2);
  EXPECT_EQ(per_take.screen[1].verdict, Verdict::kLowR2);
  EXPECT_EQ(pooled.screen[2].verdict, Verdict::kKept);
  EXPECT_EQ(per_take.screen[2].verdict, Verdict::kKept);
}

// Cross-take selection: a candidate that explains the residual of one take only (a
// coincidence of that take) passes the in-sample F but does not predict the other
// take, so the leave-one-take-out PRESS keeps it out; the one that holds in both enters.
TEST(RegressionStepwise, CrossTakeSelectionKeepsOutWhatOnlyOneTakeShows) {
  Gaussian normal(71);
  const int per_take = 40, n = 2 * per_take;
  Samples s(n, 3);
  std::vector<int> take(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const bool second = i >= per_take;
    take[static_cast<std::size_t>(i)] = second ? 1 : 0;
    const double base = 500.0 * (second ? i - per_take : i) / (per_take - 1);
    const double residual = normal(30);
    s.y(i) = base + residual;
    s.X(i, 0) = -0.8 * base + 100 + normal(2);               // holds in both takes
    s.X(i, 1) = normal(60);                                  // noise
    s.X(i, 2) = second ? normal(30) : residual + normal(3);  // the first take's coincidence
  }
  StepwiseParams p;
  p.min_single_r2 = 0;  // let every candidate reach the selection
  const StepwiseResult by_f = select_stepwise(s.X, s.y, p, &take);
  p.cross_take_selection = true;
  const StepwiseResult by_press = select_stepwise(s.X, s.y, p, &take);
  EXPECT_EQ(by_f.fit.variables, (std::vector<int>{0, 2}));
  EXPECT_EQ(by_press.fit.variables, (std::vector<int>{0}));
  bool logged = false;
  for (const std::string& step : by_press.steps) logged = logged || step.find("PRESS=") != std::string::npos;
  EXPECT_TRUE(logged);
  // One take only: cross-take selection has nothing to validate on and falls back to F.
  const std::vector<int> one(static_cast<std::size_t>(n), 0);
  StepwiseParams plain = p;
  plain.cross_take_selection = false;
  EXPECT_EQ(select_stepwise(s.X, s.y, p, &one).fit.variables, select_stepwise(s.X, s.y, plain, &one).fit.variables);
}

TEST(RegressionAllSubsets, IndexIsTheBitmaskMinusOne) {
  const Samples s = known_model(61, 80, 12);
  const std::vector<int> variables = {9, 2, 5};
  const std::vector<RegressionFit> fits = fit_all_subsets(s.X, s.y, variables);
  ASSERT_EQ(fits.size(), 7u);
  for (unsigned mask = 1; mask < 8; ++mask) {
    std::vector<int> subset;
    for (unsigned i = 0; i < 3; ++i) {
      if (mask & (1u << i)) subset.push_back(variables[i]);
    }
    const RegressionFit& fit = fits[mask - 1];
    EXPECT_EQ(fit.variables, subset) << "mask " << mask;
    const RegressionFit direct = fit_ols(s.X, s.y, subset);
    for (std::size_t i = 0; i < subset.size(); ++i) EXPECT_NEAR(fit.coefficients[i], direct.coefficients[i], 1e-12);
    EXPECT_NEAR(fit.intercept, direct.intercept, 1e-9);
    EXPECT_NEAR(fit.r2, direct.r2, 1e-12);
  }
  EXPECT_EQ(fits[0b001 - 1].variables, (std::vector<int>{9}));
  EXPECT_EQ(fits[0b101 - 1].variables, (std::vector<int>{9, 5}));
  // With x2 (noise) occluded, x9 and x5 still carry the model.
  EXPECT_GT(fits[0b101 - 1].r2, 0.95);
  EXPECT_LT(fits[0b010 - 1].r2, 0.2);
}

TEST(RegressionAllSubsets, SixVariablesGiveSixtyThreeFits) {
  const Samples s = known_model(62, 80, 12);
  const std::vector<int> variables = {0, 1, 5, 9, 10, 11};
  const std::vector<RegressionFit> fits = fit_all_subsets(s.X, s.y, variables);
  ASSERT_EQ(fits.size(), 63u);
  const RegressionFit all = fit_ols(s.X, s.y, variables);
  ASSERT_EQ(fits.back().variables, variables);
  for (std::size_t i = 0; i < variables.size(); ++i) {
    EXPECT_NEAR(fits.back().coefficients[i], all.coefficients[i], 1e-12);
  }
  EXPECT_NEAR(fits.back().intercept, all.intercept, 1e-9);
  EXPECT_NEAR(fits.back().residual_sd, all.residual_sd, 1e-12);
  for (std::size_t m = 0; m < fits.size(); ++m) {
    EXPECT_EQ(fits[m].variables.size(), static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(m + 1))));
  }
  EXPECT_THROW(fit_all_subsets(s.X, s.y, {0, 1, 2, 3, 4, 5, 6}), std::invalid_argument);
  EXPECT_THROW(fit_all_subsets(s.X, s.y, {}), std::invalid_argument);
  Samples dependent = s;
  dependent.X.col(1) = 3 * s.X.col(0);
  EXPECT_THROW(fit_all_subsets(dependent.X, dependent.y, {0, 1, 5}), std::invalid_argument);
}

TEST(RegressionPredictiveR2, TrueModelHoldsOnHeldOutSamples) {
  const Samples train = known_model(71), test = known_model(72);
  const StepwiseResult r = select_stepwise(train.X, train.y, StepwiseParams{});
  const double held_out = predictive_r2(r.fit, test.X, test.y);
  EXPECT_NEAR(held_out, r.fit.r2, 0.02);
  EXPECT_NEAR(predictive_r2(r.fit, train.X, train.y), r.fit.r2, 1e-12);  // in sample it is R^2
  EXPECT_THROW(predictive_r2(r.fit, test.X, test.y.head(10)), std::invalid_argument);
  EXPECT_THROW(predictive_r2(r.fit, test.X.leftCols(9), test.y), std::invalid_argument);
  EXPECT_THROW(predictive_r2(r.fit, test.X.topRows(1), test.y.head(1)), std::invalid_argument);
}

// A random walk of `n` steps of `step` mm: smooth like a coordinate through a motion,
// and like two such coordinates, two independent walks often correlate by chance.
Eigen::VectorXd random_walk(Gaussian& normal, int n, double step) {
  Eigen::VectorXd w(n);
  double position = 0;
  for (int i = 0; i < n; ++i) w(i) = position += normal(step);
  return w;
}

Samples null_process(Gaussian& normal, int n, int candidates) {
  Samples s(n, candidates);
  s.y = random_walk(normal, n, 10);
  for (int j = 0; j < candidates; ++j) s.X.col(j) = random_walk(normal, n, 5);
  return s;
}

// The null control: y and the candidates come from independent processes, so no model
// exists. Screening and stepwise still find one that fits the training samples; fresh
// samples show it predicts nothing.
TEST(RegressionPredictiveR2, NullControlFitsInSampleButPredictsNothing) {
  int fitted = 0;
  double in_sample = 0, held_out = 0;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    Gaussian normal(seed);
    const Samples train = null_process(normal, 40, 90), test = null_process(normal, 40, 90);
    const StepwiseResult r = select_stepwise(train.X, train.y, StepwiseParams{});
    if (r.fit.variables.empty()) continue;
    ++fitted;
    const double q2 = predictive_r2(r.fit, test.X, test.y);
    EXPECT_GT(r.fit.r2 - q2, 0.5) << "seed " << seed << ": R^2 " << r.fit.r2 << ", predictive " << q2;
    in_sample += r.fit.r2;
    held_out += q2;
  }
  // About 4 seeds in 5 find a "model"; its R^2 averages 0.8 (every variable passed the
  // paper's 0.6 screen and its F test), its predictive R^2 is below 0.
  ASSERT_GE(fitted, 10);
  EXPECT_GT(in_sample / fitted, 0.7);
  EXPECT_LT(held_out / fitted, 0.0);
}

}  // namespace
}  // namespace kata
