// kata train PLAN.toml -o TABLES: the offline half of the method, from recordings to
// the tables file the run time loads, and the paper's Table 1 as a report.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "engine/method/training.hpp"
#include "engine/method/training_matrix.hpp"
#include "platform/linux/atomic_file.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"
#include "tools/eval/person_out.hpp"
#include "tools/train/plan.hpp"

namespace kata::cli {

namespace {

struct TrainOptions {
  std::string plan;
  std::string output;
  std::string report;
  std::string data_dir;
  std::size_t max_variables = 0;  // 0: the plan's (regression.max_variables)
  std::vector<std::string> matrix;
  double matrix_rate_hz = 30.0;
  double first_s = 0;
  bool same_motion_only = false;
  bool leave_one_out = true;
};

nlohmann::json person_out_json(const std::vector<PersonOut>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const PersonOut& r : rows) {
    nlohmann::json e{{"motion", r.motion},
                     {"person", r.person},
                     {"takes", r.takes},
                     {"other_takes", r.other_takes},
                     {"trained", r.trained}};
    if (r.trained) {
      e["frame_error"] = {{"median", r.score.median},
                          {"p90", r.score.p90},
                          {"pose_median_mm", r.score.pose_median_mm},
                          {"pose_p90_mm", r.score.pose_p90_mm},
                          {"frames", r.score.frames}};
    } else {
      e["refusal"] = r.refusal;
    }
    out.push_back(std::move(e));
  }
  return out;
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json report_json(const Plan& plan, const TrainingResult& result, const std::vector<PersonOut>* person_out) {
  nlohmann::json j;
  j["schema"] = json_schema("train");
  j["leave_one_person_out"] = person_out != nullptr ? person_out_json(*person_out) : nlohmann::json(nullptr);
  j["plan"] = plan.path;
  j["rate_hz"] = plan.rate_hz;
  j["align"] = plan.align;
  j["user_markers"] = {{"markers", result.tables.user_markers},
                       {"grouping", result.user.grouping},
                       {"parts", result.user.parts},
                       {"root", result.user.root},
                       {"size_pairs", result.user.size_pairs},
                       {"size_from_standing_pose", result.user.size_from_standing_pose}};
  j["motions"] = nlohmann::json::array();
  for (const MotionReport& m : result.motions) {
    nlohmann::json motion{{"name", m.name},
                          {"actor_frames", m.actor_frames},
                          {"split_points", m.split_points},
                          {"alignment_cost", m.alignment_cost},
                          {"lag_frames", m.lag_frames}};
    motion["primitives"] = nlohmann::json::array();
    for (const PrimitiveReport& p : m.primitives) {
      motion["primitives"].push_back({{"start", p.start},
                                      {"end", p.end},
                                      {"defining_group", p.defining_group},
                                      {"objective_group", p.objective_group},
                                      {"objective", p.objective_how},
                                      {"objective_range_mm", p.objective_range_mm},
                                      {"variables", p.variables},
                                      {"r2", p.r2},
                                      {"adjusted_r2", p.adjusted_r2},
                                      {"residual_sd", p.residual_sd},
                                      {"predictive_r2", number_or_null(p.predictive_r2)},
                                      {"samples", p.samples},
                                      {"candidates", p.candidates},
                                      {"screened_in", p.screened_in},
                                      {"steps", p.steps}});
    }
    j["motions"].push_back(std::move(motion));
  }
  return j;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// --max-variables over the plan's regression.max_variables, for both a plan and the
// matrix: it may not fall below the plan's regression.min_variables.
void apply_max_variables(const TrainOptions& o, TrainingParams& params) {
  if (o.max_variables == 0) return;
  params.stepwise.max_variables = o.max_variables;
  if (params.stepwise.min_variables > params.stepwise.max_variables) {
    throw usage_error("--max-variables " + std::to_string(o.max_variables) +
                      " is below the plan's regression.min_variables (" +
                      std::to_string(params.stepwise.min_variables) + ")");
  }
}

// kata train --matrix DIR...: every self pair, every pair across people, every pair
// across motions; one line per kind, then each refusal.
void run_matrix(const TrainOptions& o) {
  TrainingParams params;
  if (!o.plan.empty()) params = read_plan(o.plan, o.data_dir).params;
  apply_max_variables(o, params);
  std::vector<MatrixTake> takes;
  for (const std::string& folder : o.matrix) {
    for (MatrixTake& t : matrix_takes(folder, o.matrix_rate_hz, o.first_s)) takes.push_back(std::move(t));
  }
  const TrainingMatrix m = run_training_matrix(std::move(takes), params, !o.same_motion_only);
  char cut[48] = "";
  if (o.first_s > 0) std::snprintf(cut, sizeof cut, ", first %g s of each", o.first_s);
  std::printf("%zu takes from %zu folders at %g Hz%s\n", m.takes.size(), o.matrix.size(), o.matrix_rate_hz, cut);
  std::printf("%-13s %6s %8s %8s  %-16s %s\n", "pairs", "count", "trained", "refused", "pred R2 median", "refusals");
  for (MatrixPairKind kind : {MatrixPairKind::kSelf, MatrixPairKind::kSameMotion, MatrixPairKind::kOtherMotion}) {
    const MatrixSummary s = m.summary(kind);
    if (s.pairs == 0) continue;
    std::string reasons;
    for (const auto& [name, count] : s.refusals)
      reasons += (reasons.empty() ? "" : ", ") + name + " " + std::to_string(count);
    char r2[32] = "-";
    if (!s.predictive_r2.empty())
      std::snprintf(r2, sizeof r2, "%.3f (%zu)", median_of(s.predictive_r2), s.predictive_r2.size());
    std::printf("%-13s %6zu %8zu %8zu  %-16s %s\n", matrix_pair_kind_name(kind), s.pairs, s.trained,
                s.pairs - s.trained, r2, reasons.empty() ? "-" : reasons.c_str());
  }
  // What went against the expectation: a self pair or a pair of one motion refused, a
  // pair across motions trained.
  for (const MatrixPair& p : m.pairs) {
    if (p.kind != MatrixPairKind::kOtherMotion && !p.trained) {
      std::printf("refused, %s: actor %s, user %s: %s\n", matrix_pair_kind_name(p.kind), m.takes[p.actor].path.c_str(),
                  m.takes[p.user].path.c_str(), p.message.c_str());
    }
    if (p.kind == MatrixPairKind::kOtherMotion && p.trained) {
      std::printf("trained across motions: actor %s, user %s\n", m.takes[p.actor].path.c_str(),
                  m.takes[p.user].path.c_str());
    }
  }
}

// The same file, whether or not `written` exists yet (its folder's real path).
bool same_file(const std::string& written, const std::string& read) {
  std::error_code error;
  const auto a = std::filesystem::weakly_canonical(written, error);
  if (error) return false;
  const auto b = std::filesystem::weakly_canonical(read, error);
  return !error && a == b;
}

// An output that would overwrite the plan, one of its recordings or the other output
// is refused before anything is trained.
void refuse_outputs_onto_inputs(const TrainOptions& o, const Plan& plan) {
  std::vector<std::pair<std::string, std::string>> inputs = {{o.plan, "the plan"}};
  const auto add = [&](const PlanRecording& r) {
    inputs.emplace_back(r.file, "a recording of the plan");
    if (!r.skeleton.empty()) inputs.emplace_back(r.skeleton, "a skeleton of the plan");
  };
  for (const PlanMotion& m : plan.motions) {
    add(m.actor);
    for (const PlanRecording& u : m.users) add(u);
  }
  for (const auto& [flag, output] : {std::pair<std::string, std::string>{"-o", o.output}, {"--report", o.report}}) {
    if (output.empty()) continue;
    for (const auto& [input, what] : inputs) {
      if (same_file(output, input)) throw usage_error(flag + " " + output + " is " + what + ": not overwritten");
    }
  }
  if (!o.report.empty() && same_file(o.report, o.output)) {
    throw usage_error("--report " + o.report + " is the tables file -o names");
  }
}

void run_train(const TrainOptions& o) {
  if (!o.matrix.empty()) return run_matrix(o);
  if (o.plan.empty()) throw CLI::RequiredError("PLAN (or --matrix DIR...)");
  if (o.output.empty()) throw CLI::RequiredError("--output");
  Plan plan = read_plan(o.plan, o.data_dir);
  refuse_outputs_onto_inputs(o, plan);
  apply_max_variables(o, plan.params);
  const std::vector<TrainingMotion> motions = load_plan_motions(plan);
  const TrainingResult result = train(motions, plan.params);
  // Encoded now (an inconsistency is found before the long checks), written last, after
  // the report: a report that cannot be written leaves the old tables in place.
  const std::string tables = encode_tables(result.tables);

  const UserMarkerReport& user = result.user;
  std::string parts;
  for (const std::string& part : user.parts) parts += (parts.empty() ? "" : " ") + part;
  std::printf("user markers: %zu, grouping %s (%zu parts: %s); origin: %s; body size from %zu %s%s\n",
              result.tables.user_markers.size(), user.grouping.c_str(), user.parts.size(), parts.c_str(),
              user.root.c_str(), user.size_pairs, user.size_pairs == 1 ? "pair" : "pairs",
              user.size_from_standing_pose ? " held while standing (no two markers keep their distance: calibrate "
                                             "standing as the training users did)"
                                           : " on rigid parts");
  std::printf("%-14s %-11s %-16s %-40s %6s %6s %7s %7s\n", "motion", "frames", "objective", "variables", "R2", "adjR2",
              "sd mm", "pred R2");
  for (const MotionReport& m : result.motions) {
    for (const PrimitiveReport& p : m.primitives) {
      std::string vars;
      for (const std::string& v : p.variables) vars += (vars.empty() ? "" : " ") + v;
      char frames[32];
      std::snprintf(frames, sizeof frames, "%zu-%zu", p.start, p.end);
      std::printf("%-14s %-11s %-16s %-40s %6.3f %6.3f %7.1f %7.3f\n", m.name.c_str(), frames,
                  p.objective_group.c_str(), vars.c_str(), p.r2, p.adjusted_r2, p.residual_sd, p.predictive_r2);
    }
  }
  for (const MotionReport& m : result.motions) {
    for (const PrimitiveReport& p : m.primitives) {
      if (!(p.predictive_r2 < 0)) continue;
      std::printf(
          "warning: motion '%s', primitive %zu-%zu: predictive R2 %.3f is below 0: on the takes left out of its "
          "fit it predicts worse than the objective's mean (train on more takes, or fewer variables)\n",
          m.name.c_str(), p.start, p.end, p.predictive_r2);
    }
  }

  std::vector<PersonOut> person_out;
  if (o.leave_one_out) {
    std::vector<std::vector<std::string>> persons;
    for (const PlanMotion& m : plan.motions) {
      persons.emplace_back();
      for (const PlanRecording& u : m.users) persons.back().push_back(person_of_take(u.file, u.skeleton));
    }
    // The people left out are grouped as the whole training grouped the users (found
    // parts are not found again from fewer takes, perhaps otherwise).
    TrainingParams params = plan.params;
    params.user_groups = result.user.groups;
    person_out = leave_one_person_out(motions, persons, params);
    if (person_out.empty()) {
      std::printf("\nleave one person out: no motion has users of two people or more\n");
    } else {
      std::printf(
          "\nleave one person out: tables without the person, their takes played as new visitors, against each "
          "take's own alignment to the actor (whole take)\n");
      std::printf("%-14s %-18s %5s %6s  %-14s %-18s\n", "motion", "person", "takes", "others", "frames med/p90",
                  "pose mm med/p90");
      for (const PersonOut& r : person_out) {
        if (!r.trained) {
          std::printf("%-14s %-18s %5zu %6zu  refused: %s\n", r.motion.c_str(), r.person.c_str(), r.takes,
                      r.other_takes, r.refusal.c_str());
          continue;
        }
        char frames[32], pose[32];
        std::snprintf(frames, sizeof frames, "%.0f / %.0f", r.score.median, r.score.p90);
        std::snprintf(pose, sizeof pose, "%.0f / %.0f", r.score.pose_median_mm, r.score.pose_p90_mm);
        std::printf("%-14s %-18s %5zu %6zu  %-14s %-18s\n", r.motion.c_str(), r.person.c_str(), r.takes, r.other_takes,
                    frames, pose);
      }
    }
  }
  if (!o.report.empty()) {
    write_file_atomically(o.report, report_json(plan, result, o.leave_one_out ? &person_out : nullptr).dump(2) + "\n");
    std::printf("wrote %s\n", o.report.c_str());
  }
  write_file_atomically(o.output, tables);
  std::printf("wrote %s\n", o.output.c_str());
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "train",
      "Train the regression tables from a plan (actor and user recordings per motion) and report Table 1; "
      "or, with --matrix, try training on every pair of takes in folders");
  auto o = std::make_shared<TrainOptions>();
  command
      ->add_option("PLAN", o->plan,
                   "training plan (TOML; paths relative to its folder); with --matrix, only its "
                   "settings are used")
      ->check(CLI::ExistingFile);
  command->add_option("-o,--output", o->output, "tables file to write (required without --matrix)");
  command
      ->add_option("--data-dir", o->data_dir, "folder the plan's recording paths are relative to (default: the plan's)")
      ->check(CLI::ExistingDirectory);
  command
      ->add_option("--matrix", o->matrix,
                   "folders of takes, a folder per motion (AMC takes find their .asf in the folder; a take's person "
                   "is its skeleton, else its folder): train every take against itself (sync), every pair of one "
                   "motion by different people (dtw), every pair across motions (must be refused), and print "
                   "what trained and why the rest did not (it takes every word after it: a PLAN goes before it)")
      ->expected(1, -1)
      ->check(CLI::ExistingDirectory);
  command->add_option("--matrix-rate", o->matrix_rate_hz, "--matrix: the rate every take is resampled to, Hz")
      ->capture_default_str()
      ->check(number_in(1.0, 1000.0));
  command->add_option("--first-s", o->first_s, "--matrix: use only the first S seconds of every take (0: whole takes)")
      ->check(number_in(0.0, 3600.0));
  command->add_flag("--same-motion-only", o->same_motion_only, "--matrix: leave out the pairs across motions");
  command->footer("Plan settings (TOML tables in the plan, each optional):\n" + plan_settings_help());
  command->add_option("--report", o->report,
                      "write the training report as JSON (schema (kata.train/1); user_markers{markers, grouping, "
                      "parts, root, size_pairs, size_from_standing_pose}; motions[].primitives[]: start, end, "
                      "objective_group, variables, r2, adjusted_r2, residual_sd, predictive_r2; "
                      "leave_one_person_out[]: motion, person, takes, frame_error{median, p90, "
                      "pose_median_mm, pose_p90_mm}, or refusal; null with --no-leave-one-out)");
  command->add_flag(
      "!--no-leave-one-out", o->leave_one_out,
      "skip the report's leave-one-person-out check (for each motion with users of two people or more: "
      "tables trained without each person, their takes played as new visitors, frame and pose error "
      "against each take's own alignment to the actor; a take's person is its skeleton, else its folder)");
  command
      ->add_option("--max-variables", o->max_variables,
                   "most variables per primitive (2-6; the paper advises 2-4); overrides the plan's "
                   "regression.max_variables (default 4)")
      ->check(number_in(2, 6));
  command->callback([o, command]() {
    // Options of the other mode are refused rather than ignored.
    const bool matrix = !o->matrix.empty();
    for (const char* name : {"--matrix-rate", "--first-s", "--same-motion-only"}) {
      if (!matrix && command->get_option(name)->count() > 0)
        throw usage_error(std::string(name) + " is for kata train --matrix");
    }
    for (const char* name : {"--output", "--report", "--no-leave-one-out"}) {
      if (matrix && command->get_option(name)->count() > 0)
        throw usage_error(std::string(name) +
                          " is for training a plan: kata train --matrix prints what trains and "
                          "writes nothing");
    }
    run_train(*o);
  });
}

}  // namespace kata::cli
