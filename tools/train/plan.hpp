#pragma once
// The training plan (`kata train PLAN.toml`): which recordings make which motion, and
// the training settings. Paths in the file are relative to the plan's folder (or to a
// data folder the caller names); they come out absolute.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/method/training.hpp"

namespace kata::cli {

struct PlanRecording {
  std::string file;
  std::string skeleton;                                       // ASF of an AMC file, else empty
  std::optional<std::pair<std::size_t, std::size_t>> frames;  // [first, last) at the file's own rate
};

struct PlanMotion {
  std::string name;
  PlanRecording actor;
  std::vector<PlanRecording> users;
};

struct Plan {
  std::string path;
  double rate_hz = 30.0;
  std::string align = "dtw";  // or "sync"
  std::vector<PlanMotion> motions;
  // The settings of its [segmentation], [objective], [alignment] and [regression]
  // tables over the defaults; align and groups (params.user_groups) already applied.
  TrainingParams params;
};

// One training setting a plan may set: `[table] key = value`. The one list that the
// plan reader, `kata train --help` and the docs check use (plan_settings()).
struct PlanSetting {
  const char* table;  // "segmentation", "objective", "alignment", "regression"
  const char* key;
  const char* unit;  // "s", "mm/s", "frames", "" (a ratio or a count)
  double min, max;   // inclusive range
  bool integer;      // whole numbers only
  bool odd;          // odd whole numbers only (moving-average windows)
  const char* what;
  double (*get)(const TrainingParams&);
  void (*set)(TrainingParams&, double);
};
const std::vector<PlanSetting>& plan_settings();

// A training setting that is one of a few words (segmentation.mdpp_rule = "or").
struct PlanChoice {
  const char* table;
  const char* key;
  std::vector<const char*> words;
  const char* what;
  const char* (*get)(const TrainingParams&);       // the word params stand for
  void (*set)(TrainingParams&, std::size_t word);  // index into words
};
const std::vector<PlanChoice>& plan_choices();

// "[segmentation] smoothing_frames (frames, odd, 1-31, default 3): ..." per setting,
// for --help.
std::string plan_settings_help();

// Throws std::invalid_argument naming the plan file and the offending key (unknown
// keys included: a typo must not be silently ignored) or value (out of its range).
// data_dir, when not empty, is the folder the recordings' paths are relative to
// instead of the plan's.
Plan read_plan(const std::string& path, const std::string& data_dir = "");
// The same for a plan's text; `path` names it in messages and locates its recordings.
Plan parse_plan(std::string_view text, const std::string& path, const std::string& data_dir = "");

// One recording of a plan or an eval sequence, read and cut to its frames. Throws
// InputError naming the file for a `frames` range that reaches past its last frame
// (it was once cut short in silence).
Recording read_plan_recording(const PlanRecording& r);

// The plan's recordings, read, cut to their frames and resampled to its rate.
std::vector<TrainingMotion> load_plan_motions(const Plan& plan);

// What `kata train` does: read the plan, load its recordings, train with its settings.
TrainingResult train_plan(const Plan& plan);

}  // namespace kata::cli
