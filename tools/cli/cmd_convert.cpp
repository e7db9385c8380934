// kata convert: a recording to TRC or CSV, in mm, optionally resampled and reduced to
// a subset of markers.
#include <cstdio>
#include <filesystem>

#include "engine/core/resample.hpp"
#include "engine/io/csv.hpp"
#include "engine/io/text_cursor.hpp"
#include "engine/io/trc.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"
#include "tools/cli/recording_options.hpp"

namespace kata::cli {

namespace {

struct ConvertOptions {
  RecordingInput input;
  double rate_hz = 0.0;
  std::string markers;
  CLI::Option* markers_option = nullptr;  // given at all: --markers '' is an empty list, refused
  double turn_deg = 0.0;
  std::string output;
};

// "LFWT=LASI,LFHD": the markers to keep, each optionally under a new label.
struct MarkerList {
  std::vector<std::string> sources, labels;
};

MarkerList parse_marker_list(const std::string& list) {
  MarkerList out;
  for (std::string_view token : split_tokens(list, ", ")) {
    const std::size_t equals = token.find('=');
    const std::string_view source = token.substr(0, equals);
    const std::string_view label = equals == std::string_view::npos ? source : token.substr(equals + 1);
    if (source.empty() || label.empty() || label.find('=') != std::string_view::npos) {
      throw usage_error("--markers: '" + std::string(token) + "' is not LABEL or LABEL=NEW_LABEL");
    }
    out.sources.emplace_back(source);
    out.labels.emplace_back(label);
  }
  if (out.sources.empty()) throw usage_error("--markers: the list is empty");
  return out;
}

void run_convert(const ConvertOptions& o) {
  check_recording_output(o.output);  // before the (possibly long) read
  Recording recording = o.input.read();
  if (o.markers_option->count() > 0) {
    const MarkerList list = parse_marker_list(o.markers);
    try {
      recording = select_markers(recording, list.sources, list.labels);
    } catch (const std::exception& e) {
      throw std::invalid_argument(std::string("--markers: ") + e.what());
    }
  }
  if (o.rate_hz > 0) recording = resample(recording, o.rate_hz);
  if (o.turn_deg != 0.0) recording = turn_about_vertical(recording, o.turn_deg);
  write_recording(recording, o.output);
  std::printf("wrote %s: %zu markers, %zu frames at %g Hz, mm, Z up\n", o.output.c_str(), recording.marker_count(),
              recording.frame_count(), recording.rate_hz());
}

}  // namespace

void add_convert_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "convert",
      "Write a recording as TRC, CSV or C3D (mm, Z up), resampled, turned about the vertical and/or a "
      "marker subset");
  auto o = std::make_shared<ConvertOptions>();
  o->input.add_to(*command);
  command->add_option("--rate", o->rate_hz, "resample to this rate (Hz), e.g. 30 for the paper's setting")
      ->check(number_above(0.0, 10000.0));
  o->markers_option = command->add_option(
      "--markers", o->markers,
      "keep only these markers, in this order (comma-separated labels; LABEL=NEW writes LABEL's marker "
      "under the label NEW, e.g. LFWT=LASI to make another system's marker set)");
  command
      ->add_option("--turn", o->turn_deg,
                   "turn every marker about the vertical axis through the origin by DEG degrees, "
                   "counter-clockwise seen from above: the take as a capture system whose axes lie otherwise "
                   "would record it (tools/measure/capture_axes.sh measures how much that matters)")
      ->check(number_in(-360.0, 360.0))
      ->type_name("DEG");
  command->add_option("-o,--output", o->output, "output file, .trc, .csv or .c3d")->required();
  command->callback([o]() { run_convert(*o); });
}

}  // namespace kata::cli
