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

Projected project(const std::array<double, 3>& p, double azimuth_deg) {
  const double a = azimuth_deg * std::numbers::pi / 180.0;
  return {p[0] * std::cos(a) + p[1] * std::sin(a), p[2]};
}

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
  const auto index = [this](const char* name) -> std::ptrdiff_t {
    const auto it = std::find(names_.begin(), names_.end(), name);
    return it == names_.end() ? -1 : it - names_.begin();
  };
  for (const GroupSegment& s : group_segment_tree()) {
    const std::ptrdiff_t a = index(s.parent), b = index(s.child);
    if (a >= 0 && b >= 0) bones_.emplace_back(static_cast<std::size_t>(a), static_cast<std::size_t>(b));
  }
  head_ = index("head");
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
    body.joints[g] = n == 0 ? std::array<double, 3>{kNaN, kNaN, kNaN}
                            : std::array<double, 3>{sum[0] / n, sum[1] / n, sum[2] / n};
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

double widest_azimuth_deg(const std::vector<StickBody>& bodies) {
  // The principal axis of the joints' ground positions (2x2 covariance).
  double n = 0, mx = 0, my = 0;
  for (const StickBody& b : bodies) {
    for (const auto& p : b.joints) {
      if (!valid_point(p)) continue;
      n += 1;
      mx += p[0];
      my += p[1];
    }
  }
  if (n < 2) return 0.0;
  mx /= n;
  my /= n;
  double sxx = 0, syy = 0, sxy = 0;
  for (const StickBody& b : bodies) {
    for (const auto& p : b.joints) {
      if (!valid_point(p)) continue;
      sxx += (p[0] - mx) * (p[0] - mx);
      syy += (p[1] - my) * (p[1] - my);
      sxy += (p[0] - mx) * (p[1] - my);
    }
  }
  return 0.5 * std::atan2(2 * sxy, sxx - syy) * 180.0 / std::numbers::pi;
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

void draw_body(Canvas& canvas, const StickBody& body, const View& view, const Panel& panel, Rgb colour) {
  const double hw = view.h_max - view.h_min, vh = view.v_max - view.v_min;
  if (!(hw > 0) || !(vh > 0) || panel.width <= 0 || panel.height <= 0) return;
  const double scale = std::min(panel.width / hw, panel.height / vh);  // pixels per mm
  const double ox = panel.x + (panel.width - hw * scale) / 2.0;
  const double oy = panel.y + (panel.height - vh * scale) / 2.0;
  const auto to_px = [&](const std::array<double, 3>& p) {
    const Projected q = project(p, view.azimuth_deg);
    return std::pair<double, double>{ox + (q.h - view.h_min) * scale, oy + (view.v_max - q.v) * scale};
  };
  canvas.clip(panel.x, panel.y, panel.width, panel.height);
  const double bone_width = std::max(2.0, 35.0 * scale);  // about a limb's thickness, 35 mm
  if (view.v_min <= 0.0 && view.v_max >= 0.0) {
    const double floor_y = oy + view.v_max * scale;
    canvas.line(ox, floor_y, ox + hw * scale, floor_y, 1.0, colour::kGrid);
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
