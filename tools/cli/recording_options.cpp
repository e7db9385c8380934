#include "tools/cli/recording_options.hpp"

#include <filesystem>
#include <stdexcept>

#include "engine/io/asf_amc.hpp"
#include "engine/io/c3d_writer.hpp"
#include "engine/io/csv.hpp"
#include "engine/io/text_cursor.hpp"
#include "engine/io/trc.hpp"
#include "platform/linux/atomic_file.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"

namespace kata::cli {

void RecordingInput::add_to(CLI::App& command) {
  CLI::Option* file =
      command.add_option("FILE", path, "recording: .c3d, .amc (with --skeleton), .bvh or .trc")->required();
  add_reader_options(command, file);
}

CLI::Option* RecordingInput::add_as_option(CLI::App& command, const std::string& name, const std::string& description) {
  CLI::Option* file = command.add_option(name, path, description);
  add_reader_options(command, file);
  return file;
}

void RecordingInput::add_reader_options(CLI::App& command, CLI::Option* file) {
  CLI::Option* options[] = {
      command.add_option("--skeleton", skeleton, "ASF skeleton of an AMC recording")->check(CLI::ExistingFile),
      command.add_option("--amc-rate", amc_rate_hz, "frame rate of an AMC file, which states none (Hz)")
          ->default_str(std::to_string(static_cast<int>(kDefaultAmcRateHz)))
          ->check(number_above(0.0, 10000.0)),
      command.add_option("--bvh-unit-mm", bvh_mm_per_unit, "millimetres per BVH unit")
          ->default_str("10 (centimetres)")
          ->check(number_above(0.0, 1e6))};
  if (!file->get_required()) {
    for (CLI::Option* option : options) option->needs(file);
  }
}

Recording RecordingInput::read() const {
  ReadOptions options;
  if (!skeleton.empty()) options.skeleton = skeleton;
  if (amc_rate_hz > 0) options.amc_rate_hz = amc_rate_hz;
  if (bvh_mm_per_unit > 0) options.bvh_mm_per_unit = bvh_mm_per_unit;
  return read_recording(path, options);
}

GroupSet choose_group_set(const std::string& name, const MarkerLayout& layout) {
  if (!name.empty()) {
    if (auto set = builtin_group_set(name)) return *set;
    throw usage_error("--groups: unknown grouping '" + name + "' (built-in: " + builtin_group_set_list() + ")");
  }
  if (auto set = guess_group_set(layout)) return *set;
  throw std::invalid_argument("no built-in marker grouping fits this recording's labels; pass --groups");
}

namespace {
std::string output_extension(const std::string& path) {
  return to_lower(std::filesystem::path(path).extension().string());
}
}  // namespace

void check_recording_output(const std::string& path) {
  const std::string extension = output_extension(path);
  if (extension != ".trc" && extension != ".csv" && extension != ".c3d") {
    throw usage_error(path + ": the output must end in .trc, .csv or .c3d");
  }
  check_output_folder("", path);
}

void write_recording(const Recording& recording, const std::string& path) {
  check_recording_output(path);
  const std::string extension = output_extension(path);
  if (extension == ".trc") {
    write_file_atomically(path, format_trc(recording, path));
  } else if (extension == ".c3d") {
    write_file_atomically(path, format_c3d(recording));
  } else {
    write_file_atomically(path, format_csv(recording));
  }
}

}  // namespace kata::cli
