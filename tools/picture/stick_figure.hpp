#pragma once
// Bodies as kata draws them: the centre of every marker group (the mean of its valid
// markers, engine/method/marker_groups.hpp) joined by the segment tree of the standard
// groups, the markers as small dots, the head as a disc. The actor's from the tables
// (what `kata display` shows for a received motion and frame), a user's from a
// recording (`kata render`'s top row). Drawn in an orthographic side view.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/tables/tables.hpp"
#include "tools/picture/canvas.hpp"

namespace kata::picture {

// One pose. Positions in mm, kata's axes (Z up); a NaN point is invalid (not drawn).
struct StickBody {
  std::vector<std::array<double, 3>> joints;               // group centres
  std::vector<std::pair<std::size_t, std::size_t>> bones;  // indices into joints
  std::vector<std::array<double, 3>> markers;
  std::ptrdiff_t head = -1;  // joint index of "head", or -1
};

// Which markers make which group, and the bones between groups.
class StickModel {
 public:
  StickModel(std::vector<std::string> group_names, std::vector<std::vector<std::size_t>> group_markers,
             std::size_t marker_count);
  // The actor's groups as the tables name them.
  static StickModel for_actor(const Tables& tables);
  // A recording's groups, from the built-in grouping that fits its labels best
  // (guess_group_set). Throws std::invalid_argument naming the layout when none fits.
  static StickModel for_layout(const MarkerLayout& layout);

  // xyz: marker_count x 3 floats (mm, NaN = invalid), as Tables' actor positions.
  StickBody pose(const float* xyz) const;
  // The same pose written into `body`, reusing its vectors: once `body` has held a pose
  // of this model, no allocation (the display draws one per packet).
  void pose_into(const float* xyz, StickBody& body) const;
  StickBody pose(const Recording& recording, std::size_t frame) const;
  std::size_t marker_count() const { return marker_count_; }
  const std::vector<std::string>& group_names() const { return names_; }
  // The joint index of the group called `name`, or -1.
  std::ptrdiff_t group_index(const std::string& name) const;
  // The markers of each group (indices into the pose's markers), the bones between
  // groups (indices into group_names) and the head group (-1: none): what a display
  // needs to draw the same figure itself (the web display's /actor.json).
  const std::vector<std::vector<std::size_t>>& group_markers() const { return members_; }
  const std::vector<std::pair<std::size_t, std::size_t>>& bones() const { return bones_; }
  std::ptrdiff_t head() const { return head_; }

  // The ground direction the bodies face (degrees from +X towards +Y): perpendicular to
  // the left-to-right line of the shoulders and of the thighs (the groups named
  // left_/right_upper_arm and left_/right_thigh), forward = (left - right) x up, the
  // circular mean over the bodies. nullopt when no body has such a pair valid.
  std::optional<double> facing_azimuth_deg(const std::vector<StickBody>& bodies) const;

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<std::size_t>> members_;
  std::vector<std::pair<std::size_t, std::size_t>> bones_;
  std::ptrdiff_t head_ = -1;
  std::size_t marker_count_;
  StickBody from_points(const std::vector<std::array<double, 3>>& markers) const;
  void joints_of(StickBody& body) const;  // group centres of body.markers
};

// The actor's pose at `frame` of motion `motion`. Throws std::out_of_range when either
// index is beyond the tables (a display must reject such a packet, not draw it).
StickBody actor_pose(const Tables& tables, const StickModel& model, std::size_t motion, std::size_t frame);

// The side view: the camera looks horizontally; the picture's horizontal axis is the
// ground direction at azimuth_deg from +X (towards +Y), its vertical axis is Z.
// [h_min, h_max] x [v_min, v_max] (mm) is the part of that plane a panel shows.
struct View {
  double azimuth_deg = 0.0;
  double h_min = -1000, h_max = 1000, v_min = 0, v_max = 2000;
};

// The azimuth whose horizontal axis has the largest spread of the bodies' joints (a
// kick or a punch is seen from the side), and a view that holds every valid point of
// every body with a 5 % margin. Bodies with no valid point are ignored; with none at
// all the default View.
double widest_azimuth_deg(const std::vector<StickBody>& bodies);
// The azimuth along which the joints move most: the principal axis of every joint's
// ground displacement from its own mean over the bodies (the frames of a motion), so
// that a punch or a front kick is seen from the side whatever the body's width.
// nullopt when no joint moves (fewer than two frames, or a still pose).
std::optional<double> motion_azimuth_deg(const std::vector<StickBody>& bodies);
View fit_view(const std::vector<StickBody>& bodies, double azimuth_deg);

struct Panel {
  int x = 0, y = 0, width = 0, height = 0;  // pixels
};

// Where draw_body puts a point of `view` in `panel`: the view scaled uniformly to fit
// (pixels_per_mm the same along both axes), centred. Panels of the same size showing
// views of the same extent share the scale, so heights compare across them.
struct ViewTransform {
  double azimuth_deg = 0.0;
  double pixels_per_mm = 0.0;  // 0: nothing fits (an empty view or panel)
  double x0 = 0.0, y0 = 0.0;   // the pixel of (h_min, v_max)
  double h_min = 0.0, v_max = 0.0;
  double x(const std::array<double, 3>& p) const;  // pixel column of a point (mm)
  double y_of_height(double z_mm) const;           // pixel row of a height (mm)
};
ViewTransform view_transform(const View& view, const Panel& panel);
// The point's horizontal coordinate (mm) in the view of azimuth_deg.
double view_h(const std::array<double, 3>& p, double azimuth_deg);

// Draws `body` into the panel: the view scaled uniformly to fit it, centred, with the
// floor (Z = 0) as a grey line when it is in view, nothing outside the panel. Bone
// width scales with the panel.
void draw_body(Canvas& canvas, const StickBody& body, const View& view, const Panel& panel, Rgb colour);

}  // namespace kata::picture
