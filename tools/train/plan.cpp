#include "tools/train/plan.hpp"

#include "engine/io/input_error.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>

#include <toml++/toml.h>

#include "engine/core/resample.hpp"
#include "engine/io/read_recording.hpp"
#include "engine/method/marker_groups.hpp"

namespace kata::cli {

namespace {

[[noreturn]] void fail(const std::string& plan, const std::string& where, const std::string& what) {
  throw std::invalid_argument(plan + ": " + where + ": " + what);
}

void refuse_unknown_keys(const toml::table& table, const std::set<std::string>& known, const std::string& plan,
                         const std::string& where) {
  for (const auto& [key, value] : table) {
    if (known.count(std::string(key.str())) == 0) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      fail(plan, where, "unknown key '" + std::string(key.str()) + "' (known: " + list + ")");
    }
  }
}

PlanRecording read_recording(const toml::node* node, const std::filesystem::path& folder, const std::string& plan,
                             const std::string& where) {
  const toml::table* t = node ? node->as_table() : nullptr;
  if (t == nullptr) fail(plan, where, "must be a table such as { file = \"a.amc\", skeleton = \"a.asf\" }");
  refuse_unknown_keys(*t, {"file", "skeleton", "frames"}, plan, where);
  PlanRecording r;
  const auto file = (*t)["file"].value<std::string>();
  if (!file || file->empty()) fail(plan, where + ".file", "missing (a path relative to the plan)");
  r.file = (folder / *file).lexically_normal().string();
  if (const auto skeleton = (*t)["skeleton"].value<std::string>())
    r.skeleton = (folder / *skeleton).lexically_normal().string();
  if (const toml::node* frames = t->get("frames")) {
    const toml::array* a = frames->as_array();
    if (a == nullptr || a->size() != 2 || !(*a)[0].is_integer() || !(*a)[1].is_integer()) {
      fail(plan, where + ".frames", "must be [first, last] frame numbers");
    }
    const auto first = (*a)[0].value<std::int64_t>().value_or(-1), last = (*a)[1].value<std::int64_t>().value_or(-1);
    if (first < 0 || last <= first) fail(plan, where + ".frames", "needs 0 <= first < last");
    r.frames = std::make_pair(static_cast<std::size_t>(first), static_cast<std::size_t>(last));
  }
  return r;
}

// "\"or\" or \"and\"", "\"a\", \"b\" or \"c\"".
std::string choice_text(const PlanChoice& c) {
  std::string out;
  for (std::size_t i = 0; i < c.words.size(); ++i) {
    out += (i == 0 ? "" : i + 1 == c.words.size() ? " or " : ", ") + std::string("\"") + c.words[i] + "\"";
  }
  return out;
}

// Reads the settings tables of the plan into params, refusing unknown keys and values
// outside their range.
void read_settings(const toml::table& root, const std::string& plan, TrainingParams& params) {
  std::set<std::string> tables;
  for (const PlanSetting& s : plan_settings()) tables.insert(s.table);
  for (const PlanChoice& c : plan_choices()) tables.insert(c.table);
  for (const std::string& table_name : tables) {
    const toml::node* node = root.get(table_name);
    if (node == nullptr) continue;
    const toml::table* table = node->as_table();
    if (table == nullptr) fail(plan, table_name, "must be a table ([" + table_name + "])");
    std::set<std::string> known;
    for (const PlanSetting& s : plan_settings()) {
      if (table_name == s.table) known.insert(s.key);
    }
    for (const PlanChoice& c : plan_choices()) {
      if (table_name == c.table) known.insert(c.key);
    }
    refuse_unknown_keys(*table, known, plan, table_name);
    for (const PlanSetting& s : plan_settings()) {
      if (table_name != s.table) continue;
      const toml::node* value = table->get(s.key);
      if (value == nullptr) continue;
      const std::string where = table_name + "." + s.key;
      const auto v = value->value<double>();
      const std::string range =
          number_text(s.min) + " to " + number_text(s.max) + (*s.unit ? std::string(" ") + s.unit : "");
      if (!v || !std::isfinite(*v) || *v < s.min || *v > s.max) fail(plan, where, "must be a number from " + range);
      if (s.integer && std::floor(*v) != *v) fail(plan, where, "must be a whole number from " + range);
      if (s.odd && static_cast<long long>(*v) % 2 == 0) fail(plan, where, "must be an odd number from " + range);
      s.set(params, *v);
    }
    for (const PlanChoice& c : plan_choices()) {
      if (table_name != c.table) continue;
      const toml::node* value = table->get(c.key);
      if (value == nullptr) continue;
      const auto v = value->value<std::string>();
      const auto word = v ? std::find(c.words.begin(), c.words.end(), *v) : c.words.end();
      if (word == c.words.end()) fail(plan, table_name + "." + c.key, "must be " + choice_text(c));
      c.set(params, static_cast<std::size_t>(word - c.words.begin()));
    }
  }
  if (params.stepwise.min_variables > params.stepwise.max_variables) {
    fail(plan, "regression.min_variables",
         "is above regression.max_variables (" + std::to_string(params.stepwise.max_variables) + ")");
  }
}

Recording load(const PlanRecording& r, double rate_hz) { return resample(read_plan_recording(r), rate_hz); }

}  // namespace

Recording read_plan_recording(const PlanRecording& r) {
  ReadOptions options;
  if (!r.skeleton.empty()) options.skeleton = r.skeleton;
  Recording recording = read_recording(r.file, options);
  if (!r.frames) return recording;
  const auto [first, last] = *r.frames;
  if (last > recording.frame_count()) {
    throw InputError(r.file, "frames = [" + std::to_string(first) + ", " + std::to_string(last) +
                                 "] reach past its end: it has " + std::to_string(recording.frame_count()) +
                                 " frames, and last is the first frame not taken");
  }
  return slice_frames(recording, first, last);
}

// The defaults are the code's own (TrainingParams{}), read through `get`, so this list
// and the engine cannot disagree.
const std::vector<PlanSetting>& plan_settings() {
  static const std::vector<PlanSetting> settings = {
      {"segmentation", "smoothing_frames", "frames", 1, 31, true, true,
       "moving average of the group centres before their speeds are taken",
       [](const TrainingParams& p) { return static_cast<double>(p.segmentation.smoothing_window); },
       [](TrainingParams& p, double v) { p.segmentation.smoothing_window = static_cast<int>(v); }},
      {"segmentation", "mdpp_min_duration_s", "s", 0, 5, false, false,
       "MDPP's D: a bell-shaped waveform shorter than this is no stroke",
       [](const TrainingParams& p) { return p.segmentation.min_duration_s; },
       [](TrainingParams& p, double v) { p.segmentation.min_duration_s = v; }},
      {"segmentation", "mdpp_min_peak_speed_mm_s", "mm/s", 0, 100000, false, false,
       "MDPP's P: a waveform whose peak speed is below this is no stroke",
       [](const TrainingParams& p) { return p.segmentation.min_peak_speed; },
       [](TrainingParams& p, double v) { p.segmentation.min_peak_speed = v; }},
      {"segmentation", "merge_distance_s", "s", 0, 5, false, false, "split points closer than this merge",
       [](const TrainingParams& p) { return p.segmentation.merge_distance_s; },
       [](TrainingParams& p, double v) { p.segmentation.merge_distance_s = v; }},
      {"segmentation", "min_relative_peak", "", 0, 1, false, false,
       "inside a stroke's interval, split off only waveforms at least this fraction of its peak (0: off)",
       [](const TrainingParams& p) { return p.segmentation.min_relative_peak; },
       [](TrainingParams& p, double v) { p.segmentation.min_relative_peak = v; }},
      {"segmentation", "min_primitive_s", "s", 0, 5, false, false,
       "a shorter moving primitive grows into the rest beside it, or merges with its neighbour (never below "
       "max_variables + 3 frames)",
       [](const TrainingParams& p) { return p.segmentation.min_primitive_s; },
       [](TrainingParams& p, double v) { p.segmentation.min_primitive_s = v; }},
      {"objective", "min_monotonicity", "", 0, 1, false, false,
       "the objective's travel distance must rise at least this monotonically (net rise / total variation)",
       [](const TrainingParams& p) { return p.objective.min_monotonicity; },
       [](TrainingParams& p, double v) { p.objective.min_monotonicity = v; }},
      {"objective", "min_range_mm", "mm", 0, 10000, false, false, "and travel at least this far",
       [](const TrainingParams& p) { return p.objective.min_range_mm; },
       [](TrainingParams& p, double v) { p.objective.min_range_mm = v; }},
      {"alignment", "smoothing_frames", "frames", 1, 31, true, true,
       "moving average of the group centres that the alignment compares",
       [](const TrainingParams& p) { return static_cast<double>(p.alignment_window); },
       [](TrainingParams& p, double v) { p.alignment_window = static_cast<int>(v); }},
      {"alignment", "band_fraction", "", 0.01, 1, false, false,
       "dtw: half-width of the band around the diagonal, as a fraction of the longer take",
       [](const TrainingParams& p) { return p.dtw.band_fraction; },
       [](TrainingParams& p, double v) { p.dtw.band_fraction = v; }},
      {"alignment", "max_lag_s", "s", 0, 5, false, false, "sync: the longest reaction lag searched",
       [](const TrainingParams& p) { return p.max_lag_s; }, [](TrainingParams& p, double v) { p.max_lag_s = v; }},
      {"alignment", "min_energy_agreement", "", 0, 1, false, false,
       "motion check: a user take whose body parts' energy agrees less with the actor's is refused (0: off)",
       [](const TrainingParams& p) { return p.dtw.criteria.min_energy_agreement; },
       [](TrainingParams& p, double v) { p.dtw.criteria.min_energy_agreement = v; }},
      {"alignment", "max_path_disagreement", "", 0, 1, false, false,
       "motion check: a take whose aligned path leaves more of the two motions unexplained is refused (1: off)",
       [](const TrainingParams& p) { return p.dtw.criteria.max_path_disagreement; },
       [](TrainingParams& p, double v) { p.dtw.criteria.max_path_disagreement = v; }},
      {"regression", "max_variables", "", 2, 6, true, false, "most user coordinates per primitive",
       [](const TrainingParams& p) { return static_cast<double>(p.stepwise.max_variables); },
       [](TrainingParams& p, double v) { p.stepwise.max_variables = static_cast<std::size_t>(v); }},
      {"regression", "min_variables", "", 1, 6, true, false,
       "fewest (with one, an occluded marker leaves no regression to fall back on)",
       [](const TrainingParams& p) { return static_cast<double>(p.stepwise.min_variables); },
       [](TrainingParams& p, double v) { p.stepwise.min_variables = static_cast<std::size_t>(v); }},
      {"regression", "min_single_r2", "", 0, 1, false, false,
       "screening: a coordinate whose own regression on the objective has a lower R^2 is dropped",
       [](const TrainingParams& p) { return p.stepwise.min_single_r2; },
       [](TrainingParams& p, double v) { p.stepwise.min_single_r2 = v; }},
      {"regression", "min_variance_mm2", "mm^2", 0, 1e6, false, false,
       "screening: a coordinate varying this little or less is dropped",
       [](const TrainingParams& p) { return p.stepwise.min_variance; },
       [](TrainingParams& p, double v) { p.stepwise.min_variance = v; }},
      {"regression", "max_collinearity_r2", "", 0, 1, false, false,
       "a coordinate explained this well by those already chosen does not enter",
       [](const TrainingParams& p) { return p.stepwise.max_collinearity_r2; },
       [](TrainingParams& p, double v) { p.stepwise.max_collinearity_r2 = v; }},
      {"regression", "max_missing_fraction", "", 0, 1, false, false,
       "a coordinate missing in more of a primitive's samples is no candidate",
       [](const TrainingParams& p) { return p.max_missing_fraction; },
       [](TrainingParams& p, double v) { p.max_missing_fraction = v; }},
  };
  return settings;
}

const std::vector<PlanChoice>& plan_choices() {
  static const std::vector<PlanChoice> choices = {
      {"segmentation",
       "mdpp_rule",
       {"or", "and"},
       "discard a waveform that is short or slow (\"and\": short and slow, as printed in the paper)",
       [](const TrainingParams& p) { return p.segmentation.rule == MdppRule::kAnd ? "and" : "or"; },
       [](TrainingParams& p, std::size_t word) { p.segmentation.rule = word == 1 ? MdppRule::kAnd : MdppRule::kOr; }},
      {"alignment",
       "pair_by",
       {"pose", "phase"},
       "dtw: pair a user frame with the actor frame whose pose is alike (\"phase\": at the same phase of the "
       "motion, however high or wide each moves; docs/method.md section 6)",
       [](const TrainingParams& p) { return p.dtw.path == DtwPath::kPose ? "pose" : "phase"; },
       [](TrainingParams& p, std::size_t word) { p.dtw.path = word == 0 ? DtwPath::kPose : DtwPath::kPhase; }},
  };
  return choices;
}

std::string plan_settings_help() {
  const TrainingParams defaults;
  std::string out;
  for (const PlanSetting& s : plan_settings()) {
    out += "  [" + std::string(s.table) + "] " + s.key + " (" + (*s.unit ? std::string(s.unit) + ", " : "") +
           (s.odd       ? "odd, "
            : s.integer ? "whole, "
                        : "") +
           number_text(s.min) + "-" + number_text(s.max) + ", default " + number_text(s.get(defaults)) +
           "): " + s.what + "\n";
  }
  for (const PlanChoice& c : plan_choices()) {
    out += "  [" + std::string(c.table) + "] " + c.key + " (" + choice_text(c) + ", default \"" + c.get(defaults) +
           "\"): " + c.what + "\n";
  }
  return out;
}

std::vector<TrainingMotion> load_plan_motions(const Plan& plan) {
  std::vector<TrainingMotion> motions;
  for (const PlanMotion& pm : plan.motions) {
    TrainingMotion m;
    m.name = pm.name;
    m.actor = load(pm.actor, plan.rate_hz);
    for (const PlanRecording& u : pm.users) m.users.push_back(load(u, plan.rate_hz));
    motions.push_back(std::move(m));
  }
  return motions;
}

TrainingResult train_plan(const Plan& plan) { return train(load_plan_motions(plan), plan.params); }

namespace {

// `groups = "plug-in-gait"` (a built-in set) or `groups = { head = ["LFHD", ...], ... }`
// (the user takes' parts by their marker labels, prefixes ignored as for the built-ins).
GroupSet read_groups(const toml::node& node, const std::string& path) {
  const std::string names = [] {
    std::string out;
    for (const std::string& n : standard_group_names()) out += (out.empty() ? "" : ", ") + n;
    return out;
  }();
  if (const auto name = node.value<std::string>()) {
    if (auto set = builtin_group_set(*name)) return *set;
    fail(path, "groups",
         "unknown grouping '" + *name + "' (built-in: " + builtin_group_set_list() +
             "; or a table of parts such as { head = [\"LFHD\", \"RFHD\"], ... })");
  }
  const toml::table* table = node.as_table();
  if (table == nullptr) fail(path, "groups", "must be a built-in grouping's name or a table of parts");
  const std::vector<std::string> known = standard_group_names();
  GroupSet set{"plan", {}};
  for (const auto& [key, value] : *table) {
    const std::string part(key.str());
    const std::string where = "groups." + part;
    if (std::find(known.begin(), known.end(), part) == known.end()) {
      fail(path, where, "unknown part (known: " + names + ")");
    }
    const toml::array* members = value.as_array();
    if (members == nullptr || members->empty()) fail(path, where, "must be a non-empty list of marker labels");
    MarkerGroup group{part, {}};
    for (const toml::node& m : *members) {
      const auto label = m.value<std::string>();
      if (!label || label->empty()) fail(path, where, "must list marker labels (strings)");
      group.members.push_back(*label);
    }
    set.groups.push_back(std::move(group));
  }
  return set;
}

}  // namespace

// A plan lists takes by path: a few kilobytes; a megabyte is no plan.
constexpr std::size_t kMaxPlanBytes = 1 << 20;

Plan read_plan(const std::string& path, const std::string& data_dir) {
  std::string text;
  try {
    text = read_file_bytes(path, kMaxPlanBytes);
  } catch (const InputError& e) {
    throw std::invalid_argument(e.what());
  }
  return parse_plan(text, path, data_dir);
}

Plan parse_plan(std::string_view text, const std::string& path, const std::string& data_dir) {
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw std::invalid_argument(path + ":" + std::to_string(where.line) + ": " + std::string(e.description()));
  }
  const std::filesystem::path folder =
      data_dir.empty() ? std::filesystem::absolute(path).parent_path() : std::filesystem::absolute(data_dir);
  std::set<std::string> top_level = {"rate_hz", "align", "groups", "motion"};
  for (const PlanSetting& s : plan_settings()) top_level.insert(s.table);
  refuse_unknown_keys(root, top_level, path, "plan");
  Plan plan;
  plan.path = path;
  if (const toml::node* rate = root.get("rate_hz")) {
    const auto v = rate->value<double>();
    if (!v || !(*v > 0) || *v > 1000) fail(path, "rate_hz", "must be a number of Hz in (0, 1000]");
    plan.rate_hz = *v;
  }
  if (const toml::node* align = root.get("align")) {
    const auto v = align->value<std::string>();
    if (!v || (*v != "dtw" && *v != "sync")) fail(path, "align", "must be \"dtw\" or \"sync\"");
    plan.align = *v;
  }
  const toml::array* motions = root["motion"].as_array();
  if (motions == nullptr || motions->empty()) fail(path, "motion", "no [[motion]] in the plan");
  std::set<std::string> names;
  for (std::size_t i = 0; i < motions->size(); ++i) {
    const std::string where = "motion[" + std::to_string(i) + "]";
    const toml::table* m = (*motions)[i].as_table();
    if (m == nullptr) fail(path, where, "must be a [[motion]] table");
    refuse_unknown_keys(*m, {"name", "actor", "users"}, path, where);
    PlanMotion motion;
    motion.name = (*m)["name"].value<std::string>().value_or("");
    if (motion.name.empty()) fail(path, where + ".name", "missing");
    if (!names.insert(motion.name).second) fail(path, where + ".name", "'" + motion.name + "' appears twice");
    motion.actor = read_recording(m->get("actor"), folder, path, where + ".actor");
    const toml::array* users = (*m)["users"].as_array();
    if (users == nullptr || users->empty()) fail(path, where + ".users", "needs at least one user recording");
    for (std::size_t u = 0; u < users->size(); ++u) {
      motion.users.push_back(read_recording(&(*users)[u], folder, path, where + ".users[" + std::to_string(u) + "]"));
    }
    plan.motions.push_back(std::move(motion));
  }
  read_settings(root, path, plan.params);
  if (const toml::node* groups = root.get("groups")) plan.params.user_groups = read_groups(*groups, path);
  plan.params.pairing = plan.align == "sync" ? PairingProtocol::kSync : PairingProtocol::kDtw;
  return plan;
}

}  // namespace kata::cli
