// The strip of a held-back HDM05 user's front kick shows
// the actor's kick. Tables trained on actor dg's kick 015 and user bk's takes 007 and
// 008 (as tools/make-figures.sh trains them); user bd, never seen in training, is
// rendered, and bk's held-out take 009. The numbers are printed for docs/figures.md.
//
// Why dg is the actor and bd the held-back user: HDM05 recorded dg facing about 100 deg
// away from bd and bk, and the regression reads root-relative coordinates in the room's
// axes, so tables trained on bk do not carry over to dg as a user (with actor bd, users
// bk: every frame of dg's kicks shows actor frame 10, the estimate -1300..-2400 mm).
// bd faces as bk does; the actor's facing does not enter the regression.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "engine/core/resample.hpp"
#include "engine/io/asf_amc.hpp"
#include "engine/method/training.hpp"
#include "tests/support/mocap_data.hpp"
#include "tools/eval/render_strip.hpp"
#include "tools/picture/png.hpp"

namespace kata {
namespace {

using cli::Strip;
using cli::StripColumn;
using cli::StripParams;

class RenderRealData : public test::RealData {
 protected:
  // An HDM05 kick take as recorded (120 Hz, the ASF's joints as virtual markers).
  Recording take(const char* actor, const std::string& clip) {
    const std::string dir = "asfamc/hdm05_kickLFront/";
    const AsfSkeleton skeleton = read_asf(path(dir + "HDM_" + actor + ".asf"));
    return read_amc(path(dir + "HDM_" + actor + "_kickLFront1Reps_" + clip + "_120.amc"), skeleton, kDefaultAmcRateHz);
  }
  Tables kick_tables() {
    TrainingMotion m{"front_kick", resample(take("dg", "015"), 30.0), {}};
    for (const char* clip : {"007", "008"}) m.users.push_back(resample(take("bk", clip), 30.0));
    return train({m}, TrainingParams{}).tables;
  }
  // The strip of one take, checked as a picture: written and read back, every column a
  // pose, the kicking foot the group that rises most; the foot of the column where the
  // actor's is highest drawn in the actor's colour where the common scale puts it.
  Strip render(const Tables& tables, const char* user, const char* clip) {
    const Recording recording = take(user, clip);
    const std::string name = std::string("HDM_") + user + "_kickLFront1Reps_" + clip + "_120.amc";
    const Strip strip = cli::render_strip(tables, recording, name, StripParams{});  // 8 frames, engine defaults
    EXPECT_EQ(strip.columns.size(), 8u);
    const std::string png =
        (std::filesystem::temp_directory_path() / ("kata_render_" + std::to_string(::getpid()) + ".png")).string();
    picture::write_png(strip.canvas, png);
    const picture::Canvas read = picture::read_png(png);
    EXPECT_EQ(read, strip.canvas);
    std::filesystem::remove(png);
    EXPECT_EQ(strip.rising_group, "left_foot");
    std::printf(
        "  %s: %zu frames at 30 Hz; actor azimuth %.0f, user %.0f (turned by facing: %d); body size %.0f mm, x %.3f\n",
        name.c_str(), strip.frames, strip.actor_azimuth_deg, strip.user_azimuth_deg,
        strip.user_turned_by_facing ? 1 : 0, strip.body_size_mm, strip.coordinate_scale);
    std::size_t valid = 0, highest = 0;
    for (std::size_t i = 0; i < strip.columns.size(); ++i) {
      const StripColumn& c = strip.columns[i];
      std::printf("    column %zu t %.2f s: %s actor frame %u, left_foot z user %.0f mm, actor %.0f mm\n", i, c.time_s,
                  c.pose_valid ? "valid" : "no pose", c.output.actor_frame, c.user_group_z_mm, c.actor_group_z_mm);
      valid += c.pose_valid ? 1 : 0;
      if (c.actor_group_z_mm > strip.columns[highest].actor_group_z_mm) highest = i;
    }
    std::printf("    left_foot peak over all frames: user %.0f mm as recorded, actor %.0f mm shown\n",
                strip.user_group_peak_mm, strip.actor_group_peak_mm);
    EXPECT_EQ(valid, 8u) << "every column shows a pose";
    const StripColumn& c = strip.columns[highest];
    const auto foot = static_cast<std::size_t>(picture::StickModel::for_actor(tables).group_index("left_foot"));
    const picture::ViewTransform t = picture::view_transform(c.actor_view, c.actor_panel);
    const int x = static_cast<int>(t.x(c.actor.joints[foot])),
              y = static_cast<int>(t.y_of_height(c.actor.joints[foot][2]));
    EXPECT_EQ(read.at(x, y), picture::colour::kActor) << "actor foot at pixel " << x << "," << y;
    EXPECT_NEAR(t.y_of_height(0.0) - t.y_of_height(c.actor_group_z_mm), c.actor_group_z_mm * strip.pixels_per_mm, 1e-6);
    return strip;
  }
};

TEST_F(RenderRealData, TheHeldBackUsersFrontKickShowsTheActorsKickAboutAsHigh) {
  const Tables tables = kick_tables();
  const Strip strip = render(tables, "bd", "003");
  // The actor's kick is shown: its foot rises from the floor to kick height and comes
  // back (measured: 45 mm at rest, 1321 mm at the kick in column 4 of 8, 1347 mm at the
  // highest frame shown).
  double lowest = INFINITY;
  for (const StripColumn& c : strip.columns) lowest = std::min(lowest, c.actor_group_z_mm);
  EXPECT_LT(lowest, 100.0);
  EXPECT_GT(strip.actor_group_peak_mm, 1200.0);
  // Is the actor's leg higher than the user's? No: bd kicks higher than the actor dg
  // does. Measured: bd's left foot peaks at 1465 mm, the actor frames shown at 1347 mm
  // (dg's own highest kick frame), 118 mm lower.
  EXPECT_LT(strip.actor_group_peak_mm, strip.user_group_peak_mm);
  EXPECT_GT(strip.actor_group_peak_mm, strip.user_group_peak_mm - 200.0);
}

TEST_F(RenderRealData, AUserWhoKicksLowerGetsTheActorsHigherKick) {
  const Tables tables = kick_tables();
  // bk's take 009, not among the training takes: bk's foot reaches 1073 mm, the actor
  // frames shown 1347 mm, 274 mm higher (the paper's Figure 8: the kick comes out high).
  const Strip strip = render(tables, "bk", "009");
  EXPECT_GT(strip.actor_group_peak_mm, strip.user_group_peak_mm + 200.0);
}

}  // namespace
}  // namespace kata
