// kata eval: the run-time frame step over a recording, or over recordings played one
// after another, as the engine would run it; scored for every recogniser and retrieval
// rule (tools/eval/eval_run.hpp does the work, so that tests measure the same).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/resample.hpp"
#include "engine/io/text_cursor.hpp"
#include "engine/tables/actor_pose.hpp"
#include "platform/linux/atomic_file.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"
#include "tools/cli/recording_options.hpp"
#include "tools/cli/step_options.hpp"
#include "tools/eval/eval_run.hpp"
#include "tools/eval/eval_sequence.hpp"
#include "tools/run/marker_map.hpp"

namespace kata::cli {

namespace {

struct EvalCommandOptions {
  std::string tables;
  RecordingInput input;
  std::string sequence;
  std::string truth;
  double truth_rate_hz = 0.0;  // 0: the input's own rate
  std::string motion;
  std::string marker_map;
  bool json = false;
  std::string out;
  StepChoice step;
  EvalParams params;
};

int motion_index(const Tables& tables, const std::string& name, const std::string& where) {
  std::string names;
  for (std::size_t m = 0; m < tables.motions.size(); ++m) {
    if (tables.motions[m].name == name) return static_cast<int>(m);
    names += (m ? ", " : "") + tables.motions[m].name;
  }
  throw std::invalid_argument(where + ": no motion '" + name + "' in the tables (motions: " + names + ")");
}

// The truth of a recording at the tables' rate: the file's frames, user and actor, are
// at truth_rate_hz (0: the recording's own rate); its rows must cover the recording.
std::vector<double> load_truth(const std::string& path, double truth_rate_hz, const Recording& recording,
                               const Tables& tables, std::size_t play_frames) {
  const std::vector<double> truth = read_truth(path);
  const double truth_rate = truth_rate_hz > 0.0 ? truth_rate_hz : recording.rate_hz();
  const std::size_t expected = resampled_frame_count(recording.frame_count(), recording.rate_hz(), truth_rate);
  if (truth.size() != expected) {
    char rates[160];
    std::snprintf(rates, sizeof rates, "%g Hz (%zu frames at %g Hz)", truth_rate, recording.frame_count(),
                  recording.rate_hz());
    throw std::invalid_argument(path + ": " + std::to_string(truth.size()) + " rows, but the recording has " +
                                std::to_string(expected) + " frames at " + rates +
                                "; the truth's rate is given by --truth-rate HZ (a sequence: truth_rate_hz)");
  }
  return resample_truth(truth, truth_rate, tables.rate_hz, play_frames);
}

std::vector<EvalPlay> load_plays(const EvalCommandOptions& o, const Tables& tables) {
  std::vector<EvalPlay> plays;
  const std::vector<std::string> look_for =
      o.marker_map.empty() ? std::vector<std::string>{} : source_names_from_file(tables.user_markers, o.marker_map);
  if (!o.sequence.empty()) {
    const std::vector<SequencePlay> sequence = read_sequence(o.sequence);
    for (std::size_t i = 0; i < sequence.size(); ++i) {
      const SequencePlay& s = sequence[i];
      EvalPlay play;
      play.name = s.recording.file;
      play.motion = motion_index(tables, s.motion, o.sequence + ": play[" + std::to_string(i) + "].motion");
      const Recording recording = read_plan_recording(s.recording);
      play.recording = prepare_play(tables, recording, play.name, look_for);
      if (!s.truth.empty())
        play.truth = load_truth(s.truth, s.truth_rate_hz, recording, tables, play.recording.frame_count());
      plays.push_back(std::move(play));
    }
    return plays;
  }
  EvalPlay play;
  play.name = o.input.path;
  const Recording recording = o.input.read();
  play.recording = prepare_play(tables, recording, play.name, look_for);
  if (!o.motion.empty()) {
    play.motion = motion_index(tables, o.motion, "--motion");
  } else if (tables.motions.size() == 1) {
    play.motion = 0;
  }
  if (!o.truth.empty()) {
    if (play.motion < 0) {
      throw std::invalid_argument("--truth: the tables have " + std::to_string(tables.motions.size()) +
                                  " motions; say which one the input shows with --motion NAME");
    }
    play.truth = load_truth(o.truth, o.truth_rate_hz, recording, tables, play.recording.frame_count());
  }
  plays.push_back(std::move(play));
  return plays;
}

nlohmann::json continuity_json(const ContinuityScore& c) {
  return {{"mean_jump_mm", c.mean_jump_mm},
          {"max_jump_mm", c.max_jump_mm},
          {"backward_jumps", c.backward_jumps},
          {"pairs", c.pairs},
          {"max_jump_within_primitive_mm", c.max_jump_within_primitive_mm},
          {"primitive_changes", c.primitive_changes}};
}

nlohmann::json frame_error_json(const FrameErrorScore& e) {
  return {{"median", e.median},
          {"p90", e.p90},
          {"max", e.max},
          {"pose_median_mm", e.pose_median_mm},
          {"pose_p90_mm", e.pose_p90_mm},
          {"pose_max_mm", e.pose_max_mm},
          {"frames", e.frames},
          {"wrong_motion_frames", e.wrong_motion_frames},
          {"no_output_frames", e.no_output_frames}};
}

nlohmann::json compute_json(const ComputeTime& t) { return {{"p50", t.p50_us}, {"p99", t.p99_us}, {"max", t.max_us}}; }

nlohmann::json report_json(const EvalCommandOptions& o, const Tables& tables, const std::vector<EvalPlay>& plays,
                           const EvalReport& r) {
  const EvalParams& p = o.params;
  const EvalRun& selected = r.selected(p);
  nlohmann::json j;
  j["tables"] = o.tables;
  j["rate_hz"] = tables.rate_hz;
  j["frames"] = r.frames;
  j["plays"] = nlohmann::json::array();
  for (std::size_t i = 0; i < plays.size(); ++i) {
    j["plays"].push_back(
        {{"file", plays[i].name},
         {"motion", plays[i].motion >= 0 ? nlohmann::json(tables.motions[plays[i].motion].name) : nullptr},
         {"first_frame", r.play_first_frame[i]},
         {"frames", plays[i].recording.frame_count()}});
  }
  j["calibration"] = {
      {"body_size_mm", std::isfinite(r.body_size_mm) ? nlohmann::json(r.body_size_mm) : nullptr},
      {"coordinate_scale", r.coordinate_scale},
      {"from", p.coordinate_scale > 0.0 ? "--scale" : "the frame step's calibration on the first second"}};
  j["noise_mm"] = p.noise_mm;
  j["seed"] = p.seed;
  j["selected"] = {{"recogniser", to_string(p.selected.recogniser.kind)},
                   {"retriever", to_string(p.selected.retriever.kind)}};
  j["compute_us"] = compute_json(selected.compute);
  std::uint64_t allocations = 0;
  for (const auto& row : r.runs) {
    for (const EvalRun& run : row) allocations += run.allocations;
  }
  j["allocations"] = r.allocations_counted ? nlohmann::json(allocations) : nlohmann::json(nullptr);
  j["continuity"] = nlohmann::json::object();
  for (RetrieverKind kind : kEvalRetrievers) {
    j["continuity"][std::string(to_string(kind))] = continuity_json(r.run(p.selected.recogniser.kind, kind).continuity);
  }
  if (r.recognition) {
    j["recognition"] = nlohmann::json::object();
    for (std::size_t i = 0; i < kEvalRecognisers.size(); ++i) {
      const RecognitionScore& s = (*r.recognition)[i];
      j["recognition"][std::string(to_string(kEvalRecognisers[i]))] = {{"accuracy", s.accuracy},
                                                                       {"median_delay_frames", s.median_delay_frames},
                                                                       {"max_delay_frames", s.max_delay_frames},
                                                                       {"spurious_switches", s.spurious_switches},
                                                                       {"switches", s.switches},
                                                                       {"missed_switches", s.missed_switches},
                                                                       {"delays", s.delays},
                                                                       {"scored_frames", s.scored_frames}};
    }
  } else {
    j["recognition"] = nullptr;
    j["recognition_note"] = "the true motion of some frames is unknown (--motion NAME, or --sequence)";
  }
  if (selected.frame_error) {
    j["frame_error"] = frame_error_json(*selected.frame_error);
  } else {
    j["frame_error"] = nullptr;
    j["frame_error_note"] = "no ground truth given (--truth FILE)";
  }
  j["runs"] = nlohmann::json::array();
  for (const auto& row : r.runs) {
    for (const EvalRun& run : row) {
      nlohmann::json e{
          {"recogniser", to_string(run.recogniser)},
          {"retriever", to_string(run.retriever)},
          {"continuity", continuity_json(run.continuity)},
          {"compute_us", compute_json(run.compute)},
          {"allocations", r.allocations_counted ? nlohmann::json(run.allocations) : nlohmann::json(nullptr)}};
      e["frame_error"] = run.frame_error ? frame_error_json(*run.frame_error) : nlohmann::json(nullptr);
      j["runs"].push_back(std::move(e));
    }
  }
  return j;
}

void print_report(const EvalCommandOptions& o, const Tables& tables, const EvalReport& r) {
  const EvalParams& p = o.params;
  const EvalRun& selected = r.selected(p);
  std::printf("%zu frames at %g Hz (%zu recording%s), noise added %g mm\n", r.frames, tables.rate_hz,
              r.play_first_frame.size(), r.play_first_frame.size() == 1 ? "" : "s", p.noise_mm);
  if (std::isfinite(r.body_size_mm)) {
    std::printf("body size %.1f mm (calibrated on the first second; tables %.1f mm): coordinates x %.4f\n",
                r.body_size_mm, static_cast<double>(tables.user_reference_size_mm), r.coordinate_scale);
  } else if (p.coordinate_scale > 0.0) {
    std::printf("coordinates x %.4f (--scale)\n", r.coordinate_scale);
  } else {
    std::printf(
        "body-size calibration failed (fewer than half of the size pairs seen in any second): coordinates x 1\n");
  }
  std::printf("step (%s + %s): %.1f us p50, %.1f us p99, %.1f us max; ",
              std::string(to_string(p.selected.recogniser.kind)).c_str(),
              std::string(to_string(p.selected.retriever.kind)).c_str(), selected.compute.p50_us,
              selected.compute.p99_us, selected.compute.max_us);
  if (r.allocations_counted) {
    std::uint64_t allocations = 0;
    for (const auto& row : r.runs) {
      for (const EvalRun& run : row) allocations += run.allocations;
    }
    std::printf("%llu allocations in %zu steps\n", static_cast<unsigned long long>(allocations), 9 * r.frames);
  } else {
    std::printf("allocations not counted (this build cannot: sanitizer or not glibc)\n");
  }
  std::printf(
      "\ncontinuity (recogniser %s)   mean jump mm   max jump mm   backward jumps   max inside a primitive mm\n",
      std::string(to_string(p.selected.recogniser.kind)).c_str());
  for (RetrieverKind kind : kEvalRetrievers) {
    const ContinuityScore& c = r.run(p.selected.recogniser.kind, kind).continuity;
    std::printf("  %-28s %12.2f %13.2f %16zu %27.2f\n", std::string(to_string(kind)).c_str(), c.mean_jump_mm,
                c.max_jump_mm, c.backward_jumps, c.max_jump_within_primitive_mm);
  }
  std::printf("\n");
  if (r.recognition) {
    std::printf("recognition (retriever %s)   accuracy   median delay   max delay   spurious switches\n",
                std::string(to_string(p.selected.retriever.kind)).c_str());
    for (std::size_t i = 0; i < kEvalRecognisers.size(); ++i) {
      const RecognitionScore& s = (*r.recognition)[i];
      std::printf("  %-27s %8.3f %14.1f %11.1f %19zu\n", std::string(to_string(kEvalRecognisers[i])).c_str(),
                  s.accuracy, s.median_delay_frames, s.max_delay_frames, s.spurious_switches);
    }
  } else {
    std::printf("recognition: not scored, the true motion is unknown (--motion NAME, or --sequence)\n");
  }
  std::printf("\n");
  if (selected.frame_error) {
    std::printf("error against the truth, whole take (recogniser %s)\n",
                std::string(to_string(p.selected.recogniser.kind)).c_str());
    std::printf(
        "  rule         frames: median   p90    max   pose mm: median    p90    max   scored   wrong motion   no "
        "output\n");
    for (RetrieverKind kind : kEvalRetrievers) {
      const FrameErrorScore& e = *r.run(p.selected.recogniser.kind, kind).frame_error;
      std::printf("  %-19s %6.2f %5.2f %6.1f %16.1f %6.1f %6.1f %8zu %14zu %11zu\n",
                  std::string(to_string(kind)).c_str(), e.median, e.p90, e.max, e.pose_median_mm, e.pose_p90_mm,
                  e.pose_max_mm, e.frames, e.wrong_motion_frames, e.no_output_frames);
    }
  } else {
    std::printf("frame error: no ground truth given (--truth FILE)\n");
  }
}

// One row per input frame of the selected pair.
void write_outputs_csv(const Tables& tables, const EvalReport& r, const std::string& path) {
  const bool with_truth = !r.truth.empty();
  std::string text = "frame,motion,primitive,actor_frame,estimate,score,flags,true_motion";
  text += with_truth ? ",true_actor_frame,pose_error_mm" : "";
  text += ",recognised_primitive,pattern_frame,retrieved_frame\n";
  text.reserve(text.size() + 80 * r.outputs.size());
  char row[256];
  for (std::size_t k = 0; k < r.outputs.size(); ++k) {
    const PoseOutput& o = r.outputs[k];
    const bool has_motion = o.motion < tables.motions.size();
    const bool valid = (o.flags & kPoseValid) != 0;
    text += std::to_string(k) + ",";
    text += has_motion ? tables.motions[o.motion].name : "";
    if (valid && has_motion) {
      std::snprintf(row, sizeof row, ",%u,%u,%.3f,%.4f,", static_cast<unsigned>(o.primitive),
                    static_cast<unsigned>(o.actor_frame), static_cast<double>(o.estimate),
                    static_cast<double>(o.score));
    } else {
      std::snprintf(row, sizeof row, ",,,,,");
    }
    text += row;
    text += std::to_string(static_cast<unsigned>(o.flags)) + ",";
    text += r.true_motion[k] >= 0 ? tables.motions[static_cast<std::size_t>(r.true_motion[k])].name : "";
    if (with_truth) {
      if (r.truth[k] >= 0) {
        std::snprintf(row, sizeof row, ",%.3f", r.truth[k]);
        text += row;
        const auto true_motion = static_cast<std::size_t>(r.true_motion[k]);
        const std::size_t true_frame = std::min(static_cast<std::size_t>(std::lround(r.truth[k])),
                                                tables.motions[true_motion].actor_frames - std::size_t{1});
        const double pose = has_motion && o.motion == true_motion
                                ? actor_pose_distance_mm(tables, true_motion, o.actor_frame, true_frame)
                                : std::nan("");
        if (std::isfinite(pose)) {
          std::snprintf(row, sizeof row, ",%.1f", pose);
          text += row;
        } else {
          text += ",";
        }
      } else {
        text += ",,";
      }
    }
    // What the step weighed (FrameStep::evidence): empty where it did not get that far.
    const StepEvidence& e = r.evidence[k];
    for (const std::uint32_t v : {e.recognised_primitive, e.pattern_frame, e.retrieved_frame}) {
      text += ",";
      if (v != StepEvidence::kNone) text += std::to_string(v);
    }
    text += "\n";
  }
  write_file_atomically(path, text);
}

void run_eval(const EvalCommandOptions& o) {
  if (!o.out.empty() && to_lower(std::filesystem::path(o.out).extension().string()) != ".csv") {
    throw usage_error(o.out + ": --out must end in .csv");
  }
  const Tables tables = read_tables(o.tables);
  const std::vector<EvalPlay> plays = load_plays(o, tables);
  const EvalReport report = evaluate(tables, plays, o.params);
  if (!o.out.empty()) write_outputs_csv(tables, report, o.out);
  if (o.json) {
    nlohmann::json j = report_json(o, tables, plays, report);
    j["schema"] = json_schema("eval");
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    print_report(o, tables, report);
    if (!o.out.empty()) std::printf("\nwrote %s\n", o.out.c_str());
  }
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "eval",
      "Run the run-time frame step over a recording (--input) or over recordings of known motions played one after "
      "another (--sequence), as the engine would: one step per frame at the tables' rate. Every recogniser (instant, "
      "one_pass_dp, smoothed) and retrieval rule (nearest, pq, predicted) is run. Reports the step's compute time per "
      "frame (steady clock around step(); p50, p99, max in us) and its heap allocations; continuity per retrieval rule "
      "(mean and max marker jump in mm between consecutive output actor frames: per pair, the mean over actor markers "
      "of the distance each moved; backward jumps: the actor frame goes back inside a primitive); recognition per "
      "recogniser when the true motion is known (engine/runtime/recognition_metrics.hpp: accuracy outside the "
      "ambiguous rest windows, delay in frames from the new motion's onset at each true switch, spurious switches); "
      "and with "
      "--truth the error against the truth over the whole take: actor frames and pose, median, p90, max");
  auto o = std::make_shared<EvalCommandOptions>();
  command->add_option("--tables", o->tables, "tables file written by kata train")->required()->check(CLI::ExistingFile);
  CLI::Option* input = o->input.add_as_option(
      *command, "--input",
      "the user's recording: .c3d, .amc (with --skeleton), .bvh or .trc; resampled to the tables' "
      "rate, markers matched to the tables' user markers by label");
  CLI::Option* sequence =
      command
          ->add_option("--sequence", o->sequence,
                       "TOML of recordings to play one after another: [[play]] motion = NAME (the true motion, by its "
                       "name in the tables), file = PATH, skeleton = ASF (AMC only), frames = [first, last] (optional, "
                       "at the file's rate: first up to, not including, last; inside the file), truth = CSV and "
                       "truth_rate_hz = HZ (optional, as --truth and --truth-rate); "
                       "paths relative to the file's folder")
          ->check(CLI::ExistingFile)
          ->excludes(input);
  input->excludes(sequence);
  CLI::Option* truth =
      command
          ->add_option(
              "--truth", o->truth,
              "ground truth of --input: a CSV user frame -> actor frame, 0-based, header `user_frame,actor_frame` "
              "(what kata synth --truth writes) or `frame,actor_frame` (the HDM05 truth files), -1 for none; "
              "scored over the whole take (rests included): frame error and pose error (the mean marker distance "
              "between the actor frame shown and the true one, each pose centred on its markers' mean, mm)")
          ->check(CLI::ExistingFile)
          ->needs(input);
  command
      ->add_option("--truth-rate", o->truth_rate_hz,
                   "rate of the truth's frames, user and actor, Hz (default: the input's own rate; 30 for the HDM05 "
                   "truth files, which are at 30 Hz for 120 Hz takes)")
      ->check(number_in(1.0, 10000.0))
      ->needs(truth);
  command
      ->add_option("--motion", o->motion,
                   "the true motion of --input, by its name in the tables (default: the only one, when the tables "
                   "have one); enables recognition scores on a single recording")
      ->needs(input);
  command
      ->add_option("--marker-map", o->marker_map,
                   "TOML file naming the recording's marker for a tables' marker, \"TABLE\" = \"RECORDING\", where "
                   "the labels differ by more than a subject prefix (docs/sources.md)")
      ->check(CLI::ExistingFile);
  command->add_flag("--json", o->json,
                    "print the report as JSON: schema (kata.eval/1), frames, compute_us{p50,p99,max} (the selected "
                    "pair), allocations (inside "
                    "step(), all nine runs; null when this build cannot count), continuity{nearest,pq,"
                    "predicted}, recognition{instant,one_pass_dp,smoothed} (null when the true motion is unknown), "
                    "frame_error{median,p90,max,pose_median_mm,pose_p90_mm,pose_max_mm,frames,wrong_motion_frames,"
                    "no_output_frames} (null without --truth), runs[] (all nine pairs)");
  command->add_option("--out", o->out,
                      "write the selected pair's outputs as CSV, one row per input frame (0-based, at the tables' "
                      "rate): frame,motion (name),primitive (index in the motion),actor_frame (at the tables' rate),"
                      "estimate (mm),score,flags (1 valid, 2 switched, 4 degraded, 8 no input, 32 rest),true_motion"
                      "[,true_actor_frame,pose_error_mm],recognised_primitive,pattern_frame (the actor frame the "
                      "recogniser's matched reference frame stands for),retrieved_frame (the retrieval's, before the "
                      "pattern floor; empty in a rest); fields empty where the output is not valid or the step did not "
                      "get that far");
  add_step_options(*command, o->step, o->params, "of the --out rows, the timing and the continuity table",
                   "of the --out rows, the timing and the recognition table");
  command
      ->add_option("--noise-mm", o->params.noise_mm,
                   "Gaussian noise added to every valid input coordinate before the step (sd, mm); the same noise "
                   "for every run")
      ->capture_default_str()
      ->check(number_in(0.0, 1000.0));
  command->add_option("--seed", o->params.seed, "seed of the --noise-mm noise")->capture_default_str();
  command
      ->add_flag("--reset-each-play", o->params.reset_each_play,
                 "--sequence: start every play with a reset step, as for a new visitor (recognition, the course of the "
                 "motion and the body-size calibration start again), as per-take truths assume; default: the plays "
                 "follow one another as one visitor's")
      ->needs(sequence);
  command->callback([o, input, sequence]() {
    if (input->count() == 0 && sequence->count() == 0) throw CLI::RequiredError("--input or --sequence");
    o->step.apply(o->params);
    run_eval(*o);
  });
}

}  // namespace kata::cli
