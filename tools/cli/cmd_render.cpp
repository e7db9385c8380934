// kata render: the paper's Figures 6-8, a strip of a user's recording (top row, as
// recorded) beside the actor frames the frame step shows for it (bottom row), run
// offline as `kata eval` runs it (tools/eval/render_strip.hpp does the work).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "engine/io/text_cursor.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"
#include "tools/cli/recording_options.hpp"
#include "tools/cli/step_options.hpp"
#include "tools/eval/render_strip.hpp"
#include "tools/picture/png.hpp"

namespace kata::cli {

namespace {

struct RenderOptions {
  std::string tables;
  RecordingInput input;
  std::string strip;
  StepChoice step;
  StripParams params;
};

// Refuses an output that cannot be a PNG file before any work is done.
void check_png_output(const std::string& path) {
  if (to_lower(std::filesystem::path(path).extension().string()) != ".png") {
    throw usage_error("--strip " + path + ": the output must end in .png");
  }
  check_output_folder("--strip", path);
}

std::string mm(double v) {
  char b[32];
  if (!std::isfinite(v)) return "-";
  std::snprintf(b, sizeof b, "%.0f", v);
  return b;
}

void run_render(RenderOptions& o) {
  check_png_output(o.strip);
  o.step.apply(o.params.step);
  const Tables tables = read_tables(o.tables);
  const Recording recording = o.input.read();
  const Strip strip = render_strip(tables, recording, o.input.path, o.params);
  picture::write_png(strip.canvas, o.strip);

  std::printf("%s: %zu frames at %g Hz, %zu shown; actor seen from %.0f deg, user from %.0f deg (%s)\n",
              o.input.path.c_str(), strip.frames, tables.rate_hz, strip.columns.size(), strip.actor_azimuth_deg,
              strip.user_azimuth_deg,
              strip.user_turned_by_facing ? "turned by the facing difference" : "the way the user moves most");
  std::printf("  column  time s  motion / primitive             actor frame  pose       %s height mm: user  actor\n",
              strip.rising_group.c_str());
  for (std::size_t i = 0; i < strip.columns.size(); ++i) {
    const StripColumn& c = strip.columns[i];
    std::string what = "-";
    if (c.actor_drawn) {
      const MotionTable& m = tables.motions[c.output.motion];
      what = m.name + (c.output.primitive < m.primitives.size() ? " / " + m.primitives[c.output.primitive].name : "");
    }
    const char* pose = c.pose_valid ? ((c.output.flags & kPoseDegraded) ? "degraded"
                                       : (c.output.flags & kPoseRest)   ? "rest"
                                                                        : "valid")
                                    : (c.actor_drawn ? "held" : "none");
    std::printf("  %6zu %7.2f  %-30s %11s  %-8s %*s %6s %6s\n", i, c.time_s, what.c_str(),
                c.actor_drawn ? std::to_string(c.output.actor_frame).c_str() : "-", pose,
                static_cast<int>(strip.rising_group.size()) + 10, "", mm(c.user_group_z_mm).c_str(),
                mm(c.actor_group_z_mm).c_str());
  }
  std::printf("  %s peak over all %zu frames: user %s mm as recorded, actor %s mm shown\n", strip.rising_group.c_str(),
              strip.frames, mm(strip.user_group_peak_mm).c_str(), mm(strip.actor_group_peak_mm).c_str());
  std::printf("wrote %s (%dx%d)\n", o.strip.c_str(), strip.canvas.width(), strip.canvas.height());
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "render",
      "Draw the paper's Figures 6-8 as one PNG: K frames of the user's recording, evenly spaced, the user's own pose "
      "as recorded (top row, orange) above the actor frame kata shows for each (bottom row, blue). The frame step "
      "runs over the recording as kata eval runs it (markers matched by label, resampled to the tables' rate, body "
      "size calibrated on the first second). Both rows share one height scale with the floor drawn; the actor is "
      "seen from the side (across the way its motion moves most), the user from the same side of their own body. A "
      "frame "
      "without a valid pose shows the frame the step holds in grey ('no pose, held') or 'no pose'; a frame of the "
      "actor's rests is labelled 'rest before' the primitive that comes next. Prints per column the motion, "
      "primitive, actor frame and the height of the group that rises most (a kick's foot)");
  auto o = std::make_shared<RenderOptions>();
  command->add_option("--tables", o->tables, "tables file written by kata train")->required()->check(CLI::ExistingFile);
  o->input
      .add_as_option(*command, "--input",
                     "the user's recording: .c3d, .amc (with --skeleton), .bvh or .trc; it must carry the "
                     "tables' user markers (matched by label)")
      ->required();
  command->add_option("--strip", o->strip, "the PNG to write")->required();
  command->add_option("--frames", o->params.frames, "K, the frames shown, evenly spaced over the recording (1..32)")
      ->capture_default_str();
  add_step_options(*command, o->step, o->params.step, "whose output is drawn", "whose output is drawn");
  command->callback([o]() { run_render(*o); });
}

}  // namespace kata::cli
