#include "tools/eval/render_strip.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>

#include "engine/core/resample.hpp"

namespace kata::cli {

namespace {

using picture::Canvas;
using picture::Panel;
using picture::StickBody;
using picture::StickModel;
using picture::View;
namespace colour = picture::colour;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kGridStepMm = 500.0;

bool finite_point(const std::array<double, 3>& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// The pixel layout of the strip.
struct Layout {
  int left = 64, right = 16;
  int title_baseline = 30, subtitle_baseline = 50;
  int user_header_baseline = 78, user_top = 88;
  int label_line = 16;
  int user_labels = 2, actor_labels = 3;
  int row_height = 300, column_width = 190;
  int user_bottom() const { return user_top + row_height; }
  int actor_header_baseline() const { return user_bottom() + user_labels * label_line + 30; }
  int actor_top() const { return actor_header_baseline() + 10; }
  int actor_bottom() const { return actor_top() + row_height; }
  int footer_baseline() const { return actor_bottom() + actor_labels * label_line + 24; }
  int height() const { return footer_baseline() + 12; }
  int width(std::size_t columns) const { return left + static_cast<int>(columns) * column_width + right; }
  Panel panel(std::size_t column, int top) const {
    return Panel{left + static_cast<int>(column) * column_width, top, column_width, row_height};
  }
};

struct Extent {
  double h0 = INFINITY, h1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
  void take(const std::array<double, 3>& p, double azimuth_deg) {
    if (!finite_point(p)) return;
    const double h = picture::view_h(p, azimuth_deg);
    h0 = std::min(h0, h);
    h1 = std::max(h1, h);
    v0 = std::min(v0, p[2]);
    v1 = std::max(v1, p[2]);
  }
  void take(const StickBody& b, double azimuth_deg) {
    for (const auto& p : b.joints) take(p, azimuth_deg);
    for (const auto& p : b.markers) take(p, azimuth_deg);
  }
  bool empty() const { return !(h0 <= h1); }
};

// Where a panel centres its body: the pelvis, else the middle of the body's extent.
double body_centre_h(const StickBody& body, std::ptrdiff_t pelvis, double azimuth_deg) {
  if (pelvis >= 0 && static_cast<std::size_t>(pelvis) < body.joints.size() &&
      finite_point(body.joints[static_cast<std::size_t>(pelvis)])) {
    return picture::view_h(body.joints[static_cast<std::size_t>(pelvis)], azimuth_deg);
  }
  Extent e;
  e.take(body, azimuth_deg);
  return e.empty() ? 0.0 : 0.5 * (e.h0 + e.h1);
}

double group_z(const StickBody& body, std::ptrdiff_t group) {
  if (group < 0 || static_cast<std::size_t>(group) >= body.joints.size()) return kNaN;
  const auto& p = body.joints[static_cast<std::size_t>(group)];
  return finite_point(p) ? p[2] : kNaN;
}

double nan_max(double a, double b) {
  if (!std::isfinite(a)) return b;
  if (!std::isfinite(b)) return a;
  return std::max(a, b);
}

std::string format(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// Text of at most `width` pixels: cut with an ellipsis when longer.
std::string fit_text(picture::TextRenderer& text, std::string s, int size, double width) {
  if (text.width(s, size) <= width) return s;
  while (!s.empty() && text.width(s + "...", size) > width) s.pop_back();
  return s + "...";
}

}  // namespace

std::vector<std::size_t> strip_frames(std::size_t frames, std::size_t k) {
  std::vector<std::size_t> out;
  if (frames == 0 || k == 0) return out;
  if (k == 1) return {(frames - 1) / 2};
  for (std::size_t i = 0; i < k; ++i) {
    out.push_back(static_cast<std::size_t>(
        std::llround(static_cast<double>(i) * static_cast<double>(frames - 1) / static_cast<double>(k - 1))));
  }
  return out;
}

Strip render_strip(const Tables& tables, const Recording& recording, const std::string& name,
                   const StripParams& params) {
  EvalPlay play;
  play.name = name;
  play.recording = prepare_play(tables, recording, name);  // names a missing user marker
  const std::size_t n = play.recording.frame_count();
  const std::size_t k_max = std::min(kMaxStripFrames, n);
  if (params.frames < 1 || params.frames > k_max) {
    throw std::invalid_argument("--frames " + std::to_string(params.frames) + ": must be 1.." + std::to_string(k_max) +
                                " (" + name + " has " + std::to_string(n) + " frames at the tables' " +
                                format("%g", tables.rate_hz) + " Hz; at most " + std::to_string(kMaxStripFrames) + ")");
  }
  if (params.column_width < 40 || params.row_height < 80) throw std::invalid_argument("strip cells too small to draw");
  StickModel user_model = [&] {
    try {
      return StickModel::for_layout(recording.layout());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(name + ": cannot draw the user: " + e.what());
    }
  }();
  const StickModel actor_model = StickModel::for_actor(tables);
  picture::TextRenderer text(params.font_path);
  // The user as recorded, every marker, at the tables' rate (the frames the step saw).
  const Recording shown = recording.rate_hz() == tables.rate_hz ? recording : resample(recording, tables.rate_hz);

  const StepOutputs run = run_selected_step(tables, {play}, params.step);

  Strip strip;
  strip.frames = n;
  strip.body_size_mm = run.body_size_mm;
  strip.coordinate_scale = run.coordinate_scale;

  // Every frame's bodies: the user's as recorded, the actor's the step shows.
  const std::size_t drawable = std::min(n, shown.frame_count());
  std::vector<StickBody> user_bodies(drawable);
  for (std::size_t f = 0; f < drawable; ++f) user_bodies[f] = user_model.pose(shown, f);
  const auto actor_of = [&](const PoseOutput& o) -> std::optional<StickBody> {
    if (o.motion >= tables.motions.size() || o.actor_frame >= tables.motions[o.motion].actor_frames)
      return std::nullopt;
    return picture::actor_pose(tables, actor_model, o.motion, o.actor_frame);
  };
  std::vector<StickBody> actor_shown;  // valid outputs only
  std::set<std::size_t> motions_shown;
  for (const PoseOutput& o : run.outputs) {
    if ((o.flags & kPoseValid) == 0) continue;
    if (auto body = actor_of(o)) {
      actor_shown.push_back(std::move(*body));
      motions_shown.insert(o.motion);
    }
  }

  // The side the actor is seen from: across the way every frame of the motions shown
  // moves most, turned so that the actor faces right.
  std::vector<StickBody> actor_motion;
  for (const std::size_t m : motions_shown) {
    for (std::uint32_t f = 0; f < tables.motions[m].actor_frames; ++f)
      actor_motion.push_back(picture::actor_pose(tables, actor_model, m, f));
  }
  strip.actor_azimuth_deg =
      picture::motion_azimuth_deg(actor_motion).value_or(picture::widest_azimuth_deg(actor_motion));
  const std::optional<double> actor_facing = actor_model.facing_azimuth_deg(actor_motion);
  const auto face_right = [](double azimuth, std::optional<double> facing) {
    if (facing && std::cos((*facing - azimuth) * std::numbers::pi / 180.0) < 0) azimuth += 180.0;
    return std::remainder(azimuth, 360.0);
  };
  strip.actor_azimuth_deg = face_right(strip.actor_azimuth_deg, actor_facing);
  const std::optional<double> user_facing = user_model.facing_azimuth_deg(user_bodies);
  if (actor_facing && user_facing) {
    strip.user_azimuth_deg = std::remainder(strip.actor_azimuth_deg + (*user_facing - *actor_facing), 360.0);
    strip.user_turned_by_facing = true;
  } else {
    strip.user_azimuth_deg = face_right(
        picture::motion_azimuth_deg(user_bodies).value_or(picture::widest_azimuth_deg(user_bodies)), user_facing);
  }

  // The group that rises most in the actor frames shown, and its peaks.
  double best_range = -1.0;
  for (const std::string& group : actor_model.group_names()) {
    const std::ptrdiff_t ua = user_model.group_index(group), aa = actor_model.group_index(group);
    if (ua < 0 || aa < 0) continue;
    double lo = INFINITY, hi = -INFINITY;
    for (const StickBody& b : actor_shown) {
      const double z = group_z(b, aa);
      if (!std::isfinite(z)) continue;
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
    if (hi - lo > best_range) {
      best_range = hi - lo;
      strip.rising_group = group;
    }
  }
  const std::ptrdiff_t user_group = user_model.group_index(strip.rising_group);
  const std::ptrdiff_t actor_group = actor_model.group_index(strip.rising_group);
  strip.user_group_peak_mm = kNaN;
  strip.actor_group_peak_mm = kNaN;
  for (const StickBody& b : user_bodies)
    strip.user_group_peak_mm = nan_max(strip.user_group_peak_mm, group_z(b, user_group));
  for (const StickBody& b : actor_shown)
    strip.actor_group_peak_mm = nan_max(strip.actor_group_peak_mm, group_z(b, actor_group));

  // The columns.
  for (const std::size_t f : strip_frames(n, params.frames)) {
    StripColumn c;
    c.frame = f;
    c.time_s = static_cast<double>(f) / tables.rate_hz;
    c.recording_frame = static_cast<std::size_t>(std::llround(c.time_s * recording.rate_hz()));
    c.output = run.outputs[f];
    c.pose_valid = (c.output.flags & kPoseValid) != 0;
    if (f < drawable) c.user = user_bodies[f];
    if (auto body = actor_of(c.output)) {
      c.actor = std::move(*body);
      c.actor_drawn = true;
    }
    c.user_group_z_mm = group_z(c.user, user_group);
    c.actor_group_z_mm = c.actor_drawn ? group_z(c.actor, actor_group) : kNaN;
    strip.columns.push_back(std::move(c));
  }

  // One extent for every panel of both rows: the widest body about its centre, the
  // heights of all of them (and the floor), so that one scale serves both rows.
  const std::ptrdiff_t user_pelvis = user_model.group_index("pelvis"), actor_pelvis = actor_model.group_index("pelvis");
  double half_width = 0.0, v0 = 0.0, v1 = -INFINITY;
  const auto measure = [&](const StickBody& b, double azimuth, std::ptrdiff_t pelvis) {
    Extent e;
    e.take(b, azimuth);
    if (e.empty()) return;
    const double centre = body_centre_h(b, pelvis, azimuth);
    half_width = std::max({half_width, centre - e.h0, e.h1 - centre});
    v0 = std::min(v0, e.v0);
    v1 = std::max(v1, e.v1);
  };
  for (const StripColumn& c : strip.columns) {
    measure(c.user, strip.user_azimuth_deg, user_pelvis);
    if (c.actor_drawn) measure(c.actor, strip.actor_azimuth_deg, actor_pelvis);
  }
  if (!(v1 > v0)) v1 = v0 + 2000.0;  // nothing valid: an empty panel of 2 m
  half_width = std::max(half_width, 100.0);
  const double margin = 0.05 * std::max(2 * half_width, v1 - v0);
  const auto view_for = [&](const StickBody& b, double azimuth, std::ptrdiff_t pelvis) {
    const double centre = body_centre_h(b, pelvis, azimuth);
    return View{azimuth, centre - half_width - margin, centre + half_width + margin, v0 - margin, v1 + margin};
  };

  Layout layout;
  layout.column_width = params.column_width;
  // Rows no taller than the bodies need at the scale the column width allows.
  const double view_w = 2 * (half_width + margin), view_h = (v1 - v0) + 2 * margin;
  layout.row_height =
      std::clamp(static_cast<int>(std::ceil(view_h * params.column_width / view_w)) + 2, 80, params.row_height);
  const std::size_t k = strip.columns.size();
  strip.canvas = Canvas(layout.width(k), layout.height());
  Canvas& canvas = strip.canvas;

  const std::string title =
      params.title.empty() ? "kata render: " + std::filesystem::path(name).filename().string() : params.title;
  text.draw(canvas, layout.left, layout.title_baseline, fit_text(text, title, 18, canvas.width() - layout.left - 8), 18,
            colour::kInk);
  std::string subtitle = std::string(to_string(params.step.selected.recogniser.kind)) + " recogniser, " +
                         std::string(to_string(params.step.selected.retriever.kind)) + " retrieval; ";
  subtitle += std::isfinite(run.body_size_mm)
                  ? "body-size measure " + format("%.0f", run.body_size_mm) +
                        " mm (the sum of the size pairs' lengths, first second), coordinates x " +
                        format("%.3f", run.coordinate_scale)
                  : "coordinates x " + format("%.3f", run.coordinate_scale) +
                        (params.step.coordinate_scale > 0 ? " (--scale)" : " (calibration failed)");
  text.draw(canvas, layout.left, layout.subtitle_baseline,
            fit_text(text, subtitle, 12, canvas.width() - layout.left - 8), 12, colour::kInk);
  text.draw(canvas, layout.left, layout.user_header_baseline,
            fit_text(text, "the user's own motion, as recorded", 14, canvas.width() - layout.left - 8), 14,
            colour::kUser);
  text.draw(canvas, layout.left, layout.actor_header_baseline(),
            fit_text(text, "the actor frame kata shows for each of those frames", 14, canvas.width() - layout.left - 8),
            14, colour::kActor);

  // The height grid of a row: every 500 mm above the floor, labelled on the left.
  const auto grid = [&](int top) {
    const View any{0.0, -half_width - margin, half_width + margin, v0 - margin, v1 + margin};
    const picture::ViewTransform t = picture::view_transform(any, layout.panel(0, top));
    strip.pixels_per_mm = t.pixels_per_mm;
    for (double z = 0.0; z <= v1 + margin; z += kGridStepMm) {
      const double y = t.y_of_height(z);
      if (y < top || y > top + layout.row_height) continue;
      canvas.line(layout.left, y, canvas.width() - layout.right, y, z == 0.0 ? 1.5 : 1.0, colour::kGrid);
      const std::string label = z == 0.0 ? "floor" : format("%.0f mm", z);
      text.draw(canvas, layout.left - 6 - text.width(label, 10), y + 3, label, 10, colour::kInk);
    }
  };
  grid(layout.user_top);
  grid(layout.actor_top());

  for (std::size_t i = 0; i < k; ++i) {
    StripColumn& c = strip.columns[i];
    c.user_panel = layout.panel(i, layout.user_top);
    c.actor_panel = layout.panel(i, layout.actor_top());
    c.user_view = view_for(c.user, strip.user_azimuth_deg, user_pelvis);
    picture::draw_body(canvas, c.user, c.user_view, c.user_panel, colour::kUser);
    const double label_x = c.user_panel.x + 6, label_width = layout.column_width - 10;
    int y = layout.user_bottom() + layout.label_line;
    text.draw(canvas, label_x, y, fit_text(text, "t " + format("%.2f", c.time_s) + " s", 12, label_width), 12,
              colour::kInk);
    y += layout.label_line;
    text.draw(canvas, label_x, y,
              fit_text(text, "recording frame " + std::to_string(c.recording_frame), 11, label_width), 11,
              colour::kInk);

    y = layout.actor_bottom() + layout.label_line;
    if (c.actor_drawn) {
      c.actor_view = view_for(c.actor, strip.actor_azimuth_deg, actor_pelvis);
      picture::draw_body(canvas, c.actor, c.actor_view, c.actor_panel, c.pose_valid ? colour::kActor : kHeldPoseColour);
      const MotionTable& motion = tables.motions[c.output.motion];
      std::string what = motion.name;
      if (c.output.primitive < motion.primitives.size()) {
        // A rest frame reports the primitive that comes next (docs/method.md section 7).
        what += ((c.output.flags & kPoseRest) != 0 ? " / rest before " : " / ") +
                motion.primitives[c.output.primitive].name;
      }
      text.draw(canvas, label_x, y, fit_text(text, what, 12, label_width), 12, colour::kInk);
      y += layout.label_line;
      text.draw(canvas, label_x, y,
                fit_text(text, "actor frame " + std::to_string(c.output.actor_frame), 11, label_width), 11,
                colour::kInk);
      y += layout.label_line;
      if (!c.pose_valid) {
        text.draw(canvas, label_x, y, fit_text(text, "no pose, held", 11, label_width), 11, colour::kWarning);
      } else if ((c.output.flags & kPoseDegraded) != 0) {
        text.draw(canvas, label_x, y, fit_text(text, "degraded (occlusion)", 11, label_width), 11, colour::kWarning);
      }
    } else {
      const std::string none = "no pose";
      text.draw(canvas, c.actor_panel.x + (c.actor_panel.width - text.width(none, 14)) / 2.0,
                c.actor_panel.y + c.actor_panel.height / 2.0, none, 14, colour::kWarning);
    }
  }
  const std::string footer =
      "One scale in both rows (grid every 500 mm above the floor). Actor seen from azimuth " +
      format("%.0f", strip.actor_azimuth_deg) + " deg, the user from " + format("%.0f", strip.user_azimuth_deg) +
      " deg" +
      (strip.user_turned_by_facing ? " (the same side of the body: turned by the facing difference)."
                                   : " (the way the user moves most).");
  text.draw(canvas, layout.left, layout.footer_baseline(), fit_text(text, footer, 11, canvas.width() - layout.left - 8),
            11, colour::kInk);
  return strip;
}

}  // namespace kata::cli
