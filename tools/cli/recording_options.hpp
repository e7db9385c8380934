#pragma once
// Options every command that reads a recording shares (--skeleton, --amc-rate,
// --bvh-unit-mm), registered once so that they mean the same everywhere, and the
// choice of the marker grouping.
#include <string>

#include <CLI/CLI.hpp>

#include "engine/io/read_recording.hpp"
#include "engine/method/marker_groups.hpp"

namespace kata::cli {

struct RecordingInput {
  std::string path;
  std::string skeleton;
  double amc_rate_hz = 0.0;
  double bvh_mm_per_unit = 0.0;

  // The recording as the required positional FILE, with the reader options.
  void add_to(CLI::App& command);
  // The recording as an optional option (e.g. "--from"); the reader options then need
  // it. Returns the option.
  CLI::Option* add_as_option(CLI::App& command, const std::string& name, const std::string& description);
  Recording read() const;

 private:
  void add_reader_options(CLI::App& command, CLI::Option* file);
};

// The built-in grouping called `name`, or when `name` is empty the one that fits the
// layout. Throws std::invalid_argument for an unknown name or when none fits.
GroupSet choose_group_set(const std::string& name, const MarkerLayout& layout);

}  // namespace kata::cli
