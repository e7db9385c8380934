#include "engine/method/regression.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include <Eigen/QR>

namespace kata {

namespace {

using Eigen::Index;

// A unit-length column whose part independent of the others is shorter than this is
// dependent on them: rounding in centring and in the QR of a few hundred samples stays
// near 1e-13, while any coordinate that really moves is many orders above it.
constexpr double kRankTolerance = 1e-8;
// Stepwise refuses a candidate nearer than this (in length) to the span of the selected
// ones whatever max_collinearity_r2 says (even at 1), which keeps the final QR two orders
// of magnitude clear of kRankTolerance; its F would be a ratio of rounding errors.
constexpr double kDependentLength = 1e-6;
// A residual sum of squares below this fraction of y's: the selected variables explain
// y exactly and a partial F is no longer a ratio of noise estimates.
constexpr double kExactFitFraction = 1e-12;
// Bound on entries in one selection, on top of the cycle check; real selections with at
// most kMaxRegressionVariables variables take a handful.
constexpr int kMaxEntries = 100;

// Appended rather than "x" + to_string(): GCC 12 at -O3 raises a false -Wrestrict on
// that concatenation.
std::string column_name(Index column) {
  std::string name = "x";
  name += std::to_string(column);
  return name;
}

std::string column_names(const std::vector<int>& columns) {
  std::string out;
  for (int c : columns) out += (out.empty() ? "" : ", ") + column_name(c);
  return out;
}

std::string format_number(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

// Equal to rounding: a mean of identical values need not reproduce them exactly, so the
// deviations of a constant column would be tiny and identical instead of zero.
bool is_constant(const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (x.size() == 0) return true;
  const double lo = x.minCoeff(), hi = x.maxCoeff();
  return hi - lo <= 64 * std::numeric_limits<double>::epsilon() * std::max(std::abs(lo), std::abs(hi));
}

void require_same_length(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const char* who) {
  if (X.rows() != y.size()) {
    throw std::invalid_argument(std::string(who) + ": X has " + std::to_string(X.rows()) + " samples but y has " +
                                std::to_string(y.size()));
  }
}

struct CentredTarget {
  Eigen::VectorXd centred;
  double mean = 0;
  double sst = 0;  // sum of squares about the mean, mm^2
};

CentredTarget centre_target(const Eigen::VectorXd& y, const char* who) {
  if (!y.allFinite()) throw std::invalid_argument(std::string(who) + ": y has a non-finite value");
  CentredTarget t;
  t.mean = y.size() > 0 ? y.mean() : 0.0;
  t.centred = y.array() - t.mean;
  t.sst = t.centred.squaredNorm();
  return t;
}

// The used columns of X, centred and scaled to unit length. Centring is exactly the
// intercept and removes the offsets of coordinates far from zero; unit length makes the
// rank tolerance the same for every column whatever its spread in mm.
struct UnitDesign {
  std::vector<int> variables;  // columns of X
  Eigen::MatrixXd unit;        // samples x variables
  Eigen::VectorXd mean, length;

  UnitDesign(const Eigen::MatrixXd& X, const std::vector<int>& columns, const char* who) : variables(columns) {
    const auto k = static_cast<Index>(columns.size());
    unit.resize(X.rows(), k);
    mean.resize(k);
    length.resize(k);
    std::set<int> seen;
    for (Index i = 0; i < k; ++i) {
      const int c = columns[static_cast<std::size_t>(i)];
      if (c < 0 || c >= X.cols()) {
        throw std::invalid_argument(std::string(who) + ": variable " + column_name(c) + " is outside the " +
                                    std::to_string(X.cols()) + " candidates");
      }
      if (!seen.insert(c).second) {
        throw std::invalid_argument(std::string(who) + ": variable " + column_name(c) + " given twice");
      }
      if (!X.col(c).allFinite()) {
        throw std::invalid_argument(std::string(who) + ": variable " + column_name(c) + " has a non-finite value");
      }
      if (is_constant(X.col(c))) {
        throw std::invalid_argument(std::string(who) + ": variable " + column_name(c) +
                                    " is constant (dependent on the intercept)");
      }
      mean(i) = X.col(c).mean();
      unit.col(i) = X.col(c).array() - mean(i);
      length(i) = unit.col(i).norm();
      unit.col(i) /= length(i);
    }
  }

  Index samples() const { return unit.rows(); }

  // Least squares on the design columns `positions` (their order is the fit's order).
  RegressionFit fit(const std::vector<Index>& positions, const CentredTarget& y, const char* who) const {
    const auto n = samples();
    const auto k = static_cast<Index>(positions.size());
    std::vector<int> used;
    for (Index p : positions) used.push_back(variables[static_cast<std::size_t>(p)]);
    if (n < k + 2) {
      throw std::invalid_argument(std::string(who) + ": " + std::to_string(n) + " samples cannot fit " +
                                  std::to_string(k) + " variables (at least " + std::to_string(k + 2) + " needed)");
    }
    RegressionFit out;
    out.variables = used;
    out.samples = static_cast<std::size_t>(n);
    double sse = y.sst;
    out.intercept = y.mean;
    if (k > 0) {
      const Eigen::MatrixXd a = unit(Eigen::all, positions);
      Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(n, k);
      qr.setThreshold(kRankTolerance);
      qr.compute(a);
      if (qr.rank() < k) {
        std::vector<int> dependent;
        for (Index i = qr.rank(); i < k; ++i) {
          dependent.push_back(used[static_cast<std::size_t>(qr.colsPermutation().indices()(i))]);
        }
        throw std::invalid_argument(std::string(who) + ": variables " + column_names(used) +
                                    " are linearly dependent (rank " + std::to_string(qr.rank()) + " of " +
                                    std::to_string(k) + "; " + column_names(dependent) +
                                    " adds nothing to the others)");
      }
      const Eigen::VectorXd b = qr.solve(y.centred);
      sse = (y.centred - a * b).squaredNorm();
      for (Index i = 0; i < k; ++i) {
        const Index p = positions[static_cast<std::size_t>(i)];
        const double coefficient = b(i) / length(p);
        out.coefficients.push_back(coefficient);
        out.intercept -= coefficient * mean(p);
      }
    }
    const double dof = static_cast<double>(n - k - 1);
    out.r2 = k > 0 ? 1.0 - sse / y.sst : 0.0;
    out.adjusted_r2 = k > 0 ? 1.0 - (1.0 - out.r2) * static_cast<double>(n - 1) / dof : 0.0;
    out.residual_sd = std::sqrt(sse / dof);
    return out;
  }
};

std::vector<Index> all_positions(std::size_t k) {
  std::vector<Index> out(k);
  for (std::size_t i = 0; i < k; ++i) out[i] = static_cast<Index>(i);
  return out;
}

// Residual sum of squares of y on the design columns `positions` (y's own when empty).
// Only called on columns the collinearity guard admitted, hence of full rank.
double residual_ss(const UnitDesign& design, const std::vector<Index>& positions, const CentredTarget& y) {
  if (positions.empty()) return y.sst;
  const Eigen::MatrixXd a = design.unit(Eigen::all, positions);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  return (y.centred - a * qr.solve(y.centred)).squaredNorm();
}

// The samples each single-regression R^2 is computed over: every sample, or one group
// per take that counts (3 or more samples and y not constant within it).
std::vector<std::vector<Index>> r2_groups(const Eigen::VectorXd& y, const std::vector<int>* take_of_sample) {
  const Index n = y.size();
  if (take_of_sample == nullptr) return {all_positions(static_cast<std::size_t>(n))};
  if (static_cast<Index>(take_of_sample->size()) != n) {
    throw std::invalid_argument("select_stepwise: take_of_sample has " + std::to_string(take_of_sample->size()) +
                                " entries for " + std::to_string(n) + " samples");
  }
  std::map<int, std::vector<Index>> by_take;
  for (Index i = 0; i < n; ++i) by_take[(*take_of_sample)[static_cast<std::size_t>(i)]].push_back(i);
  std::vector<std::vector<Index>> out;
  for (auto& [take, rows] : by_take) {
    if (rows.size() >= 3 && !is_constant(y(rows))) out.push_back(std::move(rows));
  }
  if (out.empty()) {
    throw std::invalid_argument("select_stepwise: no take in take_of_sample has 3 or more samples with a varying y");
  }
  return out;
}

// R^2 of the single regression of y on x over `rows` (0 when x is constant there).
double single_r2(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::VectorXd& y, const std::vector<Index>& rows) {
  const Eigen::VectorXd xs = x(rows), ys = y(rows);
  if (is_constant(xs)) return 0.0;
  const Eigen::ArrayXd dx = xs.array() - xs.mean(), dy = ys.array() - ys.mean();
  const double sxy = (dx * dy).sum();
  return std::clamp(sxy * sxy / ((dx * dx).sum() * (dy * dy).sum()), 0.0, 1.0);
}

CandidateScreen screen_candidate(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::VectorXd& y,
                                 const std::vector<std::vector<Index>>& groups, const StepwiseParams& p) {
  using Verdict = CandidateScreen::Verdict;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!x.allFinite()) return {nan, nan, Verdict::kNonFinite};
  if (is_constant(x)) return {0.0, 0.0, Verdict::kConstant};
  CandidateScreen s;
  s.variance = (x.array() - x.mean()).square().sum() / static_cast<double>(x.size() - 1);
  double weighted = 0, weight = 0;
  for (const auto& rows : groups) {
    weighted += static_cast<double>(rows.size()) * single_r2(x, y, rows);
    weight += static_cast<double>(rows.size());
  }
  s.single_r2 = weighted / weight;
  s.verdict = s.single_r2 < p.min_single_r2  ? Verdict::kLowR2
              : s.variance <= p.min_variance ? Verdict::kLowVariance
                                             : Verdict::kKept;
  return s;
}

void validate(const StepwiseParams& p) {
  const auto in_unit = [](double v) { return v >= 0 && v <= 1; };
  if (!in_unit(p.min_single_r2)) throw std::invalid_argument("stepwise: min_single_r2 must be in [0, 1]");
  if (!(p.min_variance >= 0) || !std::isfinite(p.min_variance)) {
    throw std::invalid_argument("stepwise: min_variance must be a finite value >= 0 (mm^2)");
  }
  if (!(p.f_remove >= 0) || !std::isfinite(p.f_enter) || !(p.f_remove < p.f_enter)) {
    throw std::invalid_argument("stepwise: need 0 <= f_remove < f_enter (finite), or selection could cycle");
  }
  if (p.min_variables > p.max_variables) {
    throw std::invalid_argument("stepwise: min_variables must not exceed max_variables");
  }
  if (p.max_variables < 1 || p.max_variables > kMaxRegressionVariables) {
    throw std::invalid_argument("stepwise: max_variables must be 1 to " + std::to_string(kMaxRegressionVariables));
  }
  if (!(p.max_collinearity_r2 > 0) || !(p.max_collinearity_r2 <= 1)) {
    throw std::invalid_argument("stepwise: max_collinearity_r2 must be in (0, 1]");
  }
}

std::string screen_summary(const std::vector<CandidateScreen>& screen, std::size_t kept) {
  using Verdict = CandidateScreen::Verdict;
  std::string out = "screen: " + std::to_string(screen.size()) + " candidates, " + std::to_string(kept) + " kept";
  for (Verdict v : {Verdict::kLowR2, Verdict::kLowVariance, Verdict::kConstant, Verdict::kNonFinite}) {
    const auto count =
        std::count_if(screen.begin(), screen.end(), [v](const CandidateScreen& s) { return s.verdict == v; });
    if (count > 0) out += ", " + std::to_string(count) + " " + verdict_name(v);
  }
  return out;
}

// What entering each candidate would do, given the selected columns: y's residual and
// every candidate's part independent of the selection, from an orthonormal basis of it.
struct EntryScores {
  double sse = 0;                // of the current selection
  Eigen::VectorXd collinear_r2;  // of each candidate on the selection
  Eigen::VectorXd independent2;  // squared length of each candidate's independent part (1 - collinear_r2)
  Eigen::VectorXd reduction;     // drop of SSE if it entered
  Eigen::Array<bool, Eigen::Dynamic, 1> dependent;  // within kDependentLength of the selection's span
};

EntryScores entry_scores(const UnitDesign& design, const std::vector<Index>& selected, const CentredTarget& y) {
  EntryScores out;
  Eigen::VectorXd residual = y.centred;
  Eigen::MatrixXd independent = design.unit;
  if (!selected.empty()) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(design.unit(Eigen::all, selected));
    const Eigen::MatrixXd basis =
        qr.householderQ() * Eigen::MatrixXd::Identity(design.samples(), static_cast<Index>(selected.size()));
    residual -= basis * (basis.transpose() * residual);
    independent -= basis * (basis.transpose() * independent);
  }
  out.sse = residual.squaredNorm();
  out.independent2 = independent.colwise().squaredNorm().transpose();
  out.collinear_r2 = (1.0 - out.independent2.array()).max(0.0);
  out.dependent = out.independent2.array() <= kDependentLength * kDependentLength;
  // The SSE drop is (e.r)^2 / (e.e) for the independent part e; a dependent candidate's
  // is a ratio of rounding errors, so it gets none.
  const Eigen::ArrayXd along = independent.transpose() * residual;
  out.reduction = out.dependent.select(0.0, along.square() / out.independent2.array());
  return out;
}

// Partial F of one variable: the SSE it removes over the residual variance of the model
// holding it, with `dof` residual degrees of freedom.
double partial_f(double sse_without, double sse_with, double dof, double sst) {
  const double exact = kExactFitFraction * sst;
  if (sse_with <= exact) return sse_without - sse_with > exact ? std::numeric_limits<double>::infinity() : 0.0;
  return std::max(sse_without - sse_with, 0.0) / (sse_with / dof);
}

// The leave-one-take-out folds: the rows of each take. Empty when fewer than 2 takes.
std::vector<std::vector<Index>> take_folds(const std::vector<int>* take_of_sample) {
  if (take_of_sample == nullptr) return {};
  std::map<int, std::vector<Index>> by_take;
  for (std::size_t i = 0; i < take_of_sample->size(); ++i)
    by_take[(*take_of_sample)[i]].push_back(static_cast<Index>(i));
  std::vector<std::vector<Index>> out;
  for (auto& [take, rows] : by_take) out.push_back(std::move(rows));
  if (out.size() < 2) out.clear();
  return out;
}

// Leave-one-take-out PRESS of y on the design columns `positions` (mm^2): each take
// predicted by an intercept + those columns fitted on the other takes. A fold whose
// other takes have too few samples to fit counts its take's squared deviations from
// their mean (the fit without variables).
double cross_take_press(const UnitDesign& design, const std::vector<Index>& positions, const Eigen::VectorXd& y,
                        const std::vector<std::vector<Index>>& folds) {
  const Index n = design.samples();
  const auto k = static_cast<Index>(positions.size());
  std::vector<char> in_fold(static_cast<std::size_t>(n));
  double press = 0;
  for (const auto& test : folds) {
    std::fill(in_fold.begin(), in_fold.end(), 0);
    for (Index i : test) in_fold[static_cast<std::size_t>(i)] = 1;
    std::vector<Index> train;
    for (Index i = 0; i < n; ++i) {
      if (!in_fold[static_cast<std::size_t>(i)]) train.push_back(i);
    }
    const auto m = static_cast<Index>(train.size());
    if (m == 0) continue;
    const bool fits = m >= k + 2;
    Eigen::MatrixXd a(m, fits ? k + 1 : 1);
    a.col(0).setOnes();
    if (fits) {
      for (Index j = 0; j < k; ++j) a.col(j + 1) = design.unit(train, positions[static_cast<std::size_t>(j)]);
    }
    const Eigen::VectorXd b = a.colPivHouseholderQr().solve(Eigen::VectorXd(y(train)));
    for (Index i : test) {
      double estimate = b(0);
      for (Index j = 0; fits && j < k; ++j)
        estimate += b(j + 1) * design.unit(i, positions[static_cast<std::size_t>(j)]);
      press += (y(i) - estimate) * (y(i) - estimate);
    }
  }
  return press;
}

}  // namespace

double RegressionFit::predict(const Eigen::Ref<const Eigen::VectorXd>& candidate_row) const {
  double estimate = intercept;
  for (std::size_t i = 0; i < variables.size(); ++i) estimate += coefficients[i] * candidate_row(variables[i]);
  return estimate;
}

const char* verdict_name(CandidateScreen::Verdict verdict) {
  switch (verdict) {
    case CandidateScreen::Verdict::kKept: return "kept";
    case CandidateScreen::Verdict::kLowR2: return "low R^2";
    case CandidateScreen::Verdict::kLowVariance: return "low variance";
    case CandidateScreen::Verdict::kConstant: return "constant";
    case CandidateScreen::Verdict::kNonFinite: return "non-finite";
  }
  return "?";
}

RegressionFit fit_ols(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const std::vector<int>& variables) {
  require_same_length(X, y, "fit_ols");
  const UnitDesign design(X, variables, "fit_ols");
  return design.fit(all_positions(variables.size()), centre_target(y, "fit_ols"), "fit_ols");
}

std::vector<RegressionFit> fit_all_subsets(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                           const std::vector<int>& variables) {
  if (variables.empty() || variables.size() > kMaxRegressionVariables) {
    throw std::invalid_argument("fit_all_subsets: needs 1 to " + std::to_string(kMaxRegressionVariables) +
                                " variables, got " + std::to_string(variables.size()));
  }
  require_same_length(X, y, "fit_all_subsets");
  const UnitDesign design(X, variables, "fit_all_subsets");
  const CentredTarget target = centre_target(y, "fit_all_subsets");
  std::vector<RegressionFit> out;
  const unsigned subsets = 1u << variables.size();
  out.reserve(subsets - 1);
  for (unsigned mask = 1; mask < subsets; ++mask) {
    std::vector<Index> positions;
    for (std::size_t i = 0; i < variables.size(); ++i) {
      if (mask & (1u << i)) positions.push_back(static_cast<Index>(i));
    }
    out.push_back(design.fit(positions, target, "fit_all_subsets"));
  }
  return out;
}

double predictive_r2(const RegressionFit& fit, const Eigen::MatrixXd& X_test, const Eigen::VectorXd& y_test) {
  require_same_length(X_test, y_test, "predictive_r2");
  if (y_test.size() < 2) throw std::invalid_argument("predictive_r2: needs at least 2 held-out samples");
  if (fit.coefficients.size() != fit.variables.size()) {
    throw std::invalid_argument("predictive_r2: fit has a coefficient per variable missing");
  }
  for (int v : fit.variables) {
    if (v < 0 || v >= X_test.cols()) {
      throw std::invalid_argument("predictive_r2: variable " + column_name(v) + " is outside X_test");
    }
    if (!X_test.col(v).allFinite()) {
      throw std::invalid_argument("predictive_r2: variable " + column_name(v) + " has a non-finite value");
    }
  }
  const CentredTarget target = centre_target(y_test, "predictive_r2");
  if (is_constant(y_test)) throw std::invalid_argument("predictive_r2: y_test is constant");
  Eigen::VectorXd estimate = Eigen::VectorXd::Constant(y_test.size(), fit.intercept);
  for (std::size_t i = 0; i < fit.variables.size(); ++i) estimate += fit.coefficients[i] * X_test.col(fit.variables[i]);
  return 1.0 - (y_test - estimate).squaredNorm() / target.sst;
}

StepwiseResult select_stepwise(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const StepwiseParams& p,
                               const std::vector<int>* take_of_sample) {
  validate(p);
  require_same_length(X, y, "select_stepwise");
  const Index n = y.size();
  const auto needed = static_cast<Index>(p.max_variables + 3);
  if (n < needed) {
    throw std::invalid_argument("select_stepwise: " + std::to_string(n) + " samples, at least " +
                                std::to_string(needed) + " needed for up to " + std::to_string(p.max_variables) +
                                " variables");
  }
  const CentredTarget target = centre_target(y, "select_stepwise");
  if (is_constant(y)) throw std::invalid_argument("select_stepwise: y is constant, there is nothing to predict");

  StepwiseResult result;
  const auto groups = r2_groups(y, take_of_sample);
  std::vector<int> kept;
  for (Index c = 0; c < X.cols(); ++c) {
    result.screen.push_back(screen_candidate(X.col(c), y, groups, p));
    if (result.screen.back().verdict == CandidateScreen::Verdict::kKept) kept.push_back(static_cast<int>(c));
  }
  result.steps.push_back(screen_summary(result.screen, kept.size()));
  const UnitDesign design(X, kept, "select_stepwise");
  if (kept.empty()) {
    result.steps.push_back("stop: no candidate survives screening");
    result.fit = design.fit({}, target, "select_stepwise");
    return result;
  }

  const auto k = static_cast<Index>(kept.size());
  const auto name = [&](Index position) { return column_name(kept[static_cast<std::size_t>(position)]); };
  std::vector<Index> selected;
  std::vector<bool> is_selected(kept.size(), false), block_logged(kept.size(), false);
  std::set<std::vector<Index>> seen;
  const std::vector<std::vector<Index>> folds =
      p.cross_take_selection ? take_folds(take_of_sample) : std::vector<std::vector<Index>>{};
  // True (and said) when the current selection was reached before: the steps would cycle.
  const auto reached_before = [&]() {
    std::vector<Index> canonical = selected;
    std::sort(canonical.begin(), canonical.end());
    if (seen.insert(canonical).second) return false;
    result.steps.push_back("stop: this selection was reached before (the steps would cycle)");
    return true;
  };
  // The stops both selection rules share (enough variables, enough entries, an exact
  // fit); otherwise the entry scores of the current selection.
  const auto scores_unless_stopped = [&](int entries) -> std::optional<EntryScores> {
    if (selected.size() >= p.max_variables) {
      result.steps.push_back("stop: max_variables (" + std::to_string(p.max_variables) + ") selected");
      return std::nullopt;
    }
    if (entries >= kMaxEntries) {
      result.steps.push_back("stop: " + std::to_string(kMaxEntries) + " entries made");
      return std::nullopt;
    }
    EntryScores scores = entry_scores(design, selected, target);
    if (scores.sse <= kExactFitFraction * target.sst) {
      result.steps.push_back("stop: the selected variables explain y exactly");
      return std::nullopt;
    }
    return scores;
  };
  // The one stepwise skeleton; the rule (partial F, or the cross-take PRESS) scores the
  // candidates and decides each entry and removal.
  struct StepRule {
    double no_entry;                                                 // a score no candidate beats
    std::function<double(Index, const EntryScores&)> entry_score;    // higher enters first
    std::function<void(Index, const EntryScores&)> blocked;          // kept out by the guards
    std::function<bool(double)> earns_entry;                         // the best score enters on merit
    std::function<std::string(double)> entered;                      // of the entry score: "F=12.34", "PRESS=56.7"
    std::function<std::string(double)> removed;                      // of the removal score
    std::function<std::string(double)> refusal;                      // why the best stays out
    std::string forced;                                              // how min_variables makes it enter
    std::function<void()> begin_removal;                             // before the selection's removal scores
    std::function<double(const std::vector<Index>&)> removal_score;  // of the selection without one; lower leaves first
    std::function<bool(double)> leaves;                              // the lowest removal score leaves
  };
  const auto run_steps = [&](const StepRule& rule) {
    for (int entries = 0;; ++entries) {
      const std::optional<EntryScores> entry = scores_unless_stopped(entries);
      if (!entry) break;
      const EntryScores& scores = *entry;
      Index best = -1;
      double best_score = rule.no_entry;
      for (Index j = 0; j < k; ++j) {
        if (is_selected[static_cast<std::size_t>(j)]) continue;
        if (scores.dependent(j) || scores.collinear_r2(j) > p.max_collinearity_r2) {
          rule.blocked(j, scores);
          continue;
        }
        const double score = rule.entry_score(j, scores);
        if (score > best_score) {
          best = j;
          best_score = score;
        }
      }
      if (best < 0) {
        result.steps.push_back("stop: no admissible candidate left");
        break;
      }
      const bool earned = rule.earns_entry(best_score);
      const bool forced = !earned && selected.size() < p.min_variables;
      if (!earned && !forced) {
        result.steps.push_back("stop: best candidate " + name(best) + rule.refusal(best_score));
        break;
      }
      if (forced) result.steps.push_back("min_variables: " + name(best) + rule.forced);
      selected.push_back(best);
      is_selected[static_cast<std::size_t>(best)] = true;
      result.steps.push_back("enter " + name(best) + " " + rule.entered(best_score) + " (R^2 " +
                             format_number(1.0 - residual_ss(design, selected, target) / target.sst, 4) + ")");
      // Backward: the weakest selected variable leaves while the rule says so (never
      // below min_variables).
      while (selected.size() > p.min_variables) {
        rule.begin_removal();
        std::size_t weakest = 0;
        double lowest = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < selected.size(); ++i) {
          std::vector<Index> without = selected;
          without.erase(without.begin() + static_cast<std::ptrdiff_t>(i));
          const double v = rule.removal_score(without);
          if (v < lowest) {
            weakest = i;
            lowest = v;
          }
        }
        if (!rule.leaves(lowest)) break;
        result.steps.push_back("remove " + name(selected[weakest]) + " " + rule.removed(lowest));
        is_selected[static_cast<std::size_t>(selected[weakest])] = false;
        selected.erase(selected.begin() + static_cast<std::ptrdiff_t>(weakest));
      }
      if (reached_before()) break;
    }
  };

  if (!folds.empty()) {
    // Cross-take PRESS: lower is better, so the scores are its negation on entry.
    const auto press = [&](const std::vector<Index>& positions) {
      return cross_take_press(design, positions, y, folds);
    };
    result.steps.push_back("cross-take selection over " + std::to_string(folds.size()) + " takes");
    double current = 0, with_all = 0;
    run_steps(StepRule{-std::numeric_limits<double>::infinity(),
                       [&](Index j, const EntryScores&) {
                         std::vector<Index> with = selected;
                         with.push_back(j);
                         return -press(with);
                       },
                       [](Index, const EntryScores&) {},
                       [&](double best) {
                         current = press(selected);
                         return -best < current;
                       },
                       [](double score) { return "PRESS=" + format_number(-score, 1); },
                       [](double press_without) { return "PRESS=" + format_number(press_without, 1); },
                       [&](double best) {
                         return " gives PRESS=" + format_number(-best, 1) + ", not below " + format_number(current, 1);
                       },
                       " enters without lowering PRESS", [&]() { with_all = press(selected); }, press,
                       [&](double lowest) { return lowest < with_all; }});
  } else {
    // Partial F against f_enter / f_remove.
    double selected_sse = 0, selected_dof = 0;
    run_steps(StepRule{
        -1.0,
        [&](Index j, const EntryScores& scores) {
          // The model after entry has selected + 1 variables and an intercept.
          const double entry_dof = static_cast<double>(n - static_cast<Index>(selected.size()) - 2);
          return partial_f(scores.sse, scores.sse - scores.reduction(j), entry_dof, target.sst);
        },
        [&](Index j, const EntryScores& scores) {
          // Logged once, and only when the guard is what keeps it out (a dependent
          // candidate's F means nothing, so it is always the guard).
          const double entry_dof = static_cast<double>(n - static_cast<Index>(selected.size()) - 2);
          const double f = partial_f(scores.sse, scores.sse - scores.reduction(j), entry_dof, target.sst);
          const bool dependent = scores.dependent(j);
          if (block_logged[static_cast<std::size_t>(j)] || !(dependent || f >= p.f_enter)) return;
          result.steps.push_back("block " + name(j) +
                                 (dependent ? std::string(": a linear combination of the selected")
                                            : ": R^2 on the selected " + format_number(scores.collinear_r2(j), 4) +
                                                  " > " + format_number(p.max_collinearity_r2, 4) +
                                                  " (F=" + format_number(f, 2) + ")"));
          block_logged[static_cast<std::size_t>(j)] = true;
        },
        [&](double best) { return !(best < p.f_enter); }, [](double f) { return "F=" + format_number(f, 2); },
        [](double f) { return "F=" + format_number(f, 2); },
        [&](double best) { return " has F=" + format_number(best, 2) + " < f_enter " + format_number(p.f_enter, 2); },
        " enters below f_enter",
        [&] {
          selected_sse = residual_ss(design, selected, target);
          selected_dof = static_cast<double>(n - static_cast<Index>(selected.size()) - 1);
        },
        [&](const std::vector<Index>& without) {
          return partial_f(residual_ss(design, without, target), selected_sse, selected_dof, target.sst);
        },
        [&](double lowest) { return lowest < p.f_remove; }});
  }
  std::sort(selected.begin(), selected.end());  // kept is ascending, so the fit's variables are too
  result.fit = design.fit(selected, target, "select_stepwise");
  return result;
}

}  // namespace kata
