#include "engine/runtime/retriever.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace kata {

namespace {

// The most candidates a rule may weigh: n is a handful (the paper's 5); a fixed bound
// keeps every per-step buffer on the stack.
constexpr int kMaxCandidates = 32;

double objective_of(const PrimitiveTable& p, std::uint32_t frame) {
  return static_cast<double>(p.objective[frame - p.actor_start]);
}

// Position in by_objective of the first frame whose objective is not below y.
std::size_t lower_position(const PrimitiveTable& p, double y) {
  const auto it = std::lower_bound(p.by_objective.begin(), p.by_objective.end(), y,
                                   [&](std::uint32_t frame, double v) { return objective_of(p, frame) < v; });
  return static_cast<std::size_t>(it - p.by_objective.begin());
}

// The frame whose objective is nearest y: the same rule as the offline
// nearest_index_frame (engine/method/evaluation.cpp), ties to the lower objective.
std::uint32_t nearest_frame(const PrimitiveTable& p, double y) {
  const std::size_t at = lower_position(p, y);
  if (at == 0) return p.by_objective.front();
  if (at == p.by_objective.size()) return p.by_objective.back();
  const std::uint32_t above = p.by_objective[at], below = p.by_objective[at - 1];
  return std::abs(objective_of(p, above) - y) < std::abs(objective_of(p, below) - y) ? above : below;
}

// The n frames nearest y by objective: a run of by_objective around y's place, grown
// one side at a time towards the nearer objective. Returns how many were written.
int nearest_candidates(const PrimitiveTable& p, double y, int n, std::array<std::uint32_t, kMaxCandidates>& out) {
  const std::size_t size = p.by_objective.size();
  std::size_t above = lower_position(p, y);  // next candidate upwards: [above]
  std::size_t below = above;                 // next candidate downwards: [below - 1]
  int count = 0;
  while (count < n && (below > 0 || above < size)) {
    bool take_above;
    if (below == 0) {
      take_above = true;
    } else if (above == size) {
      take_above = false;
    } else {
      take_above = std::abs(objective_of(p, p.by_objective[above]) - y) <
                   std::abs(objective_of(p, p.by_objective[below - 1]) - y);
    }
    out[static_cast<std::size_t>(count++)] = take_above ? p.by_objective[above++] : p.by_objective[--below];
  }
  return count;
}

// Summed distance (mm) over the actor markers valid in both poses; poses are
// actor_markers x 3 floats, NaN = invalid.
double pose_distance(const float* a, const float* b, std::size_t markers) {
  double sum = 0.0;
  for (std::size_t m = 0; m < markers; ++m) {
    const double dx = static_cast<double>(a[3 * m]) - b[3 * m];
    const double dy = static_cast<double>(a[3 * m + 1]) - b[3 * m + 1];
    const double dz = static_cast<double>(a[3 * m + 2]) - b[3 * m + 2];
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (std::isfinite(d)) sum += d;
  }
  return sum;
}

// Standardises values[0, n) in place over the candidates: (v - mean) / sd, population
// sd. When the values do not vary (sd 0, e.g. Q without a previous frame, or a single
// candidate) the term cannot discriminate and becomes 0 for every candidate.
void standardise(std::array<double, kMaxCandidates>& values, int n) {
  double mean = 0.0;
  for (int k = 0; k < n; ++k) mean += values[static_cast<std::size_t>(k)];
  mean /= n;
  double var = 0.0;
  for (int k = 0; k < n; ++k) {
    const double d = values[static_cast<std::size_t>(k)] - mean;
    var += d * d;
  }
  const double sd = std::sqrt(var / n);
  // Relative guard: differences at rounding level are not a signal.
  const bool flat = !(sd > 1e-9 * (std::abs(mean) + 1.0));
  for (int k = 0; k < n; ++k) {
    double& v = values[static_cast<std::size_t>(k)];
    v = flat ? 0.0 : (v - mean) / sd;
  }
}

class NearestRetriever final : public Retriever {
 public:
  explicit NearestRetriever(const Tables& tables) : tables_(tables) {}
  std::string_view name() const override { return to_string(RetrieverKind::kNearest); }
  void reset() noexcept override {}
  Retrieval retrieve(std::uint16_t motion, std::uint16_t primitive, double y) noexcept override {
    const PrimitiveTable& p = tables_.motions[motion].primitives[primitive];
    const std::uint32_t frame = nearest_frame(p, y);
    return {frame, static_cast<float>(std::abs(objective_of(p, frame) - y))};
  }

 private:
  const Tables& tables_;
};

// Equation 1 of the paper, and kata's variant of it: the same candidates and the same
// standardised sum R_k = z(P_k) + z(Q_k); they differ in the pose Q is measured against.
class ContinuityRetriever final : public Retriever {
 public:
  ContinuityRetriever(const Tables& tables, const RetrieverParams& params)
      : tables_(tables), kind_(params.kind), candidates_(params.candidates) {}

  std::string_view name() const override { return to_string(kind_); }

  void reset() noexcept override {
    has_previous_ = false;
    velocity_ = 0.0;
  }

  Retrieval retrieve(std::uint16_t motion, std::uint16_t primitive, double y) noexcept override {
    const MotionTable& m = tables_.motions[motion];
    const PrimitiveTable& p = m.primitives[primitive];
    const std::size_t markers = tables_.actor_markers.size();
    const std::uint32_t nearest = nearest_frame(p, y);

    const bool continuing = has_previous_ && motion == previous_motion_ && primitive == previous_primitive_;
    if (!continuing) {
      velocity_ = 0.0;
    } else if (kind_ == RetrieverKind::kPredicted) {
      // How fast the estimate travels through the primitive, in actor frames per step:
      // the change of its nearest frame, smoothed. It comes from the input, not from
      // the frames shown, so a shown frame that lags does not slow its own prediction.
      const double step = static_cast<double>(nearest) - static_cast<double>(previous_nearest_);
      velocity_ = kVelocitySmoothing * step + (1.0 - kVelocitySmoothing) * velocity_;
    }

    // The pose continuity is measured against: the frame shown one step earlier
    // (kPq), or where that frame's motion would be one step on (kPredicted). The
    // prediction never goes back: a user imitating a primitive moves forward through it,
    // and a velocity made negative by estimate noise would invite backward jumps.
    const float* reference_pose = nullptr;
    if (continuing) {
      if (kind_ == RetrieverKind::kPredicted) {
        const double last = static_cast<double>(p.actor_end - 1);
        const double target = std::clamp(static_cast<double>(previous_frame_) + std::max(velocity_, 0.0),
                                         static_cast<double>(p.actor_start), last);
        const auto lower = static_cast<std::uint32_t>(std::floor(target));
        const std::uint32_t upper = std::min(lower + 1, p.actor_end - 1);
        const double t = target - lower;
        const float* a = &m.actor_positions[lower * markers * 3];
        const float* b = &m.actor_positions[upper * markers * 3];
        for (std::size_t i = 0; i < markers * 3; ++i) {
          predicted_pose_[i] = static_cast<float>((1.0 - t) * a[i] + t * b[i]);
        }
        reference_pose = predicted_pose_.data();
      } else {
        reference_pose = &m.actor_positions[previous_frame_ * markers * 3];
      }
    }

    std::array<std::uint32_t, kMaxCandidates> frames{};
    std::array<double, kMaxCandidates> p_term{}, q_term{};
    const int n = nearest_candidates(p, y, candidates_, frames);
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      p_term[i] = std::abs(y - objective_of(p, frames[i]));
      // Without a previous frame in this primitive there is no continuity to keep: Q = 0.
      q_term[i] = reference_pose == nullptr
                      ? 0.0
                      : pose_distance(&m.actor_positions[frames[i] * markers * 3], reference_pose, markers);
    }
    standardise(p_term, n);
    standardise(q_term, n);
    // Smallest R wins; candidates come nearest-first, so a tie keeps the nearer one.
    int best = 0;
    double best_score = p_term[0] + q_term[0];
    for (int k = 1; k < n; ++k) {
      const double score = p_term[static_cast<std::size_t>(k)] + q_term[static_cast<std::size_t>(k)];
      if (score < best_score) {
        best = k;
        best_score = score;
      }
    }

    has_previous_ = true;
    previous_motion_ = motion;
    previous_primitive_ = primitive;
    previous_frame_ = frames[static_cast<std::size_t>(best)];
    previous_nearest_ = nearest;
    return {previous_frame_, static_cast<float>(best_score)};
  }

 private:
  // Weight of the newest step in the velocity estimate: 0.5 follows a change of tempo
  // within two or three steps and halves the noise of a single step's nearest frame.
  static constexpr double kVelocitySmoothing = 0.5;

  const Tables& tables_;
  RetrieverKind kind_;
  int candidates_;
  bool has_previous_ = false;
  std::uint16_t previous_motion_ = 0, previous_primitive_ = 0;
  std::uint32_t previous_frame_ = 0;    // the frame returned one step earlier
  std::uint32_t previous_nearest_ = 0;  // the nearest-objective frame one step earlier
  double velocity_ = 0.0;               // actor frames per step (kPredicted)
  std::array<float, 3 * kMaxMarkers> predicted_pose_{};
};

}  // namespace

std::unique_ptr<Retriever> make_retriever(const Tables& tables, const RetrieverParams& params) {
  if (params.candidates < 1 || params.candidates > kMaxCandidates) {
    throw std::invalid_argument("retriever: candidates (n) must be in 1.." + std::to_string(kMaxCandidates) + ", got " +
                                std::to_string(params.candidates));
  }
  if (tables.actor_markers.size() > kMaxMarkers) {
    throw std::invalid_argument("retriever: the tables have " + std::to_string(tables.actor_markers.size()) +
                                " actor markers, more than the " + std::to_string(kMaxMarkers) + " compiled in");
  }
  switch (params.kind) {
    case RetrieverKind::kNearest: return std::make_unique<NearestRetriever>(tables);
    case RetrieverKind::kPq:
    case RetrieverKind::kPredicted: return std::make_unique<ContinuityRetriever>(tables, params);
  }
  throw std::invalid_argument("retriever: unknown kind " + std::to_string(static_cast<int>(params.kind)));
}

std::string_view to_string(RetrieverKind kind) {
  switch (kind) {
    case RetrieverKind::kNearest: return "nearest";
    case RetrieverKind::kPq: return "pq";
    case RetrieverKind::kPredicted: return "predicted";
  }
  return "unknown";
}

}  // namespace kata
