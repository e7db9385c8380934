// The strip of `kata render` on data kata generates itself (the embedded punch actor,
// synthetic users): K frames evenly spaced, the user's row in the user's colour and the
// actor's in the actor's, the actor frame drawn is the one the frame step output, one
// height scale in both rows, the user seen from the same side of their body whichever
// way they face, frames without a pose greyed or marked, bad parameters refused by name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include "engine/core/resample.hpp"
#include "engine/method/marker_groups.hpp"
#include "engine/method/training.hpp"
#include "engine/synth/minimum_jerk_actor.hpp"
#include "engine/synth/synthetic_user.hpp"
#include "tools/eval/render_strip.hpp"

namespace kata::cli {
namespace {

using picture::Canvas;
using picture::Panel;
using picture::Rgb;
namespace colour = picture::colour;

constexpr double kRateHz = 30.0;

std::size_t count_in(const Canvas& c, const Panel& p, Rgb colour) {
  std::size_t n = 0;
  for (int y = p.y; y < p.y + p.height; ++y)
    for (int x = p.x; x < p.x + p.width; ++x) n += c.at(x, y) == colour ? 1 : 0;
  return n;
}

// Pixels of a warning-red hue (text is antialiased: red clearly above green and blue).
std::size_t reddish_in(const Canvas& c, int x0, int y0, int w, int h) {
  std::size_t n = 0;
  for (int y = y0; y < y0 + h && y < c.height(); ++y)
    for (int x = x0; x < x0 + w && x < c.width(); ++x) {
      const Rgb p = c.at(x, y);
      n += (p.r > p.g + 60 && p.r > p.b + 60) ? 1 : 0;
    }
  return n;
}

struct Generated {
  Recording actor;
  ResolvedGroups groups;
  Tables tables;
  Recording user;  // a synthetic user the tables were not trained on
};

const Generated& generated() {
  static const Generated g = [] {
    Generated out;
    SynthActorOptions a;
    a.rate_hz = kRateHz;
    out.actor = synthesize_punch_actor(a);
    out.groups = resolve_groups(*guess_group_set(out.actor.layout()), out.actor.layout());
    TrainingMotion motion{"punch", out.actor, {}};
    for (std::uint32_t seed : {1u, 2u}) {
      SyntheticUserParams u;
      u.seed = seed;
      motion.users.push_back(synthesize_user(out.actor, out.groups, u).user);
    }
    out.tables = train({motion}, TrainingParams{}).tables;
    SyntheticUserParams u;
    u.seed = 3;
    out.user = synthesize_user(out.actor, out.groups, u).user;
    return out;
  }();
  return g;
}

// The recording turned by `degrees` about the vertical axis and moved by (dx, dy).
Recording turned(const Recording& r, double degrees, double dx, double dy) {
  Recording out(r.layout(), r.rate_hz());
  const double a = degrees * std::numbers::pi / 180.0;
  for (std::size_t f = 0; f < r.frame_count(); ++f) {
    std::vector<Vec3f> p(r.marker_count());
    std::vector<bool> v(r.marker_count());
    for (std::size_t m = 0; m < r.marker_count(); ++m) {
      const Vec3f& q = r.position(f, m);
      p[m] = Vec3f(static_cast<float>(std::cos(a) * q.x() - std::sin(a) * q.y() + dx),
                   static_cast<float>(std::sin(a) * q.x() + std::cos(a) * q.y() + dy), q.z());
      v[m] = r.valid(f, m);
    }
    out.append_frame(p, v);
  }
  return out;
}

// The recording with every marker invalid in frames [first, last).
Recording blanked(const Recording& r, std::size_t first, std::size_t last) {
  Recording out(r.layout(), r.rate_hz());
  for (std::size_t f = 0; f < r.frame_count(); ++f) {
    std::vector<Vec3f> p(r.marker_count());
    std::vector<bool> v(r.marker_count());
    for (std::size_t m = 0; m < r.marker_count(); ++m) {
      p[m] = r.position(f, m);
      v[m] = r.valid(f, m) && (f < first || f >= last);
    }
    out.append_frame(p, v);
  }
  return out;
}

TEST(StripFrames, AreEvenlySpacedFromTheFirstFrameToTheLast) {
  EXPECT_EQ(strip_frames(61, 5), (std::vector<std::size_t>{0, 15, 30, 45, 60}));
  EXPECT_EQ(strip_frames(10, 1), (std::vector<std::size_t>{4}));
  EXPECT_EQ(strip_frames(4, 4), (std::vector<std::size_t>{0, 1, 2, 3}));
  const std::vector<std::size_t> eight = strip_frames(100, 8);
  ASSERT_EQ(eight.size(), 8u);
  EXPECT_EQ(eight.front(), 0u);
  EXPECT_EQ(eight.back(), 99u);
  for (std::size_t i = 1; i < eight.size(); ++i)
    EXPECT_NEAR(static_cast<double>(eight[i] - eight[i - 1]), 99.0 / 7.0, 1.0);
}

TEST(RenderStrip, TheUserRowShowsTheUserAndTheActorRowTheActorFrameTheStepOutput) {
  const Generated& g = generated();
  StripParams params;
  params.frames = 6;
  const Strip strip = render_strip(g.tables, g.user, "synthetic user 3", params);
  ASSERT_EQ(strip.columns.size(), 6u);
  EXPECT_EQ(strip.frames, g.user.frame_count());  // already at the tables' rate
  EXPECT_EQ(strip.canvas.width(), 64 + 6 * params.column_width + 16);
  const std::vector<std::size_t> frames = strip_frames(strip.frames, 6);
  const picture::StickModel actor_model = picture::StickModel::for_actor(g.tables);
  const picture::StickModel user_model = picture::StickModel::for_layout(g.user.layout());
  std::size_t valid_columns = 0;
  for (std::size_t i = 0; i < strip.columns.size(); ++i) {
    const StripColumn& c = strip.columns[i];
    EXPECT_EQ(c.frame, frames[i]);
    EXPECT_DOUBLE_EQ(c.time_s, static_cast<double>(frames[i]) / kRateHz);
    // The user as recorded at that frame, in the user's colour, and nothing of the actor's.
    EXPECT_EQ(c.user.joints, user_model.pose(g.user, c.frame).joints);
    EXPECT_GT(count_in(strip.canvas, c.user_panel, colour::kUser), 200u) << "column " << i;
    EXPECT_EQ(count_in(strip.canvas, c.user_panel, colour::kActor), 0u) << "column " << i;
    EXPECT_EQ(count_in(strip.canvas, c.actor_panel, colour::kUser), 0u) << "column " << i;
    if (!c.pose_valid) continue;
    ++valid_columns;
    ASSERT_TRUE(c.actor_drawn);
    // The actor frame drawn is the step's output for this frame.
    EXPECT_EQ(c.actor.joints, picture::actor_pose(g.tables, actor_model, c.output.motion, c.output.actor_frame).joints);
    EXPECT_GT(count_in(strip.canvas, c.actor_panel, colour::kActor), 200u) << "column " << i;
  }
  // A synthetic user imitating the actor gets a pose in every column.
  EXPECT_EQ(valid_columns, 6u);
  // The actor is seen from the side of the punch: the right fist drives forward (+Y, the
  // way the actor faces, azimuth 90) and in towards the centre line, so the motion's
  // axis lies between forward and across (measured 44 deg), not along the shoulders
  // (0 deg, the body's widest); the actor faces right.
  EXPECT_GT(std::cos((strip.actor_azimuth_deg - 90.0) * std::numbers::pi / 180.0), 0.6) << strip.actor_azimuth_deg;
  EXPECT_TRUE(strip.user_turned_by_facing);
}

TEST(RenderStrip, BothRowsShareOneHeightScaleWithTheFloorDrawn) {
  const Generated& g = generated();
  StripParams params;
  params.frames = 4;
  const Strip strip = render_strip(g.tables, g.user, "synthetic user 3", params);
  ASSERT_GT(strip.pixels_per_mm, 0.0);
  const StripColumn& first = strip.columns.front();
  const picture::ViewTransform user0 = picture::view_transform(first.user_view, first.user_panel);
  const picture::ViewTransform actor0 = picture::view_transform(first.actor_view, first.actor_panel);
  for (const StripColumn& c : strip.columns) {
    for (const auto& [view, panel, reference] :
         {std::tuple{c.user_view, c.user_panel, user0}, std::tuple{c.actor_view, c.actor_panel, actor0}}) {
      const picture::ViewTransform t = picture::view_transform(view, panel);
      EXPECT_DOUBLE_EQ(t.pixels_per_mm, strip.pixels_per_mm);
      // The floor at the same pixel row in every panel of a row.
      EXPECT_NEAR(t.y_of_height(0.0), reference.y_of_height(0.0), 1e-9);
      EXPECT_NEAR(view.v_max - view.v_min, first.user_view.v_max - first.user_view.v_min, 1e-9);
      EXPECT_NEAR(view.h_max - view.h_min, first.user_view.h_max - first.user_view.h_min, 1e-9);
      // The floor line is drawn (grey, not background) near the panel's left edge.
      const int floor_row = static_cast<int>(std::floor(t.y_of_height(0.0)));
      EXPECT_NE(strip.canvas.at(panel.x + 3, floor_row), colour::kBackground);
    }
  }
  // A height in mm is the same number of pixels above the floor in both rows: the
  // transforms differ only by the row's offset.
  EXPECT_NEAR((user0.y_of_height(0.0) - user0.y_of_height(1000.0)),
              (actor0.y_of_height(0.0) - actor0.y_of_height(1000.0)), 1e-9);
  EXPECT_NEAR(user0.y_of_height(0.0) - user0.y_of_height(1000.0), 1000.0 * strip.pixels_per_mm, 1e-9);
}

TEST(RenderStrip, TheUserIsSeenFromTheSameSideOfTheirBodyWhicheverWayTheyFaceOrStand) {
  const Generated& g = generated();
  StripParams params;
  params.frames = 5;
  const Strip straight = render_strip(g.tables, g.user, "user", params);
  const Strip rotated = render_strip(g.tables, turned(g.user, 90.0, 1500.0, -700.0), "user turned", params);
  EXPECT_TRUE(rotated.user_turned_by_facing);
  // The actor's view does not depend on the user; the user's turns with the user.
  EXPECT_NEAR(rotated.actor_azimuth_deg, straight.actor_azimuth_deg, 1e-9);
  EXPECT_NEAR(std::remainder(rotated.user_azimuth_deg - straight.user_azimuth_deg - 90.0, 360.0), 0.0, 0.5);
  // Every joint lands at the same horizontal place relative to the pelvis, and the
  // same height: the same picture of the body.
  const picture::StickModel model = picture::StickModel::for_layout(g.user.layout());
  const auto pelvis = static_cast<std::size_t>(model.group_index("pelvis"));
  for (std::size_t i = 0; i < straight.columns.size(); ++i) {
    const picture::StickBody& a = straight.columns[i].user;
    const picture::StickBody& b = rotated.columns[i].user;
    for (std::size_t j = 0; j < a.joints.size(); ++j) {
      if (!std::isfinite(a.joints[j][0])) continue;
      const double ha = picture::view_h(a.joints[j], straight.user_azimuth_deg) -
                        picture::view_h(a.joints[pelvis], straight.user_azimuth_deg);
      const double hb = picture::view_h(b.joints[j], rotated.user_azimuth_deg) -
                        picture::view_h(b.joints[pelvis], rotated.user_azimuth_deg);
      EXPECT_NEAR(ha, hb, 5.0) << "column " << i << " joint " << j;  // mm; the facing mean moves a little
      EXPECT_NEAR(a.joints[j][2], b.joints[j][2], 1e-3);
    }
  }
}

TEST(RenderStrip, FramesWithoutAPoseAreGreyedWhenHeldAndMarkedWhenThereIsNone) {
  const Generated& g = generated();
  const std::size_t n = g.user.frame_count();
  // No marker at all in the first 5 frames (nothing shown yet) and in the middle third
  // (the step holds the frame it showed before).
  const Recording user = blanked(blanked(g.user, 0, 5), n / 3, 2 * n / 3);
  StripParams params;
  params.frames = 3;  // frames 0, the middle, the last
  const Strip strip = render_strip(g.tables, user, "blanked user", params);
  ASSERT_EQ(strip.columns.size(), 3u);
  const StripColumn& none = strip.columns[0];
  EXPECT_FALSE(none.pose_valid);
  EXPECT_FALSE(none.actor_drawn);
  EXPECT_EQ(count_in(strip.canvas, none.actor_panel, colour::kActor), 0u);
  EXPECT_GT(
      reddish_in(strip.canvas, none.actor_panel.x, none.actor_panel.y, none.actor_panel.width, none.actor_panel.height),
      20u)
      << "the words 'no pose' in the panel";
  const StripColumn& held = strip.columns[1];
  EXPECT_FALSE(held.pose_valid);
  EXPECT_TRUE(held.actor_drawn);
  EXPECT_NE(held.output.flags & kPoseNoInput, 0);
  EXPECT_EQ(count_in(strip.canvas, held.actor_panel, colour::kActor), 0u);
  EXPECT_GT(count_in(strip.canvas, held.actor_panel, kHeldPoseColour), 200u);
  EXPECT_GT(reddish_in(strip.canvas, held.actor_panel.x, held.actor_panel.y + held.actor_panel.height,
                       held.actor_panel.width, 60),
            10u)
      << "the label 'no pose, held' under the panel";
  EXPECT_TRUE(strip.columns[2].pose_valid);
  EXPECT_GT(count_in(strip.canvas, strip.columns[2].actor_panel, colour::kActor), 200u);
}

TEST(RenderStrip, RefusesBadParametersByName) {
  const Generated& g = generated();
  StripParams params;
  for (std::size_t k : {std::size_t{0}, kMaxStripFrames + 1}) {
    params.frames = k;
    try {
      render_strip(g.tables, g.user, "u.trc", params);
      ADD_FAILURE() << "K = " << k << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--frames " + std::to_string(k) + ": must be 1..32"), std::string::npos)
          << e.what();
    }
  }
  // More frames than the recording has.
  params.frames = 6;
  const Recording short_user = slice_frames(g.user, 0, 4);
  try {
    render_strip(g.tables, short_user, "short.trc", params);
    ADD_FAILURE() << "6 of 4 frames accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("must be 1..4 (short.trc has 4 frames"), std::string::npos) << e.what();
  }
  // A recording without one of the tables' user markers.
  std::vector<std::string> labels = g.user.layout().labels;
  const std::string missing = g.tables.user_markers.front();
  labels.erase(std::find(labels.begin(), labels.end(), missing));
  params.frames = 4;
  try {
    render_strip(g.tables, select_markers(g.user, labels), "fewer.trc", params);
    ADD_FAILURE() << "a recording without " << missing << " accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fewer.trc: no marker '" + missing + "'"), std::string::npos) << e.what();
  }
  params.font_path = "/nonexistent/font.ttf";
  EXPECT_THROW(render_strip(g.tables, g.user, "u.trc", params), std::runtime_error);
}

}  // namespace
}  // namespace kata::cli
