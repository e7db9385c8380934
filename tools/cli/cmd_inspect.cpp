// kata inspect: what a recording holds, as text or JSON.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "engine/method/found_groups.hpp"
#include "engine/method/marker_groups.hpp"
#include "engine/tables/tables.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"
#include "tools/cli/recording_options.hpp"

namespace kata::cli {

namespace {

nlohmann::json describe(const Recording& r) {
  return {
      {"schema", json_schema("inspect")},
      {"file", r.source.path},
      {"format", r.source.format},
      {"markers", r.marker_count()},
      {"labels", r.layout().labels},
      {"rate_hz", r.rate_hz()},
      // An AMC file states no rate: the rate is --amc-rate's assumption, not the file's.
      {"rate_assumed", r.source.format == "asf/amc"},
      {"frames", r.frame_count()},
      {"duration_s", r.duration_s()},
      {"invalid_samples", r.invalid_sample_count()},
      {"samples", r.frame_count() * r.marker_count()},
      {"units", "mm"},
      {"source_units", r.source.units},
      {"axes", "right-handed, Z up"},
      {"source_up_axis", r.source.up_axis == UpAxis::Z ? "Z" : "Y"},
      {"notes", r.source.notes},
  };
}

// A JSON array of labels as one space-separated line.
std::string joined(const nlohmann::json& labels) {
  std::string out;
  for (const auto& l : labels) out += (out.empty() ? "" : " ") + l.get<std::string>();
  return out;
}

// The body parts kata groups the recording's markers into (the grouping training uses
// for a user take of these labels), the parts missing, and the markers in no part.
nlohmann::json describe_groups(const Recording& r, bool from_data) {
  std::vector<std::string> unplaced;
  const ResolvedGroups groups = [&] {
    if (!from_data) return groups_of_takes({&r}, std::nullopt, r.source.path);
    FoundGroups found = find_groups({&r});
    unplaced = found.unplaced;
    return resolve_groups(found.set, r.layout());
  }();
  nlohmann::json parts = nlohmann::json::object();
  std::vector<char> grouped(r.marker_count(), 0);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::vector<std::string> labels;
    for (std::size_t m : groups.markers[g]) {
      labels.push_back(r.layout().labels[m]);
      grouped[m] = 1;
    }
    parts[groups.names[g]] = labels;
  }
  std::vector<std::string> missing, ungrouped;
  for (const std::string& part : standard_group_names()) {
    if (groups.index_of(part) < 0) missing.push_back(part);
  }
  for (std::size_t m = 0; m < r.marker_count(); ++m) {
    if (!grouped[m]) ungrouped.push_back(r.layout().labels[m]);
  }
  return {{"set", groups.set},     {"parts", parts},
          {"order", groups.names}, {"root", groups.names[static_cast<std::size_t>(root_group(groups))]},
          {"missing", missing},    {"ungrouped", ungrouped}};
}

void print_groups(const nlohmann::json& g) {
  const auto list = [](const nlohmann::json& labels) {
    const std::string out = joined(labels);
    return out.empty() ? std::string("-") : out;
  };
  std::printf("grouping  %s (%zu parts; origin of the user's coordinates: %s)\n", g["set"].get<std::string>().c_str(),
              g["order"].size(), g["root"].get<std::string>().c_str());
  for (const auto& part : g["order"]) {
    const std::string name = part.get<std::string>();
    std::printf("  %-16s %s\n", name.c_str(), list(g["parts"][name]).c_str());
  }
  std::printf("missing   %s\n", list(g["missing"]).c_str());
  std::printf("ungrouped %s\n", list(g["ungrouped"]).c_str());
}

bool is_tables_file(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  std::string head(kTablesMagic.size(), '\0');
  file.read(head.data(), static_cast<std::streamsize>(head.size()));
  return file.gcount() == static_cast<std::streamsize>(head.size()) && head == kTablesMagic;
}

// What a game developer needs of a tables file: the motions and primitives with the ids
// the pose packet carries (docs/protocol.md), their frames, objectives and variables,
// and the user markers a live frame must carry, in order.
nlohmann::json describe_tables(const std::string& path, const Tables& t) {
  const auto variable_name = [&](const VariableRef& v) {
    static const char* axis[] = {".x", ".y", ".z"};
    return t.user_markers[v.marker] + axis[v.axis % 3];
  };
  std::vector<std::string> root;
  for (std::uint16_t m : t.user_root_markers) root.push_back(t.user_markers[m]);
  nlohmann::json motions = nlohmann::json::array();
  for (std::size_t m = 0; m < t.motions.size(); ++m) {
    const MotionTable& motion = t.motions[m];
    nlohmann::json primitives = nlohmann::json::array();
    for (std::size_t p = 0; p < motion.primitives.size(); ++p) {
      const PrimitiveTable& primitive = motion.primitives[p];
      std::vector<std::string> variables;
      for (const VariableRef& v : primitive.variables) variables.push_back(variable_name(v));
      primitives.push_back(
          {{"id", p},
           {"name", primitive.name},
           {"actor_start", primitive.actor_start},
           {"actor_end", primitive.actor_end},
           {"objective_group", t.actor_groups[primitive.objective_group]},
           {"variables", variables},
           {"r2", primitive.r2},
           {"adjusted_r2", primitive.adjusted_r2},
           {"residual_sd_mm", primitive.residual_sd},
           {"predictive_r2",
            std::isfinite(primitive.predictive_r2) ? nlohmann::json(primitive.predictive_r2) : nlohmann::json(nullptr)},
           {"reference_frames", primitive.reference_frames},
           // The actor frame each reference frame was paired with at training (tables
           // version 3): where a user whose pose matches that frame is in the actor's move.
           {"reference_actor_frames", primitive.reference_actor_frames}});
    }
    motions.push_back(
        {{"id", m}, {"name", motion.name}, {"actor_frames", motion.actor_frames}, {"primitives", primitives}});
  }
  return {{"schema", json_schema("inspect")},
          {"file", path},
          {"format", "tables"},
          {"rate_hz", t.rate_hz},
          {"user_markers", t.user_markers},
          {"user_root_markers", root},
          {"user_reference_size_mm", t.user_reference_size_mm},
          {"user_size_pairs", t.user_size_pairs.size()},
          {"actor_markers", t.actor_markers},
          {"actor_groups", t.actor_groups},
          {"motions", motions}};
}

void print_tables(const nlohmann::json& j) {
  std::printf("file      %s\n", j["file"].get<std::string>().c_str());
  std::printf("format    kata tables, %g Hz\n", j["rate_hz"].get<double>());
  std::printf("user      %zu markers, in the order a live frame carries them: %s\n", j["user_markers"].size(),
              joined(j["user_markers"]).c_str());
  std::printf("origin    %s; body size reference %.0f mm from %zu pairs\n", joined(j["user_root_markers"]).c_str(),
              j["user_reference_size_mm"].get<double>(), j["user_size_pairs"].get<std::size_t>());
  std::printf("actor     %zu markers, %zu groups\n", j["actor_markers"].size(), j["actor_groups"].size());
  for (const auto& m : j["motions"]) {
    std::printf("motion %zu  %s (%zu actor frames)\n", m["id"].get<std::size_t>(), m["name"].get<std::string>().c_str(),
                m["actor_frames"].get<std::size_t>());
    for (const auto& p : m["primitives"]) {
      char predictive[32] = "-";
      if (!p["predictive_r2"].is_null())
        std::snprintf(predictive, sizeof predictive, "%.3f", p["predictive_r2"].get<double>());
      std::printf("  primitive %zu  frames %zu-%zu  objective %s  variables %s  R2 %.3f  pred R2 %s\n",
                  p["id"].get<std::size_t>(), p["actor_start"].get<std::size_t>(), p["actor_end"].get<std::size_t>(),
                  p["objective_group"].get<std::string>().c_str(), joined(p["variables"]).c_str(),
                  p["r2"].get<double>(), predictive);
    }
  }
}

void print_text(const nlohmann::json& j) {
  std::printf("file      %s\n", j["file"].get<std::string>().c_str());
  std::printf("format    %s\n", j["format"].get<std::string>().c_str());
  std::printf("markers   %zu\n", j["markers"].get<std::size_t>());
  std::printf("rate      %g Hz%s\n", j["rate_hz"].get<double>(),
              j["rate_assumed"].get<bool>() ? " (assumed: an AMC file states none; --amc-rate sets it)" : "");
  std::printf("frames    %zu (%.3f s)\n", j["frames"].get<std::size_t>(), j["duration_s"].get<double>());
  std::printf("units     mm, Z up (file: %s, %s up)\n", j["source_units"].get<std::string>().c_str(),
              j["source_up_axis"].get<std::string>().c_str());
  const auto samples = j["samples"].get<std::size_t>();
  const auto invalid = j["invalid_samples"].get<std::size_t>();
  std::printf("invalid   %zu of %zu marker samples (%.2f %%)\n", invalid, samples,
              samples ? 100.0 * static_cast<double>(invalid) / static_cast<double>(samples) : 0.0);
  if (!j["notes"].get<std::string>().empty()) std::printf("notes     %s\n", j["notes"].get<std::string>().c_str());
  std::printf("labels   ");
  for (const auto& label : j["labels"]) std::printf(" %s", label.get<std::string>().c_str());
  std::printf("\n");
}

}  // namespace

void add_inspect_command(CLI::App& app) {
  auto* command = app.add_subcommand("inspect",
                                     "Show a recording's format, markers, rate, frames and gaps; or a tables "
                                     "file's motions and primitives with their ids (as the pose packet carries "
                                     "them), frames, objectives, variables and the user markers in order");
  auto input = std::make_shared<RecordingInput>();
  auto json = std::make_shared<bool>(false);
  auto groups = std::make_shared<bool>(false);
  auto from_data = std::make_shared<bool>(false);
  input->add_to(*command);
  command->add_flag("--json", *json,
                    "print JSON (keys: schema (kata.inspect/1) format markers labels rate_hz frames duration_s "
                    "invalid_samples ...; with --groups also groups{set, parts, order, root, missing, ungrouped})");
  command->add_flag("--groups", *groups,
                    "also show the body parts kata groups the markers into, as training does for a user take of these "
                    "labels (a built-in set: " +
                        builtin_group_set_list() +
                        "; else parts found from the data), the "
                        "parts missing and the markers in none; "
                        "a recording without a head, both hands and both feet is refused");
  CLI::Option* find_groups =
      command->add_flag("--find-groups", *from_data,
                        "as --groups, but the parts found from the recording itself even where a built-in set fits (to "
                        "check what kata finds: markers that keep their distances, named by where they stand in the "
                        "first second and how the body's chains join; docs/method.md)");
  find_groups->excludes("--groups");
  command->callback([input, json, groups, from_data]() {
    if (is_tables_file(input->path)) {
      if (*groups || *from_data)
        throw CLI::ValidationError("--groups", "is for recordings; " + input->path + " is a tables file");
      const nlohmann::json description = describe_tables(input->path, read_tables(input->path));
      if (*json) {
        std::cout << description.dump(2) << "\n";
      } else {
        print_tables(description);
      }
      return;
    }
    const Recording recording = input->read();
    nlohmann::json description = describe(recording);
    if (*groups || *from_data) description["groups"] = describe_groups(recording, *from_data);
    if (*json) {
      std::cout << description.dump(2) << "\n";
    } else {
      print_text(description);
      if (*groups || *from_data) print_groups(description["groups"]);
    }
  });
}

}  // namespace kata::cli
