// kata synth: recordings kata generates itself: the embedded punch actor, or a
// synthetic user imitating any actor recording, with the truth of which actor frame
// each user frame shows.
#include <cstdio>
#include <filesystem>
#include <string>

#include "engine/core/resample.hpp"
#include "engine/io/csv.hpp"
#include "engine/io/text_cursor.hpp"
#include "engine/io/trc.hpp"
#include "engine/synth/minimum_jerk_actor.hpp"
#include "engine/synth/synthetic_user.hpp"
#include "platform/linux/atomic_file.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"
#include "tools/cli/recording_options.hpp"

namespace kata::cli {

namespace {

struct SynthCommandOptions {
  SynthActorOptions actor;
  double rate_hz = 0;  // 0: not given
  RecordingInput from;
  std::string groups;
  SyntheticUserParams user;
  std::string output;
  std::string truth;
};

// `user_frame,actor_frame`, one row per user frame; the actor frame is fractional, -1
// during the reaction lag.
void write_truth(const SyntheticUser& user, const std::string& path) {
  std::string text = "user_frame,actor_frame\n";
  text.reserve(text.size() + 24 * user.actor_frame.size());
  char row[64];
  for (std::size_t k = 0; k < user.actor_frame.size(); ++k) {
    const double t = user.actor_frame[k];
    if (t < 0) {
      std::snprintf(row, sizeof row, "%zu,-1\n", k);
    } else {
      std::snprintf(row, sizeof row, "%zu,%.4f\n", k, t);
    }
    text += row;
  }
  write_file_atomically(path, text);
}

void run_synth(const SynthCommandOptions& o) {
  check_recording_output(o.output);  // both outputs before any work, so a bad one leaves nothing half written
  if (!o.truth.empty()) check_output_folder("--truth", o.truth);
  if (o.from.path.empty()) {
    SynthActorOptions options = o.actor;
    if (o.rate_hz > 0) options.rate_hz = o.rate_hz;
    const Recording actor = synthesize_punch_actor(options);
    write_recording(actor, o.output);
    std::printf("wrote %s: synthetic punch, %zu markers, %zu frames at %g Hz (%.2f s)\n", o.output.c_str(),
                actor.marker_count(), actor.frame_count(), actor.rate_hz(), actor.duration_s());
    return;
  }
  Recording actor = o.from.read();
  if (o.rate_hz > 0) actor = resample(actor, o.rate_hz);
  const GroupSet set = choose_group_set(o.groups, actor.layout());
  const ResolvedGroups groups = resolve_groups(set, actor.layout());
  const SyntheticUser user = synthesize_user(actor, groups, o.user);
  write_recording(user.user, o.output);
  if (!o.truth.empty()) write_truth(user, o.truth);
  std::printf(
      "wrote %s: synthetic user of %s (groups %s, seed %u), %zu markers, %zu frames at %g Hz (%.2f s), "
      "%zu invalid samples%s%s\n",
      o.output.c_str(), o.from.path.c_str(), set.name.c_str(), o.user.seed, user.user.marker_count(),
      user.user.frame_count(), user.user.rate_hz(), user.user.duration_s(), user.user.invalid_sample_count(),
      o.truth.empty() ? "" : "; truth: ", o.truth.c_str());
}

}  // namespace

void add_synth_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "synth",
      "Generate a recording. Without --from: the embedded actor, a right straight punch from guard "
      "(minimum-jerk joint strokes, 41 CMU-protocol markers, mm, Z up). With --from ACTOR: a synthetic user "
      "imitating that recording, with other bone lengths, a smaller range of motion, an uneven tempo, a "
      "reaction lag, sensor noise and occlusions; --truth writes which actor frame each user frame shows");
  auto o = std::make_shared<SynthCommandOptions>();
  const SyntheticUserParams defaults;
  CLI::Option* from = o->from.add_as_option(*command, "--from",
                                            "actor recording to imitate: .c3d, .amc (with --skeleton), .bvh or .trc");
  command
      ->add_option("--rate", o->rate_hz,
                   "frame rate (Hz): of the embedded actor (default 120), or with --from the rate the actor is "
                   "resampled to first (default: its own); the user has the actor's rate")
      ->check(number_in(1.0, 10000.0));
  command->add_option("--repetitions", o->actor.repetitions, "punches of the embedded actor, with rest between")
      ->capture_default_str()
      ->check(number_in(1, 1000))
      ->excludes(from);
  const auto user_option = [&](const char* name, auto& value, const std::string& help) {
    return command->add_option(name, value, help)->needs(from);
  };
  user_option("--groups", o->groups,
              "marker grouping of the actor: " + builtin_group_set_list() + " (default: the one that fits)");
  user_option("--seed", o->user.seed, "random seed; the same seed gives the same user")->default_val(defaults.seed);
  user_option("--body-scale", o->user.body_scale, "scale of every body segment")
      ->default_val(defaults.body_scale)
      ->check(number_in(0.1, 10.0));
  user_option("--jitter", o->user.segment_scale_jitter,
              "each segment's scale varies by up to this fraction around --body-scale")
      ->default_val(defaults.segment_scale_jitter)
      ->check(number_in(0.0, 0.9));
  user_option("--range", o->user.range_of_motion,
              "range of motion: fraction of each segment's turn from its first-frame direction the user makes")
      ->default_val(defaults.range_of_motion)
      ->check(number_in(0.0, 1.0));
  user_option("--warp", o->user.time_warp, "tempo change: the actor's clock runs at 1 +- this times the user's")
      ->default_val(defaults.time_warp)
      ->check(number_in(0.0, 0.9));
  user_option("--lag-s,--lag", o->user.reaction_lag_s, "reaction lag: the user starts this late (s)")
      ->default_val(defaults.reaction_lag_s)
      ->check(number_in(0.0, 60.0));
  user_option("--noise-mm,--noise", o->user.noise_mm, "sensor noise, standard deviation per coordinate (mm)")
      ->default_val(defaults.noise_mm)
      ->check(number_in(0.0, 1000.0));
  user_option("--occlusion", o->user.occlusion_rate, "fraction of marker samples occluded, in bursts of about 0.2 s")
      ->default_val(defaults.occlusion_rate)
      ->check(number_in(0.0, 0.9));
  command->add_option("-o,--output", o->output, "output file, .trc, .csv or .c3d")->required();
  user_option("--truth", o->truth,
              "CSV `user_frame,actor_frame`: for every user frame the actor frame (fractional, at the actor's "
              "rate after --rate) it shows; -1 during the lag");
  command->callback([o]() { run_synth(*o); });
}

}  // namespace kata::cli
