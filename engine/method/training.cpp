#include "engine/method/training.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <span>
#include <stdexcept>

#include "engine/method/body_size_reference.hpp"
#include "engine/method/found_groups.hpp"

namespace kata {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string coordinate_name(const MarkerLayout& layout, std::size_t candidate) {
  static const char* axis[] = {".x", ".y", ".z"};
  return layout.labels[candidate / 3] + axis[candidate % 3];
}

// All user frames of one take as candidate rows, scaled by `scale`.
Eigen::MatrixXd candidate_rows(const Recording& user, const std::vector<std::size_t>& root, double scale) {
  Eigen::MatrixXd rows(static_cast<Eigen::Index>(user.frame_count()),
                       static_cast<Eigen::Index>(3 * user.marker_count()));
  for (std::size_t f = 0; f < user.frame_count(); ++f) {
    Eigen::VectorXd row(rows.cols());
    root_relative_coordinates(user, f, root, row, scale);
    rows.row(static_cast<Eigen::Index>(f)) = row.transpose();
  }
  return rows;
}

struct Samples {
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
  std::vector<int> take;
  std::vector<std::size_t> user_frame;
  std::vector<std::size_t> actor_frame;  // the actor frame each sample is paired with, inside the primitive
};

// The pairs of every take whose actor frame falls into the primitive widened by
// `widen` frames on each side, with the actor's objective as target (held at its first
// value before the primitive and at its last after it: the actor has not started, or
// has finished). Coordinates missing too often are blanked (NaN: screening drops them);
// rows missing any other coordinate are dropped.
Samples primitive_samples(const std::vector<Eigen::MatrixXd>& rows, const std::vector<FramePairs>& pairs,
                          const Primitive& p, const ObjectiveChoice& objective, double max_missing,
                          std::size_t widen = 0) {
  std::vector<std::pair<int, std::size_t>> picked;  // (take, user frame) -> actor frame
  std::vector<double> target;
  std::vector<std::size_t> paired;
  const std::size_t lo = p.start > widen ? p.start - widen : 0, hi = p.end + widen;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    for (std::size_t i = 0; i < pairs[k].size(); ++i) {
      const std::size_t a = pairs[k].actor_frame[i];
      if (a < lo || a >= hi) continue;
      picked.emplace_back(static_cast<int>(k), pairs[k].user_frame[i]);
      paired.push_back(std::clamp(a, p.start, p.end - 1));
      target.push_back(objective.values[paired.back() - p.start]);
    }
  }
  const auto n = static_cast<Eigen::Index>(picked.size());
  const Eigen::Index c = rows.empty() ? 0 : rows.front().cols();
  Eigen::MatrixXd x(n, c);
  for (Eigen::Index i = 0; i < n; ++i) {
    x.row(i) = rows[static_cast<std::size_t>(picked[static_cast<std::size_t>(i)].first)].row(
        static_cast<Eigen::Index>(picked[static_cast<std::size_t>(i)].second));
  }
  std::vector<char> blank(static_cast<std::size_t>(c), 0);
  for (Eigen::Index j = 0; j < c; ++j) {
    const auto missing = static_cast<double>((x.col(j).array() != x.col(j).array()).count());
    if (n > 0 && missing > max_missing * static_cast<double>(n)) blank[static_cast<std::size_t>(j)] = 1;
  }
  Samples s;
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < n; ++i) {
    bool complete = true;
    for (Eigen::Index j = 0; j < c && complete; ++j) {
      complete = blank[static_cast<std::size_t>(j)] || std::isfinite(x(i, j));
    }
    if (complete) keep.push_back(i);
  }
  s.x.resize(static_cast<Eigen::Index>(keep.size()), c);
  s.y.resize(static_cast<Eigen::Index>(keep.size()));
  for (std::size_t r = 0; r < keep.size(); ++r) {
    s.x.row(static_cast<Eigen::Index>(r)) = x.row(keep[r]);
    for (Eigen::Index j = 0; j < c; ++j) {
      if (blank[static_cast<std::size_t>(j)]) s.x(static_cast<Eigen::Index>(r), j) = kNaN;
    }
    s.y[static_cast<Eigen::Index>(r)] = target[static_cast<std::size_t>(keep[r])];
    s.take.push_back(picked[static_cast<std::size_t>(keep[r])].first);
    s.user_frame.push_back(picked[static_cast<std::size_t>(keep[r])].second);
    s.actor_frame.push_back(paired[static_cast<std::size_t>(keep[r])]);
  }
  return s;
}

Samples subset(const Samples& s, const std::vector<char>& keep_row) {
  Samples out;
  std::vector<Eigen::Index> rows;
  for (std::size_t i = 0; i < keep_row.size(); ++i) {
    if (keep_row[i]) rows.push_back(static_cast<Eigen::Index>(i));
  }
  out.x.resize(static_cast<Eigen::Index>(rows.size()), s.x.cols());
  out.y.resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    out.x.row(static_cast<Eigen::Index>(r)) = s.x.row(rows[r]);
    out.y[static_cast<Eigen::Index>(r)] = s.y[rows[r]];
    out.take.push_back(s.take[static_cast<std::size_t>(rows[r])]);
  }
  return out;
}

// Leave one take out: select and fit on the others, score on it; the mean over takes.
double leave_one_take_out_r2(const Samples& s, std::size_t takes, const StepwiseParams& params) {
  if (takes < 2) return kNaN;
  double sum = 0;
  int folds = 0;
  for (std::size_t k = 0; k < takes; ++k) {
    std::vector<char> train(s.take.size()), test(s.take.size());
    for (std::size_t i = 0; i < s.take.size(); ++i) {
      train[i] = s.take[i] != static_cast<int>(k);
      test[i] = !train[i];
    }
    const Samples a = subset(s, train), b = subset(s, test);
    try {
      const StepwiseResult r = select_stepwise(a.x, a.y, params, &a.take);
      if (r.fit.variables.empty()) continue;
      sum += predictive_r2(r.fit, b.x, b.y);
      ++folds;
    } catch (const std::invalid_argument&) {
      // A fold too small to select on or to score (a short take): it does not count.
    }
  }
  return folds > 0 ? sum / folds : kNaN;
}

std::vector<float> positions_of(const Recording& r, std::size_t frame) {
  std::vector<float> out;
  for (std::size_t m = 0; m < r.marker_count(); ++m) {
    const Vec3f& p = r.position(frame, m);
    const bool ok = r.valid(frame, m);
    for (int a = 0; a < 3; ++a) out.push_back(ok ? p[a] : std::numeric_limits<float>::quiet_NaN());
  }
  return out;
}

}  // namespace

void root_relative_coordinates(const Recording& user, std::size_t frame, const std::vector<std::size_t>& root_markers,
                               Eigen::Ref<Eigen::VectorXd> out, double scale) {
  const std::vector<std::uint16_t> root = as_marker_indices(root_markers);
  const Frame f = user.frame(frame);
  root_relative_coordinates(f, root, scale, std::span<double>(out.data(), static_cast<std::size_t>(out.size())));
}

std::vector<std::uint16_t> as_marker_indices(const std::vector<std::size_t>& markers) {
  std::vector<std::uint16_t> out;
  for (std::size_t m : markers) out.push_back(static_cast<std::uint16_t>(m));
  return out;
}

const char* refusal_name(TrainingRefusal reason) {
  switch (reason) {
    case TrainingRefusal::kDifferentMotion: return "different motion";
    case TrainingRefusal::kCannotAlign: return "cannot align";
    case TrainingRefusal::kNoMovingPrimitive: return "no moving primitive";
    case TrainingRefusal::kNoRegression: return "no regression";
    case TrainingRefusal::kNoBodySize: return "no body size";
    case TrainingRefusal::kBadInput: return "bad input";
  }
  return "?";
}

namespace {

[[noreturn]] void refuse(TrainingRefusal reason, const std::string& what) { throw TrainingError(reason, what); }

TrainingResult train_motions(const std::vector<TrainingMotion>& motions, const TrainingParams& params) {
  if (motions.empty()) throw std::invalid_argument("training: no motion");
  if (motions.size() > kMaxMotions) {
    throw std::invalid_argument("training: " + std::to_string(motions.size()) + " motions, at most " +
                                std::to_string(kMaxMotions));
  }
  const Recording& first_actor = motions.front().actor;
  if (motions.front().users.empty()) throw std::invalid_argument("motion '" + motions.front().name + "': no user take");
  const Recording& first_user = motions.front().users.front();
  const double rate = first_actor.rate_hz();
  for (const TrainingMotion& m : motions) {
    if (m.users.empty()) throw std::invalid_argument("motion '" + m.name + "': no user take");
    if (m.actor.layout().labels != first_actor.layout().labels) {
      throw std::invalid_argument("motion '" + m.name + "': the actor recording " + m.actor.source.path +
                                  " has other markers than " + first_actor.source.path +
                                  " (one tables file holds one actor layout)");
    }
    for (const Recording& u : m.users) {
      if (u.layout().labels != first_user.layout().labels) {
        throw std::invalid_argument("motion '" + m.name + "': the user take " + u.source.path +
                                    " has other markers than " + first_user.source.path +
                                    " (the live frame has one layout)");
      }
      if (std::abs(u.rate_hz() - rate) > 1e-9 || std::abs(m.actor.rate_hz() - rate) > 1e-9) {
        throw std::invalid_argument("motion '" + m.name + "': recordings at different rates (resample them first)");
      }
    }
  }
  const ResolvedGroups actor_groups = resolve_guessed_groups(first_actor.layout(), "actor " + first_actor.source.path);
  std::vector<const Recording*> user_takes;
  for (const TrainingMotion& m : motions) {
    for (const Recording& u : m.users) user_takes.push_back(&u);
  }
  const ResolvedGroups user_groups = groups_of_takes(user_takes, params.user_groups, "user " + first_user.source.path);
  const auto root_index = static_cast<std::size_t>(root_group(user_groups));
  const std::vector<std::size_t> root = user_groups.markers[root_index];

  TrainingResult result;
  result.user.grouping = user_groups.set;
  result.user.parts = user_groups.names;
  result.user.groups.name = user_groups.set;
  for (std::size_t g = 0; g < user_groups.size(); ++g) {
    MarkerGroup part{user_groups.names[g], {}};
    for (std::size_t m : user_groups.markers[g]) part.members.push_back(first_user.layout().labels[m]);
    result.user.groups.groups.push_back(std::move(part));
  }
  result.user.root = user_groups.names[root_index];
  Tables& t = result.tables;
  t.rate_hz = rate;
  t.user_markers = first_user.layout().labels;
  for (std::size_t m : root) t.user_root_markers.push_back(static_cast<std::uint16_t>(m));
  // Body size: the size pairs of all user takes; every take is calibrated on its first
  // second, as the run time calibrates a visitor, and its coordinates are scaled to the
  // reference (docs/method.md section 6, "Body size").
  std::vector<std::vector<double>> take_scale(motions.size());
  {
    const BodySizeReference reference = choose_body_size_reference(user_takes);
    result.user.size_pairs = reference.pairs.size();
    result.user.size_from_standing_pose = reference.from_standing_pose;
    t.user_size_pairs = reference.pairs;
    t.user_reference_size_mm = static_cast<float>(reference.reference_size_mm);
    for (std::size_t i = 0; i < motions.size(); ++i) {
      for (const Recording& u : motions[i].users) {
        const double scale = coordinate_scale(t, body_size_mm(u, t));
        if (!std::isfinite(scale)) {
          refuse(TrainingRefusal::kNoBodySize,
                 "motion '" + motions[i].name + "': the user take " + u.source.path +
                     " gives no body size (fewer than half of the size pairs are seen in half of "
                     "the frames of its first second, the calibration)");
        }
        take_scale[i].push_back(scale);
      }
    }
  }
  t.actor_markers = first_actor.layout().labels;
  t.actor_groups = actor_groups.names;
  for (const auto& g : actor_groups.markers) {
    std::vector<std::uint16_t> idx;
    for (std::size_t m : g) idx.push_back(static_cast<std::uint16_t>(m));
    t.actor_group_markers.push_back(std::move(idx));
  }

  for (std::size_t motion_index = 0; motion_index < motions.size(); ++motion_index) {
    const TrainingMotion& motion = motions[motion_index];
    const std::string what = "motion '" + motion.name + "'";
    // No primitive shorter than the regression needs samples (max_variables + 3).
    SegmentationParams segmentation = params.segmentation;
    segmentation.min_primitive_s = std::max(
        segmentation.min_primitive_s, static_cast<double>(params.stepwise.max_variables + 3) / motion.actor.rate_hz());
    const Segmentation seg = segment(motion.actor, actor_groups, segmentation);
    if (seg.moving_count() == 0) {
      refuse(TrainingRefusal::kNoMovingPrimitive,
             what + ": the actor recording " + motion.actor.source.path +
                 " has no moving primitive (no bell-shaped waveform survives MDPP)");
    }
    const GroupSeries actor_series = group_series(motion.actor, actor_groups, params.alignment_window);
    MotionReport report;
    report.name = motion.name;
    report.actor_frames = motion.actor.frame_count();
    report.split_points = seg.split_points;

    std::vector<FramePairs> pairs;
    std::vector<Eigen::MatrixXd> rows;
    for (std::size_t k = 0; k < motion.users.size(); ++k) {
      const Recording& user = motion.users[k];
      const GroupSeries user_series = group_series(user, user_groups, params.alignment_window);
      try {
        pairs.push_back(params.pairing == PairingProtocol::kSync
                            ? align_sync(user_series, actor_series,
                                         static_cast<int>(std::lround(params.max_lag_s * rate)), params.dtw.criteria)
                            : align_dtw(user_series, actor_series, params.dtw));
      } catch (const AlignmentError& e) {
        refuse(e.kind() == AlignmentError::Kind::kDifferentMotion ? TrainingRefusal::kDifferentMotion
                                                                  : TrainingRefusal::kCannotAlign,
               what + ", user take " + user.source.path + ": " + e.what());
      }
      report.alignment_cost.push_back(pairs.back().mean_cost);
      report.motion_check.push_back(pairs.back().evidence);
      report.lag_frames.push_back(pairs.back().lag_frames);
      rows.push_back(candidate_rows(user, root, take_scale[motion_index][k]));
    }

    if (seg.moving_count() > kMaxPrimitivesPerMotion) {
      refuse(TrainingRefusal::kBadInput, what + ": the actor recording " + motion.actor.source.path + " has " +
                                             std::to_string(seg.moving_count()) + " moving primitives, at most " +
                                             std::to_string(kMaxPrimitivesPerMotion) +
                                             " fit one motion (cut it into several motions)");
    }
    MotionTable table;
    table.name = motion.name;
    table.actor_frames = static_cast<std::uint32_t>(motion.actor.frame_count());
    for (std::size_t f = 0; f < motion.actor.frame_count(); ++f) {
      const std::vector<float> p = positions_of(motion.actor, f);
      table.actor_positions.insert(table.actor_positions.end(), p.begin(), p.end());
    }

    for (const Primitive& p : seg.primitives) {
      if (!p.moving) continue;
      const std::string where =
          what + ", primitive at actor frames " + std::to_string(p.start) + "-" + std::to_string(p.end);
      const ObjectiveChoice objective = choose_objective(seg.series, p, params.objective);
      // A primitive that the takes pair with too few user frames (a user faster than
      // the actor, a short stroke) takes the pairs of its neighbours' nearest frames
      // too, one frame more on each side at a time, until the regression can be fitted.
      const auto needed = static_cast<Eigen::Index>(params.stepwise.max_variables + 3);
      std::size_t widen = 0;
      Samples s = primitive_samples(rows, pairs, p, objective, params.max_missing_fraction);
      while (s.y.size() < needed && (p.start > widen || p.end + widen < motion.actor.frame_count())) {
        ++widen;
        s = primitive_samples(rows, pairs, p, objective, params.max_missing_fraction, widen);
      }
      PrimitiveReport pr;
      pr.widened_by = widen;
      pr.start = p.start;
      pr.end = p.end;
      pr.defining_group = seg.series.names[static_cast<std::size_t>(p.group)];
      pr.objective_group = seg.series.names[static_cast<std::size_t>(objective.group)];
      pr.objective_how = objective.how;
      pr.objective_range_mm = objective.range_mm;
      pr.objective_monotonicity = objective.monotonicity;
      pr.samples = static_cast<std::size_t>(s.y.size());
      pr.candidates = static_cast<std::size_t>(s.x.cols());
      if (s.y.size() < needed) {
        refuse(TrainingRefusal::kNoRegression,
               where + ": only " + std::to_string(s.y.size()) +
                   " complete user frames pair with it and its whole motion (the user takes are "
                   "too short or too often occluded)");
      }
      StepwiseResult selection;
      try {
        selection = select_stepwise(s.x, s.y, params.stepwise, &s.take);
      } catch (const std::invalid_argument& e) {
        refuse(TrainingRefusal::kNoRegression, where + ": " + e.what());
      }
      pr.steps = selection.steps;
      for (const CandidateScreen& c : selection.screen) pr.screened_in += c.verdict == CandidateScreen::Verdict::kKept;
      const RegressionFit& fit = selection.fit;
      if (fit.variables.empty()) {
        refuse(TrainingRefusal::kNoRegression,
               where + ": no user coordinate predicts the objective (" +
                   (pr.steps.empty() ? std::string("nothing entered") : pr.steps.back()) + ")");
      }
      for (int v : fit.variables)
        pr.variables.push_back(coordinate_name(first_user.layout(), static_cast<std::size_t>(v)));
      pr.r2 = fit.r2;
      pr.adjusted_r2 = fit.adjusted_r2;
      pr.residual_sd = fit.residual_sd;
      pr.predictive_r2 = leave_one_take_out_r2(s, motion.users.size(), params.stepwise);

      PrimitiveTable pt;
      pt.name = motion.name + "/" + std::to_string(table.primitives.size() + 1);
      pt.actor_start = static_cast<std::uint32_t>(p.start);
      pt.actor_end = static_cast<std::uint32_t>(p.end);
      pt.objective_group = static_cast<std::uint16_t>(objective.group);
      for (int v : fit.variables) {
        pt.variables.push_back({static_cast<std::uint16_t>(v / 3), static_cast<std::uint8_t>(v % 3)});
      }
      const std::vector<RegressionFit> subsets = fit_all_subsets(s.x, s.y, fit.variables);
      for (std::size_t mask = 1; mask <= subsets.size(); ++mask) {
        const RegressionFit& f = subsets[mask - 1];
        SubsetRegression sr;
        sr.intercept = f.intercept;
        std::size_t used = 0;
        for (std::size_t i = 0; i < fit.variables.size(); ++i) {
          if (mask & (std::size_t{1} << i)) sr.coefficient[i] = f.coefficients[used++];
        }
        sr.r2 = static_cast<float>(f.r2);
        sr.residual_sd = static_cast<float>(f.residual_sd);
        pt.subsets.push_back(sr);
      }
      for (double y : objective.values) pt.objective.push_back(static_cast<float>(y));
      pt.by_objective.resize(p.end - p.start);
      std::iota(pt.by_objective.begin(), pt.by_objective.end(), static_cast<std::uint32_t>(p.start));
      std::stable_sort(pt.by_objective.begin(), pt.by_objective.end(), [&](std::uint32_t a, std::uint32_t b) {
        return pt.objective[a - p.start] < pt.objective[b - p.start];
      });
      // Reference pattern for recognition: the frames of this primitive in the first
      // take that has any (a take may not reach every primitive; an empty pattern
      // would be refused by validate_tables with no hint of why).
      const int reference_take = *std::min_element(s.take.begin(), s.take.end());
      std::vector<std::pair<std::size_t, std::size_t>> reference_pairs;  // (user frame, actor frame)
      for (std::size_t i = 0; i < s.user_frame.size(); ++i) {
        if (s.take[i] == reference_take) reference_pairs.emplace_back(s.user_frame[i], s.actor_frame[i]);
      }
      std::sort(reference_pairs.begin(), reference_pairs.end());
      // Each reference frame stands for the median of the actor frames it was paired
      // with (DTW pairs one user frame with several where the user is faster), so that
      // the matched reference frame names the actor's place, not a uniform stretch of it.
      std::vector<std::size_t> reference;
      for (std::size_t i = 0; i < reference_pairs.size() && reference.size() < kMaxReferenceFrames;) {
        std::size_t j = i;
        while (j < reference_pairs.size() && reference_pairs[j].first == reference_pairs[i].first) ++j;
        const auto median = static_cast<std::uint32_t>(reference_pairs[i + (j - i - 1) / 2].second);
        // Pairs are monotone (a DTW path or a lag), so the medians do not decrease; the
        // running maximum only keeps the loader's rule should a pairing ever not be.
        pt.reference_actor_frames.push_back(
            pt.reference_actor_frames.empty() ? median : std::max(median, pt.reference_actor_frames.back()));
        reference.push_back(reference_pairs[i].first);
        i = j;
      }
      pt.reference_frames = static_cast<std::uint32_t>(reference.size());
      pr.reference_take = static_cast<std::size_t>(reference_take);
      pr.reference_user_frames = reference;
      const Eigen::MatrixXd& reference_rows = rows[static_cast<std::size_t>(reference_take)];
      for (std::size_t u : reference) {
        for (Eigen::Index j = 0; j < reference_rows.cols(); ++j) {
          pt.reference.push_back(static_cast<float>(reference_rows(static_cast<Eigen::Index>(u), j)));
        }
      }
      pt.r2 = static_cast<float>(fit.r2);
      pt.adjusted_r2 = static_cast<float>(fit.adjusted_r2);
      pt.residual_sd = static_cast<float>(fit.residual_sd);
      pt.predictive_r2 = static_cast<float>(pr.predictive_r2);
      table.primitives.push_back(std::move(pt));
      report.primitives.push_back(std::move(pr));
    }
    t.motions.push_back(std::move(table));
    result.motions.push_back(std::move(report));
  }
  if (const std::string problem = validate_tables(t); !problem.empty()) {
    throw std::logic_error("training produced inconsistent tables: " + problem);
  }
  return result;
}

}  // namespace

TrainingResult train(const std::vector<TrainingMotion>& motions, const TrainingParams& params) {
  try {
    return train_motions(motions, params);
  } catch (const std::invalid_argument& e) {
    // Layouts, rates, groups, a recording too short to segment: what the caller gave.
    throw TrainingError(TrainingRefusal::kBadInput, e.what());
  }
}

}  // namespace kata
