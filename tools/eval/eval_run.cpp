#include "tools/eval/eval_run.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "engine/core/resample.hpp"
#include "engine/io/input_error.hpp"
#include "engine/io/text_cursor.hpp"
#include "engine/method/body_size_reference.hpp"
#include "engine/synth/ordered_draws.hpp"
#include "engine/tables/actor_pose.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata::cli {

namespace {

// The plays as evaluate() and run_selected_step() need them (prepare_play applied).
void check_plays(const Tables& tables, const std::vector<EvalPlay>& plays) {
  if (plays.empty()) throw std::invalid_argument("nothing to evaluate: no recording");
  for (const EvalPlay& p : plays) {
    if (p.recording.layout().labels != tables.user_markers) {
      throw std::invalid_argument(p.name + ": markers are not the tables' user markers in order (prepare_play)");
    }
    if (p.recording.rate_hz() != tables.rate_hz) throw std::invalid_argument(p.name + ": not at the tables' rate");
    if (p.motion >= static_cast<int>(tables.motions.size()))
      throw std::invalid_argument(p.name + ": motion out of range");
    if (!p.truth.empty() && p.truth.size() != p.recording.frame_count()) {
      throw std::invalid_argument(p.name + ": the truth has " + std::to_string(p.truth.size()) +
                                  " frames, the recording " + std::to_string(p.recording.frame_count()));
    }
  }
}

// One recogniser x retrieval pair over the frames, as the engine runs it: a fresh step
// that calibrates the body size on its first second of input (unless a scale is given).
// step_us, when given, receives each step's compute time.
// resets: the frames before which the step is reset (a new visitor), ascending.
StepOutputs run_pair(const Tables& tables, const std::vector<Frame>& frames, const FrameStepParams& step_params,
                     double coordinate_scale, const std::vector<std::size_t>& resets, std::vector<double>* step_us) {
  StepOutputs run;
  run.outputs.resize(frames.size());
  run.evidence.resize(frames.size());
  FrameStep step(tables, step_params);
  if (coordinate_scale > 0.0) step.set_coordinate_scale(coordinate_scale);
  std::size_t next_reset = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    for (; next_reset < resets.size() && resets[next_reset] <= k; ++next_reset) {
      if (resets[next_reset] == k && k > 0) step.reset();
    }
    set_allocation_counting(true);
    const auto start = std::chrono::steady_clock::now();
    run.outputs[k] = step.step(frames[k]);
    const auto stop = std::chrono::steady_clock::now();
    set_allocation_counting(false);
    run.evidence[k] = step.evidence();
    if (step_us != nullptr) (*step_us)[k] = std::chrono::duration<double, std::micro>(stop - start).count();
  }
  run.body_size_mm = step.body_size_mm();
  run.coordinate_scale = step.coordinate_scale();
  return run;
}

// Nearest-rank percentile of an unsorted copy; 0 for none.
double percentile(std::vector<double> values, double fraction) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(values.size())));
  return values[std::clamp<std::size_t>(rank, 1, values.size()) - 1];
}

// Every frame of every play as the step receives it, noise included (drawn once, so
// every run sees the same input).
std::vector<Frame> input_frames(const std::vector<EvalPlay>& plays, const EvalParams& params) {
  std::vector<Frame> frames;
  std::size_t total = 0;
  for (const EvalPlay& p : plays) total += p.recording.frame_count();
  frames.reserve(total);
  std::mt19937 rng(params.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uint64_t sequence = 0;
  for (const EvalPlay& p : plays) {
    for (std::size_t f = 0; f < p.recording.frame_count(); ++f) {
      Frame frame = p.recording.frame(f);
      if (params.noise_mm > 0) {
        for (std::size_t m = 0; m < frame.marker_count; ++m) {
          if (!frame.valid[m]) continue;
          const Vec3f noise = draw_vector3<Vec3f>(gauss, rng);
          frame.set_marker(m, frame.position_mm[m] + static_cast<float>(params.noise_mm) * noise);
        }
      }
      frame.sequence = sequence;
      frame.capture_time_ns =
          static_cast<std::int64_t>(std::llround(1e9 * static_cast<double>(sequence) / p.recording.rate_hz()));
      ++sequence;
      frames.push_back(frame);
    }
  }
  return frames;
}

ContinuityScore score_continuity(const Tables& tables, const std::vector<PoseOutput>& outputs) {
  ContinuityScore s;
  const std::size_t markers = tables.actor_markers.size();
  double sum = 0.0;
  for (std::size_t k = 1; k < outputs.size(); ++k) {
    const PoseOutput& a = outputs[k - 1];
    const PoseOutput& b = outputs[k];
    if ((a.flags & kPoseValid) == 0 || (b.flags & kPoseValid) == 0 || a.motion != b.motion) continue;
    if (a.motion >= tables.motions.size() || a.actor_frame >= tables.motions[a.motion].actor_frames ||
        b.actor_frame >= tables.motions[a.motion].actor_frames) {
      throw std::logic_error("the frame step output an actor frame outside its motion (frame " + std::to_string(k) +
                             ")");
    }
    const MotionTable& motion = tables.motions[a.motion];
    const float* pa = &motion.actor_positions[static_cast<std::size_t>(a.actor_frame) * markers * 3];
    const float* pb = &motion.actor_positions[static_cast<std::size_t>(b.actor_frame) * markers * 3];
    double jump = 0.0;
    std::size_t used = 0;
    for (std::size_t m = 0; m < markers; ++m) {
      const double dx = pb[3 * m] - pa[3 * m], dy = pb[3 * m + 1] - pa[3 * m + 1], dz = pb[3 * m + 2] - pa[3 * m + 2];
      const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      if (!std::isfinite(d)) continue;  // a marker invalid in either actor frame
      jump += d;
      ++used;
    }
    if (used == 0) continue;
    jump /= static_cast<double>(used);
    ++s.pairs;
    sum += jump;
    s.max_jump_mm = std::max(s.max_jump_mm, jump);
    if (a.primitive != b.primitive) {
      ++s.primitive_changes;
      continue;
    }
    s.max_jump_within_primitive_mm = std::max(s.max_jump_within_primitive_mm, jump);
    if (b.actor_frame < a.actor_frame) ++s.backward_jumps;
  }
  s.mean_jump_mm = s.pairs > 0 ? sum / static_cast<double>(s.pairs) : 0.0;
  return s;
}

FrameErrorScore score_frame_error(const Tables& tables, const std::vector<PoseOutput>& outputs,
                                  const std::vector<int>& true_motion, const std::vector<double>& truth) {
  FrameErrorScore s;
  std::vector<double> errors, pose_errors;
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    if (truth[k] < 0 || true_motion[k] < 0) continue;
    const PoseOutput& o = outputs[k];
    // What the display shows: a held frame (no estimate, or no input) is shown too; only
    // a step that has shown nothing yet has no frame to score.
    if (o.motion >= tables.motions.size()) {
      ++s.no_output_frames;
      continue;
    }
    if (o.motion != true_motion[k]) {
      ++s.wrong_motion_frames;
      continue;
    }
    const MotionTable& motion = tables.motions[static_cast<std::size_t>(true_motion[k])];
    errors.push_back(std::fabs(static_cast<double>(o.actor_frame) - truth[k]));
    const auto true_frame =
        std::min(static_cast<std::size_t>(std::lround(truth[k])), static_cast<std::size_t>(motion.actor_frames - 1));
    const double pose =
        actor_pose_distance_mm(tables, static_cast<std::size_t>(true_motion[k]), o.actor_frame, true_frame);
    if (std::isfinite(pose)) pose_errors.push_back(pose);
  }
  s.frames = errors.size();
  s.median = percentile(errors, 0.5);
  s.p90 = percentile(errors, 0.9);
  s.max = percentile(errors, 1.0);
  s.pose_median_mm = percentile(pose_errors, 0.5);
  s.pose_p90_mm = percentile(pose_errors, 0.9);
  s.pose_max_mm = percentile(pose_errors, 1.0);
  s.errors = std::move(errors);
  s.pose_errors_mm = std::move(pose_errors);
  return s;
}

// The truth recognition_metrics scores against: the true motion per frame and the
// switch windows, found in the root-relative coordinates of the noise-free input.
RecognitionTruth sequence_truth(const Tables& tables, const std::vector<EvalPlay>& plays,
                                const std::vector<int>& true_motion) {
  std::vector<std::vector<double>> coordinates;
  coordinates.reserve(true_motion.size());
  for (const EvalPlay& p : plays) {
    for (std::size_t f = 0; f < p.recording.frame_count(); ++f) {
      std::vector<double> c(3 * tables.user_markers.size());
      root_relative_coordinates(p.recording.frame(f), tables.user_root_markers, 1.0, c);
      coordinates.push_back(std::move(c));
    }
  }
  return recognition_truth(true_motion, coordinates);
}

std::vector<int> recognised_motions(const std::vector<PoseOutput>& outputs) {
  std::vector<int> motions(outputs.size());
  for (std::size_t k = 0; k < outputs.size(); ++k) motions[k] = outputs[k].motion == kNoMotion ? -1 : outputs[k].motion;
  return motions;
}

}  // namespace

std::size_t recogniser_index(RecogniserKind kind) {
  for (std::size_t i = 0; i < kEvalRecognisers.size(); ++i) {
    if (kEvalRecognisers[i] == kind) return i;
  }
  throw std::invalid_argument("unknown recogniser");
}

std::size_t retriever_index(RetrieverKind kind) {
  for (std::size_t i = 0; i < kEvalRetrievers.size(); ++i) {
    if (kEvalRetrievers[i] == kind) return i;
  }
  throw std::invalid_argument("unknown retrieval rule");
}

const EvalRun& EvalReport::run(RecogniserKind recogniser, RetrieverKind retriever) const {
  return runs[recogniser_index(recogniser)][retriever_index(retriever)];
}

const EvalRun& EvalReport::selected(const EvalParams& params) const {
  return run(params.selected.recogniser.kind, params.selected.retriever.kind);
}

Recording prepare_play(const Tables& tables, const Recording& recording, const std::string& name,
                       const std::vector<std::string>& look_for) {
  const std::vector<std::string>& names = look_for.empty() ? tables.user_markers : look_for;
  for (const std::string& label : names) {
    if (recording.layout().find(label) < 0) {
      std::string have;
      for (std::size_t i = 0; i < recording.layout().labels.size() && i < 8; ++i) {
        have += (i ? ", " : "") + recording.layout().labels[i];
      }
      if (recording.layout().count() > 8) have += ", ...";
      throw std::invalid_argument(name + ": no marker '" + label +
                                  "', which the tables' user markers need (the file has " +
                                  std::to_string(recording.marker_count()) + ": " + have + ")");
    }
  }
  Recording selected = select_markers(recording, names, tables.user_markers);
  if (recording.rate_hz() != tables.rate_hz) selected = resample(selected, tables.rate_hz);
  return selected;
}

std::vector<double> resample_truth(const std::vector<double>& truth, double rate_hz, double tables_rate_hz,
                                   std::size_t frames) {
  std::vector<double> out(frames, -1.0);
  const double actor_scale = tables_rate_hz / rate_hz;
  for (std::size_t k = 0; k < frames; ++k) {
    const double at = static_cast<double>(k) * rate_hz / tables_rate_hz;  // in frames of the truth
    const auto i = static_cast<std::size_t>(std::floor(at));
    if (i >= truth.size()) break;
    const double w = at - static_cast<double>(i);
    if (truth[i] < 0) continue;
    if (w < 1e-9) {
      out[k] = actor_scale * truth[i];
    } else if (i + 1 < truth.size() && truth[i + 1] >= 0) {
      out[k] = actor_scale * ((1 - w) * truth[i] + w * truth[i + 1]);
    }
  }
  return out;
}

std::vector<double> parse_truth(std::string_view text, const std::string& file) {
  TextCursor in(text, file);
  // `user_frame,actor_frame` is kata synth's header; `frame,actor_frame` the HDM05
  // truth's (../shared/data/truth): the same columns.
  const bool header = in.next_content_line('#');
  const std::string_view first = header ? trim(in.line()) : std::string_view{};
  if (first != "user_frame,actor_frame" && first != "frame,actor_frame") {
    in.fail("expected the header 'user_frame,actor_frame' (or 'frame,actor_frame'): user frame -> actor frame");
  }
  std::vector<double> truth;
  while (in.next_content_line('#')) {
    const std::vector<std::string_view> fields = split_fields(trim(in.line()), ',');
    if (fields.size() != 2) in.fail("expected 'user_frame,actor_frame'");
    const long long frame = in.to_integer(trim(fields[0]), "user_frame");
    if (frame != static_cast<long long>(truth.size())) {
      in.fail("user_frame " + std::to_string(frame) + " where " + std::to_string(truth.size()) + " comes next");
    }
    const double actor = in.to_double(trim(fields[1]), "actor_frame");
    if (!std::isfinite(actor) || actor < -1 || actor > 1e7) in.fail("actor_frame must be -1 or a frame number");
    truth.push_back(actor);
  }
  if (truth.empty()) in.fail("no rows after the header");
  return truth;
}

std::vector<double> read_truth(const std::string& path) {
  return parse_truth(read_file_bytes(path, kMaxInputFileBytes), path);
}

EvalReport evaluate(const Tables& tables, const std::vector<EvalPlay>& plays, const EvalParams& params) {
  EvalReport report;
  bool have_truth = false, know_motion = true;
  check_plays(tables, plays);
  for (const EvalPlay& p : plays) {
    have_truth = have_truth || !p.truth.empty();
    know_motion = know_motion && p.motion >= 0;
  }
  const std::vector<Frame> frames = input_frames(plays, params);
  report.frames = frames.size();
  for (const EvalPlay& p : plays) {
    report.play_first_frame.push_back(report.true_motion.size());
    report.true_motion.insert(report.true_motion.end(), p.recording.frame_count(), p.motion);
    if (have_truth) {
      if (p.truth.empty()) {
        report.truth.insert(report.truth.end(), p.recording.frame_count(), -1.0);
      } else {
        report.truth.insert(report.truth.end(), p.truth.begin(), p.truth.end());
      }
    }
  }
  const std::vector<std::size_t> resets = params.reset_each_play ? report.play_first_frame : std::vector<std::size_t>{};
  report.allocations_counted = malloc_counted();
  report.body_size_mm = std::numeric_limits<double>::quiet_NaN();
  report.coordinate_scale = 1.0;

  std::vector<PoseOutput> outputs(frames.size());
  std::vector<double> step_us(frames.size());
  std::array<std::vector<PoseOutput>, 3> recognised;  // per recogniser, with the selected rule
  for (std::size_t ri = 0; ri < kEvalRecognisers.size(); ++ri) {
    for (std::size_t ti = 0; ti < kEvalRetrievers.size(); ++ti) {
      FrameStepParams step_params = params.selected;
      step_params.recogniser.kind = kEvalRecognisers[ri];
      step_params.retriever.kind = kEvalRetrievers[ti];
      reset_allocation_count();
      StepOutputs pair = run_pair(tables, frames, step_params, params.coordinate_scale, resets, &step_us);
      outputs = std::move(pair.outputs);
      report.body_size_mm = pair.body_size_mm;
      report.coordinate_scale = pair.coordinate_scale;
      EvalRun& run = report.runs[ri][ti];
      run.recogniser = kEvalRecognisers[ri];
      run.retriever = kEvalRetrievers[ti];
      run.allocations = allocation_count();
      run.compute = ComputeTime{percentile(step_us, 0.5), percentile(step_us, 0.99), percentile(step_us, 1.0)};
      run.continuity = score_continuity(tables, outputs);
      if (have_truth) run.frame_error = score_frame_error(tables, outputs, report.true_motion, report.truth);
      if (step_params.retriever.kind == params.selected.retriever.kind) recognised[ri] = outputs;
      if (step_params.recogniser.kind == params.selected.recogniser.kind &&
          step_params.retriever.kind == params.selected.retriever.kind) {
        report.outputs = outputs;
        report.evidence = std::move(pair.evidence);
      }
    }
  }
  if (know_motion) {
    const RecognitionTruth truth = sequence_truth(tables, plays, report.true_motion);
    std::array<RecognitionScore, 3> scores{};
    for (std::size_t ri = 0; ri < kEvalRecognisers.size(); ++ri) {
      scores[ri] = score_recognition(truth, recognised_motions(recognised[ri]));
    }
    report.recognition = scores;
  }
  return report;
}

StepOutputs run_selected_step(const Tables& tables, const std::vector<EvalPlay>& plays, const EvalParams& params) {
  check_plays(tables, plays);
  std::vector<std::size_t> resets;
  if (params.reset_each_play) {
    std::size_t first = 0;
    for (const EvalPlay& p : plays) {
      resets.push_back(first);
      first += p.recording.frame_count();
    }
  }
  return run_pair(tables, input_frames(plays, params), params.selected, params.coordinate_scale, resets, nullptr);
}

}  // namespace kata::cli
