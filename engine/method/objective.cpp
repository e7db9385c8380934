#include "engine/method/objective.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace kata {

std::vector<double> travel_distance(const GroupSeries& series, int group, std::size_t start, std::size_t end) {
  const auto& p = series.position[static_cast<std::size_t>(group)];
  std::vector<double> y;
  y.reserve(end - start);
  for (std::size_t f = start; f < end; ++f) y.push_back((p[f] - p[start]).norm());
  return y;
}

double monotonicity(const std::vector<double>& y) {
  double net = 0, total = 0;
  for (std::size_t i = 1; i < y.size(); ++i) {
    net += y[i] - y[i - 1];
    total += std::abs(y[i] - y[i - 1]);
  }
  return total > 0 ? net / total : 0.0;
}

ObjectiveChoice choose_objective(const GroupSeries& series, const Primitive& primitive, const ObjectiveParams& params) {
  struct Candidate {
    int group;
    std::vector<double> y;
    double m, range;
  };
  std::vector<Candidate> candidates;
  for (std::size_t g = 0; g < series.names.size(); ++g) {
    Candidate c{static_cast<int>(g), travel_distance(series, static_cast<int>(g), primitive.start, primitive.end), 0,
                0};
    c.m = monotonicity(c.y);
    c.range = c.y.empty() ? 0 : *std::max_element(c.y.begin(), c.y.end());
    candidates.push_back(std::move(c));
  }
  // The defining waveform's group first (the natural first candidate), then by range.
  std::stable_sort(candidates.begin(), candidates.end(), [&](const Candidate& a, const Candidate& b) {
    if ((a.group == primitive.group) != (b.group == primitive.group)) return a.group == primitive.group;
    return a.range > b.range;
  });
  const auto take = [&](const Candidate& c, bool meets, std::string how) {
    ObjectiveChoice out;
    out.group = c.group;
    out.values = c.y;
    out.monotonicity = c.m;
    out.range_mm = c.range;
    out.meets_criteria = meets;
    out.how = std::move(how);
    return out;
  };
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    if (c.m >= params.min_monotonicity && c.range >= params.min_range_mm) {
      return take(c, true,
                  i == 0 && c.group == primitive.group
                      ? "defining group"
                      : "next group meeting (A) and (B): " + series.names[static_cast<std::size_t>(c.group)]);
    }
  }
  const auto best = std::max_element(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return std::max(0.0, a.m) * a.range < std::max(0.0, b.m) * b.range;
  });
  return take(*best, false, "fallback: no group meets (A) and (B); largest monotonicity x range");
}

}  // namespace kata
