#include "tools/picture/stick_figure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "engine/method/marker_groups.hpp"

namespace kata::picture {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool valid_point(const std::array<double, 3>& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

struct Projected {
  double h, v;
};

Projected project(const std::array<double, 3>& p, double azimuth_deg) { return {view_h(p, azimuth_deg), p[2]}; }

}  // namespace

StickModel::StickModel(std::vector<std::string> group_names, std::vector<std::vector<std::size_t>> group_markers,
                       std::size_t marker_count)
    : names_(std::move(group_names)), members_(std::move(group_markers)), marker_count_(marker_count) {
  if (names_.size() != members_.size()) throw std::invalid_argument("stick model: one marker list per group needed");
  for (const auto& members : members_) {
    for (const std::size_t m : members) {
      if (m >= marker_count_)
        throw std::invalid_argument("stick model: marker " + std::to_string(m) + " of " +
                                    std::to_string(marker_count_));
    }
  }
  const auto index = [this](const char* name) { return group_index(name); };
  for (const GroupSegment& s : group_segment_tree()) {
    const std::ptrdiff_t a = index(s.parent), b = index(s.child);
    if (a >= 0 && b >= 0) bones_.emplace_back(static_cast<std::size_t>(a), static_cast<std::size_t>(b));
  }
  head_ = index("head");
}

std::ptrdiff_t StickModel::group_index(const std::string& name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  return it == names_.end() ? -1 : it - names_.begin();
}

std::optional<double> StickModel::facing_azimuth_deg(const std::vector<StickBody>& bodies) const {
  const std::pair<const char*, const char*> pairs[] = {{"left_upper_arm", "right_upper_arm"},
                                                       {"left_thigh", "right_thigh"}};
  double sx = 0, sy = 0;
  bool any = false;
  for (const StickBody& body : bodies) {
    for (const auto& [left_name, right_name] : pairs) {
      const std::ptrdiff_t l = group_index(left_name), r = group_index(right_name);
      if (l < 0 || r < 0 || static_cast<std::size_t>(std::max(l, r)) >= body.joints.size()) continue;
      const auto& left = body.joints[static_cast<std::size_t>(l)];
      const auto& right = body.joints[static_cast<std::size_t>(r)];
      if (!valid_point(left) || !valid_point(right)) continue;
      // forward = (left - right) x (0, 0, 1) = (dy, -dx, 0), as a unit vector
      const double fx = left[1] - right[1], fy = -(left[0] - right[0]);
      const double n = std::hypot(fx, fy);
      if (!(n > 1e-9)) continue;
      sx += fx / n;
      sy += fy / n;
      any = true;
    }
  }
  if (!any || !(std::hypot(sx, sy) > 1e-9)) return std::nullopt;
  return std::atan2(sy, sx) * 180.0 / std::numbers::pi;
}

StickModel StickModel::for_actor(const Tables& tables) {
  std::vector<std::vector<std::size_t>> members;
  for (const auto& group : tables.actor_group_markers) members.emplace_back(group.begin(), group.end());
  return StickModel(tables.actor_groups, std::move(members), tables.actor_markers.size());
}

StickModel StickModel::for_layout(const MarkerLayout& layout) {
  const std::optional<GroupSet> set = guess_group_set(layout);
  if (!set) {
    std::string first = layout.labels.empty() ? "no markers" : "labels " + layout.labels.front() + ", ...";
    throw std::invalid_argument("no built-in marker grouping fits this recording's layout (" + first + ")");
  }
  const ResolvedGroups groups = resolve_groups(*set, layout);
  return StickModel(groups.names, groups.markers, layout.count());
}

void StickModel::joints_of(StickBody& body) const {
  body.joints.resize(members_.size());
  for (std::size_t g = 0; g < members_.size(); ++g) {
    std::array<double, 3> sum{0, 0, 0};
    int n = 0;
    for (const std::size_t m : members_[g]) {
      if (!valid_point(body.markers[m])) continue;
      for (int k = 0; k < 3; ++k) sum[static_cast<std::size_t>(k)] += body.markers[m][static_cast<std::size_t>(k)];
      ++n;
    }
    body.joints[g] =
        n == 0 ? std::array<double, 3>{kNaN, kNaN, kNaN} : std::array<double, 3>{sum[0] / n, sum[1] / n, sum[2] / n};
  }
}

StickBody StickModel::from_points(const std::vector<std::array<double, 3>>& markers) const {
  StickBody body;
  body.markers = markers;
  body.bones = bones_;
  body.head = head_;
  joints_of(body);
  return body;
}

StickBody StickModel::pose(const float* xyz) const {
  StickBody body;
  pose_into(xyz, body);
  return body;
}

void StickModel::pose_into(const float* xyz, StickBody& body) const {
  body.markers.resize(marker_count_);
  for (std::size_t m = 0; m < marker_count_; ++m) body.markers[m] = {xyz[3 * m], xyz[3 * m + 1], xyz[3 * m + 2]};
  if (body.bones != bones_) body.bones = bones_;
  body.head = head_;
  joints_of(body);
}

StickBody StickModel::pose(const Recording& recording, std::size_t frame) const {
  if (recording.marker_count() != marker_count_)
    throw std::invalid_argument("stick model of " + std::to_string(marker_count_) + " markers given a recording of " +
                                std::to_string(recording.marker_count()));
  std::vector<std::array<double, 3>> markers(marker_count_);
  for (std::size_t m = 0; m < marker_count_; ++m) {
    const Vec3f& p = recording.position(frame, m);
    markers[m] = recording.valid(frame, m) ? std::array<double, 3>{p.x(), p.y(), p.z()}
                                           : std::array<double, 3>{kNaN, kNaN, kNaN};
  }
  return from_points(markers);
}

StickBody actor_pose(const Tables& tables, const StickModel& model, std::size_t motion, std::size_t frame) {
  if (motion >= tables.motions.size())
    throw std::out_of_range("motion " + std::to_string(motion) + " is not in the tables (" +
                            std::to_string(tables.motions.size()) + " motions)");
  const MotionTable& m = tables.motions[motion];
  if (frame >= m.actor_frames)
    throw std::out_of_range("actor frame " + std::to_string(frame) + " is beyond motion '" + m.name + "' (" +
                            std::to_string(m.actor_frames) + " frames)");
  return model.pose(m.actor_positions.data() + frame * tables.actor_markers.size() * 3);
}

namespace {
// The principal axis of 2-D points (their 2x2 covariance), degrees from +X; 0 for
// fewer than two points. The axis's sign is arbitrary.
double principal_axis_deg(const std::vector<std::array<double, 2>>& points) {
  if (points.size() < 2) return 0.0;
  double mx = 0, my = 0;
  for (const auto& p : points) {
    mx += p[0];
    my += p[1];
  }
  mx /= static_cast<double>(points.size());
  my /= static_cast<double>(points.size());
  double sxx = 0, syy = 0, sxy = 0;
  for (const auto& p : points) {
    sxx += (p[0] - mx) * (p[0] - mx);
    syy += (p[1] - my) * (p[1] - my);
    sxy += (p[0] - mx) * (p[1] - my);
  }
  return 0.5 * std::atan2(2 * sxy, sxx - syy) * 180.0 / std::numbers::pi;
}
}  // namespace

double widest_azimuth_deg(const std::vector<StickBody>& bodies) {
  std::vector<std::array<double, 2>> ground;
  for (const StickBody& b : bodies) {
    for (const auto& p : b.joints) {
      if (valid_point(p)) ground.push_back({p[0], p[1]});
    }
  }
  return principal_axis_deg(ground);
}

std::optional<double> motion_azimuth_deg(const std::vector<StickBody>& bodies) {
  std::size_t joints = 0;
  for (const StickBody& b : bodies) joints = std::max(joints, b.joints.size());
  std::vector<std::array<double, 2>> moves;
  double spread = 0.0;
  for (std::size_t j = 0; j < joints; ++j) {
    double mx = 0, my = 0;
    std::size_t n = 0;
    for (const StickBody& b : bodies) {
      if (j >= b.joints.size() || !valid_point(b.joints[j])) continue;
      mx += b.joints[j][0];
      my += b.joints[j][1];
      ++n;
    }
    if (n < 2) continue;
    mx /= static_cast<double>(n);
    my /= static_cast<double>(n);
    for (const StickBody& b : bodies) {
      if (j >= b.joints.size() || !valid_point(b.joints[j])) continue;
      moves.push_back({b.joints[j][0] - mx, b.joints[j][1] - my});
      spread = std::max(spread, std::hypot(moves.back()[0], moves.back()[1]));
    }
  }
  if (!(spread > 1.0)) return std::nullopt;  // nothing moves by as much as a millimetre
  return principal_axis_deg(moves);
}

View fit_view(const std::vector<StickBody>& bodies, double azimuth_deg) {
  View view;
  view.azimuth_deg = azimuth_deg;
  double h0 = INFINITY, h1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
  const auto take = [&](const std::array<double, 3>& p) {
    if (!valid_point(p)) return;
    const Projected q = project(p, azimuth_deg);
    h0 = std::min(h0, q.h);
    h1 = std::max(h1, q.h);
    v0 = std::min(v0, q.v);
    v1 = std::max(v1, q.v);
  };
  for (const StickBody& b : bodies) {
    for (const auto& p : b.joints) take(p);
    for (const auto& p : b.markers) take(p);
  }
  if (!(h0 <= h1)) return view;
  const double margin = 0.05 * std::max({h1 - h0, v1 - v0, 100.0});
  view.h_min = h0 - margin;
  view.h_max = h1 + margin;
  view.v_min = std::min(v0, 0.0) - margin;  // the floor stays in view
  view.v_max = v1 + margin;
  return view;
}

double view_h(const std::array<double, 3>& p, double azimuth_deg) {
  const double a = azimuth_deg * std::numbers::pi / 180.0;
  return p[0] * std::cos(a) + p[1] * std::sin(a);
}

double ViewTransform::x(const std::array<double, 3>& p) const {
  return x0 + (view_h(p, azimuth_deg) - h_min) * pixels_per_mm;
}

double ViewTransform::y_of_height(double z_mm) const { return y0 + (v_max - z_mm) * pixels_per_mm; }

ViewTransform view_transform(const View& view, const Panel& panel) {
  ViewTransform t;
  t.azimuth_deg = view.azimuth_deg;
  t.h_min = view.h_min;
  t.v_max = view.v_max;
  const double hw = view.h_max - view.h_min, vh = view.v_max - view.v_min;
  if (!(hw > 0) || !(vh > 0) || panel.width <= 0 || panel.height <= 0) return t;
  t.pixels_per_mm = std::min(panel.width / hw, panel.height / vh);
  t.x0 = panel.x + (panel.width - hw * t.pixels_per_mm) / 2.0;
  t.y0 = panel.y + (panel.height - vh * t.pixels_per_mm) / 2.0;
  return t;
}

void draw_body(Canvas& canvas, const StickBody& body, const View& view, const Panel& panel, Rgb colour) {
  const ViewTransform t = view_transform(view, panel);
  if (!(t.pixels_per_mm > 0)) return;
  const double scale = t.pixels_per_mm;
  const double hw = view.h_max - view.h_min;
  const auto to_px = [&](const std::array<double, 3>& p) {
    return std::pair<double, double>{t.x(p), t.y_of_height(p[2])};
  };
  canvas.clip(panel.x, panel.y, panel.width, panel.height);
  const double bone_width = std::max(2.0, 35.0 * scale);  // about a limb's thickness, 35 mm
  if (view.v_min <= 0.0 && view.v_max >= 0.0) {
    const double floor_y = t.y_of_height(0.0);
    canvas.line(t.x0, floor_y, t.x0 + hw * scale, floor_y, 1.0, colour::kGrid);
  }
  for (const auto& [a, b] : body.bones) {
    if (!valid_point(body.joints[a]) || !valid_point(body.joints[b])) continue;
    const auto [x0, y0] = to_px(body.joints[a]);
    const auto [x1, y1] = to_px(body.joints[b]);
    canvas.line(x0, y0, x1, y1, bone_width, colour);
  }
  for (const auto& p : body.joints) {
    if (!valid_point(p)) continue;
    const auto [x, y] = to_px(p);
    canvas.disc(x, y, bone_width * 0.7, colour);
  }
  if (body.head >= 0 && valid_point(body.joints[static_cast<std::size_t>(body.head)])) {
    const auto [x, y] = to_px(body.joints[static_cast<std::size_t>(body.head)]);
    canvas.disc(x, y, std::max(4.0, 110.0 * scale), colour);  // a head of about 22 cm
  }
  for (const auto& p : body.markers) {
    if (!valid_point(p)) continue;
    const auto [x, y] = to_px(p);
    canvas.disc(x, y, std::max(1.0, 0.2 * bone_width), colour::kInk);
  }
  canvas.unclip();
}

}  // namespace kata::picture
