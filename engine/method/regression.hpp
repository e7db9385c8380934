#pragma once
// Multiple regression from the user's marker coordinates to the actor's objective
// variable (method section 6): ordinary least squares by a rank-revealing QR, the
// paper's candidate screening, stepwise selection with a collinearity guard, the fits
// of every subset of the chosen variables (so the run time can go on when a marker is
// occluded), and the predictive R^2 on held-out samples.
//
// Units: a candidate is a root-relative marker coordinate in mm, y a travel distance in
// mm; coefficients are mm/mm, the intercept and residual_sd mm, variances mm^2.
// Training is offline and allocates; RegressionFit::predict is the only piece meant for
// the frame path (it neither allocates nor throws).
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace kata {

// The paper reports 3-6 variables per primitive; 6 also bounds fit_all_subsets at 63 fits.
inline constexpr std::size_t kMaxRegressionVariables = 6;

struct RegressionFit {
  std::vector<int> variables;        // columns of the candidate matrix, in the order fitted
  double intercept = 0;              // mm; the mean of y for a fit without variables
  std::vector<double> coefficients;  // one per variable
  double r2 = 0, adjusted_r2 = 0;    // in-sample; 0 for a fit without variables
  double residual_sd = 0;            // mm, sqrt(SSE / (samples - variables - 1))
  std::size_t samples = 0;           // training samples

  // Estimate of y (mm) from one row holding ALL candidates (variables index into it).
  // The row must be longer than every index in `variables` (checked only by Eigen's
  // debug assertions: this runs on the frame path).
  double predict(const Eigen::Ref<const Eigen::VectorXd>& candidate_row) const;
};

// Ordinary least squares of y on the columns `variables` of X, with an intercept.
// Solved by a column-pivoting Householder QR on the centred columns scaled to unit
// length (never the normal equations), so a caller may rely on rank deficiency being
// detected rather than solved: a column whose part independent of the others is below
// 1e-8 of its length counts as dependent. An empty `variables` gives the mean of y.
// Throws std::invalid_argument, naming the variables, for: X and y of different
// lengths, an index out of range or repeated, a non-finite value in y or a used column,
// a constant used column (dependent on the intercept), linearly dependent variables, or
// fewer than variables + 2 samples (the residual needs a degree of freedom).
RegressionFit fit_ols(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const std::vector<int>& variables);

struct StepwiseParams {
  double min_single_r2 = 0.6;     // screening: R^2 of the single regression on y
  double min_variance = 0.5;      // screening: mm^2; candidates at or below are dropped
  double f_enter = 4.0;           // partial F a candidate needs to enter
  double f_remove = 3.9;          // a selected variable whose partial F falls below leaves
  std::size_t max_variables = 4;  // 1 .. kMaxRegressionVariables
  // Enter the best admissible candidates even below f_enter until this many are
  // selected, and never remove below it (0 or 1: plain stepwise).
  std::size_t min_variables = 0;
  double max_collinearity_r2 = 0.9;  // R^2 of a candidate on the selected ones above this: not entered
  // With samples from 2 or more takes (take_of_sample), select by cross-take
  // validation instead of the partial F: see select_stepwise.
  bool cross_take_selection = false;
};

struct CandidateScreen {
  // Single-regression R^2 (per-take weighted mean when takes are given) and the pooled
  // sample variance (n - 1 denominator, mm^2): 0 for a constant column, NaN for a
  // column with a non-finite value.
  double single_r2 = 0;
  double variance = 0;
  // The first rule that drops the candidate, checked in the order non-finite, constant,
  // low R^2, low variance.
  enum class Verdict { kKept, kLowR2, kLowVariance, kConstant, kNonFinite } verdict = Verdict::kKept;
};

// "kept", "low R^2", "low variance", "constant", "non-finite".
const char* verdict_name(CandidateScreen::Verdict verdict);

struct StepwiseResult {
  RegressionFit fit;                    // without variables when nothing survived (see steps)
  std::vector<CandidateScreen> screen;  // one per column of X
  std::vector<std::string> steps;  // human-readable log: "enter x17 F=...", "remove x3 F=...", "block ...", "stop: ..."
};

// Screening then stepwise selection (method section 6), on X (samples x candidates) and y.
// 1. Screening: a candidate with a non-finite value or a constant column is dropped,
//    then one whose single-regression R^2 < min_single_r2, then one whose variance
//    <= min_variance. When take_of_sample is given (one take id per sample: samples
//    pooled from several takes), the R^2 is the sample-weighted mean of the per-take
//    R^2, so that takes recorded at different offsets do not hide a good candidate;
//    takes with fewer than 3 samples or a constant y do not count.
// 2. Stepwise: enter the admissible candidate with the largest partial F when F >=
//    f_enter, then remove, one at a time, any selected variable whose partial F <
//    f_remove; repeat until nothing enters or max_variables are selected. A candidate
//    whose R^2 on the selected variables exceeds max_collinearity_r2 is not admissible
//    (logged once as "block"). Terminates: f_remove < f_enter is required, a selection
//    seen before stops it, and at most 100 entries are made.
//    Cross-take selection (cross_take_selection, and take_of_sample holds 2 or more
//    takes): the criterion is the leave-one-take-out PRESS, the sum over takes of the
//    squared errors of predicting that take's y from a fit (intercept + selection) on
//    the other takes. The admissible candidate giving the lowest PRESS enters when it
//    lowers the PRESS of the selection (or min_variables is not yet reached); then a
//    selected variable leaves, one at a time, while removing it lowers the PRESS (never
//    below min_variables). A variable thus enters only when it predicts a take it was
//    not fitted on, which the in-sample F cannot tell with a few dozen samples and 90
//    candidates. The steps log "PRESS=" instead of "F=".
// The fit uses one intercept for all takes, as the run time does.
// Throws std::invalid_argument for X and y of different lengths, fewer than
// max_variables + 3 samples, a constant or non-finite y, a bad parameter, or a
// take_of_sample of the wrong length or without a take that counts. When no candidate
// survives screening it returns a fit without variables and says why in steps.
StepwiseResult select_stepwise(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const StepwiseParams& p,
                               const std::vector<int>* take_of_sample = nullptr);

// One fit per non-empty subset of `variables` (1 .. kMaxRegressionVariables of them):
// result[mask - 1] uses variables[i] exactly when bit i of mask is set, its variables in
// the order of `variables`. The run time picks the fit of the variables still visible.
// Throws as fit_ols does, and for an empty or too long `variables`.
std::vector<RegressionFit> fit_all_subsets(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                           const std::vector<int>& variables);

// 1 - SSE / SST of the fit on held-out samples, SST about the held-out mean: 1 is
// perfect, 0 is no better than that mean, and it is negative when worse. Throws
// std::invalid_argument for sizes that disagree, a variable beyond X_test's columns,
// fewer than 2 samples, a constant y_test or a non-finite value used.
double predictive_r2(const RegressionFit& fit, const Eigen::MatrixXd& X_test, const Eigen::VectorXd& y_test);

}  // namespace kata
