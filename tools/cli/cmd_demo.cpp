// kata demo: the main job on the embedded default, with no file a new user lacks:
// generate the synthetic actor, inspect it, convert it to the paper's setting (30 Hz,
// 30 markers), segment it (and draw it), synthesise a user's imitations, train the
// tables, play a new visitor through the run-time frame step against the truth, draw
// the strip of what the display shows, and say what to try next.
#include <cstdio>
#include <filesystem>

#include "engine/core/resample.hpp"
#include "engine/io/read_recording.hpp"
#include "engine/io/trc.hpp"
#include "engine/method/segmentation.hpp"
#include "engine/method/training.hpp"
#include "engine/synth/minimum_jerk_actor.hpp"
#include "engine/synth/synthetic_user.hpp"
#include "platform/linux/atomic_file.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"
#include "tools/eval/eval_run.hpp"
#include "tools/eval/render_strip.hpp"
#include "tools/eval/segment_plot.hpp"
#include "tools/picture/png.hpp"

namespace kata::cli {

namespace {

// The paper's ReActor has 30 markers: the 41-marker protocol less the redundant
// ones (back-of-head pair, T10, RBAC, STRN, upper arms, thighs, shins, toes tips).
const std::vector<std::string> kPaperThirtyMarkers = {"LFHD", "RFHD", "C7",   "CLAV", "LSHO", "LELB", "LFRM", "LWRA",
                                                      "LWRB", "LFIN", "RSHO", "RELB", "RFRM", "RWRA", "RWRB", "RFIN",
                                                      "LFWT", "RFWT", "LBWT", "RBWT", "LKNE", "LANK", "LHEE", "LTOE",
                                                      "LMT5", "RKNE", "RANK", "RHEE", "RTOE", "RMT5"};

void run_demo(const std::string& folder) {
  std::error_code error;
  if (std::filesystem::exists(folder, error) && !std::filesystem::is_directory(folder, error))
    throw usage_error("--out " + folder + ": not a folder");
  std::filesystem::create_directories(folder);
  const std::string actor_path = folder + "/actor_punch_120hz.trc";
  const std::string paper_path = folder + "/actor_punch_30hz_30markers.trc";

  std::printf("1. generate the embedded actor (kata synth)\n");
  const Recording actor = synthesize_punch_actor({});
  write_file_atomically(actor_path, format_trc(actor, actor_path));
  std::printf("   %s: %zu markers, %zu frames at %g Hz\n\n", actor_path.c_str(), actor.marker_count(),
              actor.frame_count(), actor.rate_hz());

  std::printf("2. read it back (kata inspect)\n");
  const Recording read = read_recording(actor_path);
  std::printf("   format %s, %zu markers, %g Hz, %zu frames, %.2f s, %zu invalid samples\n\n",
              read.source.format.c_str(), read.marker_count(), read.rate_hz(), read.frame_count(), read.duration_s(),
              read.invalid_sample_count());

  std::printf("3. convert to the paper's setting: 30 Hz, 30 markers (kata convert)\n");
  const Recording paper = resample(select_markers(read, kPaperThirtyMarkers), 30.0);
  write_file_atomically(paper_path, format_trc(paper, paper_path));
  std::printf("   %s: %zu markers, %zu frames at %g Hz\n\n", paper_path.c_str(), paper.marker_count(),
              paper.frame_count(), paper.rate_hz());

  // How far the punching fist travels, as a first look at the motion.
  const int fist = paper.layout().index_of("RFIN");
  float reach = 0;
  for (std::size_t f = 0; f < paper.frame_count(); ++f) {
    reach = std::max(
        reach,
        (paper.position(f, static_cast<std::size_t>(fist)) - paper.position(0, static_cast<std::size_t>(fist))).norm());
  }
  std::printf("   the right fist travels up to %.0f mm from its guard position\n\n", static_cast<double>(reach));

  std::printf("4. cut it into simple motions (kata segment)\n");
  const Recording actor30 = resample(read, 30.0);
  const ResolvedGroups groups = resolve_groups(*builtin_group_set("cmu41"), actor30.layout());
  const Segmentation seg = segment(actor30, groups, SegmentationParams{});
  for (const Primitive& p : seg.primitives) {
    if (p.moving) {
      std::printf("   frames %3zu-%3zu  %-12s peak %5.0f mm/s\n", p.start, p.end,
                  seg.series.names[static_cast<std::size_t>(p.group)].c_str(), p.peak_speed);
    }
  }
  std::printf("\n5. two imitation takes by a smaller synthetic user who reaches 60 %% as far (kata synth --from)\n");
  TrainingMotion motion{"punch", actor30, {}};
  for (std::uint32_t seed : {1u, 2u}) {
    SyntheticUserParams user;
    user.seed = seed;
    motion.users.push_back(synthesize_user(actor30, groups, user).user);
  }
  std::printf("   %zu frames each\n\n", motion.users.front().frame_count());

  std::printf("6. train the regression tables (kata train)\n");
  const TrainingResult trained = train({motion}, TrainingParams{});
  const std::string tables_path = folder + "/punch.tables";
  write_file_atomically(tables_path, encode_tables(trained.tables));
  for (const PrimitiveReport& p : trained.motions.front().primitives) {
    std::string vars;
    for (const std::string& v : p.variables) vars += (vars.empty() ? "" : " ") + v;
    std::printf("   frames %3zu-%3zu  objective %-11s R2 %.3f  predictive R2 %.3f  variables %s\n", p.start, p.end,
                p.objective_group.c_str(), p.r2, p.predictive_r2, vars.c_str());
  }
  std::printf("   %s: the tables the run time will load\n\n", tables_path.c_str());

  std::printf("7. a new visitor, whom the tables never saw, through the run-time frame step (kata eval)\n");
  SyntheticUserParams visitor_params;
  visitor_params.seed = 3;
  const SyntheticUser visitor = synthesize_user(actor30, groups, visitor_params);
  const std::string visitor_path = folder + "/visitor_punch_30hz.trc";
  write_file_atomically(visitor_path, format_trc(visitor.user, visitor_path));
  EvalPlay play{visitor_path, prepare_play(trained.tables, visitor.user, visitor_path), 0, visitor.actor_frame};
  const EvalParams eval_params;
  const EvalReport report = evaluate(trained.tables, {play}, eval_params);
  const EvalRun& run = report.selected(eval_params);
  const std::string recogniser(to_string(eval_params.selected.recogniser.kind)),
      retriever(to_string(eval_params.selected.retriever.kind));
  std::printf("   %s: %zu frames, each stepped as the engine steps a live frame (%s recogniser, %s retrieval)\n",
              visitor_path.c_str(), report.frames, recogniser.c_str(), retriever.c_str());
  if (run.frame_error) {
    std::printf("   the actor frame shown against the truth: median %.1f, p90 %.1f frames; pose error median %.0f mm\n",
                run.frame_error->median, run.frame_error->p90, run.frame_error->pose_median_mm);
  }
  std::printf("   compute per frame: p50 %.1f us, p99 %.1f us\n\n", run.compute.p50_us, run.compute.p99_us);

  std::printf("8. pictures (kata segment --plot, kata render)\n");
  const std::string plot_path = folder + "/segmentation.svg", strip_path = folder + "/strip.png";
  write_segment_plot(seg, "kata demo: the embedded punch, cut into simple motions", plot_path);
  std::printf("   %s: the group speeds and the split points\n", plot_path.c_str());
  StripParams strip_params;
  strip_params.title = "kata demo: a new visitor's punch and the actor's version of it";
  const Strip strip = render_strip(trained.tables, visitor.user, visitor_path, strip_params);
  picture::write_png(strip.canvas, strip_path);
  std::printf("   %s: the visitor (top) and the actor frame the display shows (bottom), %zu instants\n\n",
              strip_path.c_str(), strip.columns.size());

  std::printf(
      "next: the same on real recordings (README, \"A five-minute tour\"): kata inspect --groups FILE, kata train "
      "PLAN.toml -o TABLES, kata eval --tables TABLES --input FILE, kata render --tables TABLES --input FILE --strip "
      "OUT.png; the live engine: kata run --tables %s (kata run --help)\n",
      tables_path.c_str());
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto* command = app.add_subcommand("demo", "Run the main job on data kata generates itself (no input file needed)");
  auto folder = std::make_shared<std::string>("kata-demo");
  command->add_option("--out", *folder, "folder for the files it writes")->capture_default_str();
  command->callback([folder]() { run_demo(*folder); });
}

}  // namespace kata::cli
