// kata segment: the simple motions a recording is cut into (method sections 2-4).
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include <nlohmann/json.hpp>

#include "engine/core/resample.hpp"
#include "engine/method/segmentation.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"
#include "tools/cli/recording_options.hpp"
#include "tools/eval/segment_plot.hpp"

namespace kata::cli {

namespace {

struct SegmentOptions {
  RecordingInput input;
  double rate_hz = 30.0;
  std::string groups;
  SegmentationParams params;
  std::string rule = "or";
  bool no_compensation = false;
  bool json = false;
  std::string plot;
};

void run_segment(SegmentOptions o) {
  o.params.rule = o.rule == "and" ? MdppRule::kAnd : MdppRule::kOr;
  o.params.compensate_widening = !o.no_compensation;
  const Recording recording = resample(o.input.read(), o.rate_hz);
  const GroupSet set = choose_group_set(o.groups, recording.layout());
  const ResolvedGroups groups = resolve_groups(set, recording.layout());
  const Segmentation seg = segment(recording, groups, o.params);

  nlohmann::json j;
  j["file"] = o.input.path;
  j["rate_hz"] = seg.rate_hz;
  j["frames"] = seg.frames;
  j["groups"] = set.name;
  j["split_points"] = seg.split_points;
  j["params"] = {
      {"smoothing_window_frames", o.params.smoothing_window}, {"min_duration_s", o.params.min_duration_s},
      {"min_peak_speed_mm_s", o.params.min_peak_speed},       {"rule", o.rule},
      {"merge_distance_s", o.params.merge_distance_s},        {"compensate_widening", o.params.compensate_widening},
      {"min_relative_peak", o.params.min_relative_peak}};
  j["primitives"] = nlohmann::json::array();
  for (const Primitive& p : seg.primitives) {
    if (!p.moving) continue;
    j["primitives"].push_back({{"start", p.start},
                               {"end", p.end},
                               {"group", seg.series.names[static_cast<std::size_t>(p.group)]},
                               {"peak_speed_mm_s", p.peak_speed}});
  }
  j["rests"] = nlohmann::json::array();
  for (const Primitive& p : seg.primitives) {
    if (!p.moving) j["rests"].push_back({{"start", p.start}, {"end", p.end}});
  }
  std::size_t surviving = 0;
  for (const BellWaveform& w : seg.waveforms) surviving += w.survives ? 1 : 0;
  j["waveforms"] = {{"found", seg.waveforms.size()}, {"survived_mdpp", surviving}};
  if (!o.plot.empty()) write_segment_plot(seg, o.input.path, o.plot);

  if (o.json) {
    j["schema"] = json_schema("segment");
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s: %zu frames at %g Hz, groups %s, %zu of %zu waveforms survive MDPP\n", o.input.path.c_str(),
              seg.frames, seg.rate_hz, set.name.c_str(), surviving, seg.waveforms.size());
  std::printf("%zu moving primitives:\n", seg.moving_count());
  for (const Primitive& p : seg.primitives) {
    if (p.moving) {
      std::printf("  frames %5zu-%5zu (%6.2f-%6.2f s)  %-16s peak %6.0f mm/s\n", p.start, p.end, p.start / seg.rate_hz,
                  p.end / seg.rate_hz, seg.series.names[static_cast<std::size_t>(p.group)].c_str(), p.peak_speed);
    } else {
      std::printf("  frames %5zu-%5zu (%6.2f-%6.2f s)  rest\n", p.start, p.end, p.start / seg.rate_hz,
                  p.end / seg.rate_hz);
    }
  }
  if (!o.plot.empty()) std::printf("plot: %s\n", o.plot.c_str());
}

}  // namespace

void add_segment_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "segment", "Cut a recording into simple motions (bell-shaped speed waveforms, MDPP, split points)");
  auto o = std::make_shared<SegmentOptions>();
  o->input.add_to(*command);
  command->add_option("--rate", o->rate_hz, "analysis rate (Hz); the recording is resampled to it")
      ->capture_default_str()
      ->check(number_in(1.0, 1000.0));
  command->add_option("--groups", o->groups,
                      "marker grouping: " + builtin_group_set_list() + " (default: the one that fits)");
  command->add_option("--window-frames,--window", o->params.smoothing_window, "moving-average window (frames, odd)")
      ->capture_default_str()
      ->check(number_in(1, 999) & CLI::Validator(
                                      [](std::string& text) {
                                        return std::atoi(text.c_str()) % 2 == 1 ? std::string()
                                                                                : "'" + text + "' is not odd";
                                      },
                                      "odd"));
  command->add_option("--min-duration-s,--min-duration", o->params.min_duration_s, "MDPP D: shortest waveform kept (s)")
      ->capture_default_str()
      ->check(number_in(0.0, 60.0));
  command->add_option("--min-peak-mm-s,--min-peak", o->params.min_peak_speed, "MDPP P: slowest peak kept (mm/s)")
      ->capture_default_str()
      ->check(number_in(0.0, 100000.0));
  command
      ->add_option("--rule", o->rule,
                   "MDPP rule: 'or' discards short or slow waveforms, 'and' (as printed) only short and slow ones")
      ->capture_default_str()
      ->check(CLI::IsMember({"and", "or"}));
  command->add_option("--merge-s,--merge", o->params.merge_distance_s, "merge split points closer than this (s)")
      ->capture_default_str()
      ->check(number_in(0.0, 60.0));
  command
      ->add_option(
          "--min-relative-peak", o->params.min_relative_peak,
          "inside a primitive's neighbourhood, split off only waveforms at least this fraction of its peak (0 = off)")
      ->capture_default_str()
      ->check(number_in(0.0, 1.0));
  command->add_flag("--no-compensation", o->no_compensation, "do not undo the widening of bells by smoothing");
  command->add_flag("--json", o->json,
                    "print JSON (schema (kata.segment/1), rate_hz, frames, split_points, "
                    "primitives[start,end,group,peak_speed_mm_s], params{smoothing_window_frames, min_duration_s, "
                    "min_peak_speed_mm_s, ...})");
  command->add_option("--plot", o->plot, "write the group speeds, surviving waveforms and split points as SVG");
  command->callback([o]() { run_segment(*o); });
}

}  // namespace kata::cli
