#pragma once
// The strip `kata render` draws (the paper's Figures 6-8): K frames of a user's
// recording, evenly spaced, the user's own pose as recorded in the top row and the
// actor frame the run-time frame step shows for that frame in the bottom row. The step
// runs offline exactly as `kata eval` runs it (tools/eval/eval_run: the same label
// mapping and resampling, body-size calibration and recogniser/retriever options).
//
// Frame i of K (K > 1) is frame round(i (N - 1) / (K - 1)) of the N frames at the
// tables' rate; K = 1 takes the middle frame. Both rows share one vertical scale (mm,
// grid lines every 500 mm above the floor, Z = 0) and one horizontal extent per panel,
// each panel centred on its body's pelvis, so heights compare across rows and columns.
// The actor is seen from the side along which its motion moves most (motion_azimuth_deg
// over every frame of the motions shown, turned so that the actor faces right); the user
// from the same side of their own body: the actor's azimuth turned by the difference
// between the user's facing and the actor's (facing_azimuth_deg). A frame whose output
// is not a valid pose (kPoseValid unset) shows the frame the step holds, greyed and
// labelled "no pose, held", or only the words "no pose" when the step has shown nothing
// yet.
#include <cstddef>
#include <string>
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/runtime/pose_output.hpp"
#include "engine/tables/tables.hpp"
#include "tools/eval/eval_run.hpp"
#include "tools/picture/canvas.hpp"
#include "tools/picture/stick_figure.hpp"
#include "tools/picture/text.hpp"

namespace kata::cli {

inline constexpr std::size_t kMaxStripFrames = 32;

// The grey of a held (not valid) actor frame.
inline constexpr picture::Rgb kHeldPoseColour{190, 190, 190};

struct StripParams {
  std::size_t frames = 8;  // K, 1..kMaxStripFrames and at most the recording's frames
  EvalParams step;         // as kata eval's: recogniser, retrieval rule, --scale
  int column_width = 190;  // pixels
  int row_height = 300;    // pixels of each row's panels at most (less when the bodies are wide)
  std::string title;       // empty: "kata render: <name>"
  std::string font_path = picture::default_font_path();
};

struct StripColumn {
  std::size_t frame = 0;            // at the tables' rate
  std::size_t recording_frame = 0;  // the same instant at the recording's own rate
  double time_s = 0.0;
  PoseOutput output;
  bool pose_valid = false;         // output carries kPoseValid
  bool actor_drawn = false;        // an actor frame is drawn (valid, or held and greyed)
  picture::StickBody user, actor;  // world mm (actor empty when none is drawn)
  picture::Panel user_panel, actor_panel;
  picture::View user_view, actor_view;
  // Height (Z, mm) of the rising group's centre in this column (NaN: not drawn/invalid).
  double user_group_z_mm = 0.0, actor_group_z_mm = 0.0;
};

struct Strip {
  picture::Canvas canvas{1, 1};
  std::vector<StripColumn> columns;
  std::size_t frames = 0;  // N, of the recording at the tables' rate
  double actor_azimuth_deg = 0.0, user_azimuth_deg = 0.0;
  bool user_turned_by_facing = false;  // false: the user's own motion azimuth (no facing)
  double pixels_per_mm = 0.0;          // both rows
  // The group that rises most in the actor frames the step showed (the largest range of
  // its centre's height), among the groups both bodies have: the kicking foot of a kick.
  // Its highest centre over all N frames: the user's as recorded, the actor's shown.
  std::string rising_group;
  double user_group_peak_mm = 0.0, actor_group_peak_mm = 0.0;
  double body_size_mm = 0.0, coordinate_scale = 1.0;  // the step's calibration
};

// Throws std::invalid_argument, naming the problem: K out of range, a recording that
// lacks one of the tables' user markers (prepare_play's message, naming the marker) or
// whose layout no built-in grouping fits; std::runtime_error when the font cannot load.
Strip render_strip(const Tables& tables, const Recording& recording, const std::string& name,
                   const StripParams& params);

// The K frame indices of N, as above.
std::vector<std::size_t> strip_frames(std::size_t frames, std::size_t k);

}  // namespace kata::cli
