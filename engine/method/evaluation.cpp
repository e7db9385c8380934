#include "engine/method/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/method/body_size_reference.hpp"
#include "engine/method/training.hpp"

namespace kata {

std::uint32_t nearest_index_frame(const PrimitiveTable& p, double y) {
  const auto value = [&](std::uint32_t frame) { return static_cast<double>(p.objective[frame - p.actor_start]); };
  const auto it = std::lower_bound(p.by_objective.begin(), p.by_objective.end(), y,
                                   [&](std::uint32_t frame, double v) { return value(frame) < v; });
  if (it == p.by_objective.begin()) return *it;
  if (it == p.by_objective.end()) return p.by_objective.back();
  return std::abs(value(*it) - y) < std::abs(value(*(it - 1)) - y) ? *it : *(it - 1);
}

double estimate_objective(const PrimitiveTable& p, const Eigen::VectorXd& coordinates) {
  const SubsetRegression& full = p.subsets.back();
  double y = full.intercept;
  for (std::size_t i = 0; i < p.variables.size(); ++i) {
    const double x = coordinates[static_cast<Eigen::Index>(3 * p.variables[i].marker + p.variables[i].axis)];
    if (!std::isfinite(x)) return std::numeric_limits<double>::quiet_NaN();
    y += full.coefficient[i] * x;
  }
  return y;
}

RetrievalScore score_retrieval(const Tables& tables, std::size_t motion, const Recording& take,
                               const std::vector<double>& truth) {
  if (take.layout().labels != tables.user_markers) {
    throw std::invalid_argument("take " + take.source.path + " does not carry the tables' user markers");
  }
  const MotionTable& m = tables.motions.at(motion);
  std::vector<std::size_t> root(tables.user_root_markers.begin(), tables.user_root_markers.end());
  // Calibrated on the take's own first second, as the run time calibrates a visitor.
  const double scale = coordinate_scale(tables, body_size_mm(take, tables));
  if (!std::isfinite(scale)) {
    throw std::invalid_argument("take " + take.source.path +
                                " gives no body size (fewer than half of the size pairs are seen in half of the "
                                "frames of its first second, the calibration)");
  }
  RetrievalScore score;
  Eigen::VectorXd coordinates(static_cast<Eigen::Index>(3 * take.marker_count()));
  for (std::size_t u = 0; u < take.frame_count() && u < truth.size(); ++u) {
    if (truth[u] < 0) continue;
    const PrimitiveTable* primitive = nullptr;
    for (const PrimitiveTable& p : m.primitives) {
      if (truth[u] >= p.actor_start && truth[u] < p.actor_end) primitive = &p;
    }
    if (primitive == nullptr) continue;
    root_relative_coordinates(take, u, root, coordinates, scale);
    const double y = estimate_objective(*primitive, coordinates);
    if (!std::isfinite(y)) continue;
    score.errors.push_back(std::abs(static_cast<double>(nearest_index_frame(*primitive, y)) - truth[u]));
  }
  score.frames = score.errors.size();
  if (score.frames > 0) {
    std::vector<double> sorted = score.errors;
    std::sort(sorted.begin(), sorted.end());
    score.median_error = sorted[sorted.size() / 2];
    score.p90_error = sorted[std::min(sorted.size() - 1, sorted.size() * 9 / 10)];
  }
  return score;
}

}  // namespace kata
