#pragma once
// The `kata` subcommands. Each registers itself on the application; its callback does
// the work and reports failures by throwing (main prints one line and exits non-zero).
#include <string>

#include <CLI/CLI.hpp>

#include "engine/core/recording.hpp"

namespace kata::cli {

void add_inspect_command(CLI::App& app);
void add_convert_command(CLI::App& app);
void add_synth_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_segment_command(CLI::App& app);
void add_train_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_control_command(CLI::App& app);
void add_display_command(CLI::App& app);
void add_record_command(CLI::App& app);
void add_send_command(CLI::App& app);

// The command line kata was started with, as a shell would read it back (main sets it;
// kata bench records it beside its figures).
void set_command_line(std::string line);
const std::string& command_line();

// Writes a recording as TRC, CSV or C3D, chosen by the extension of path; the check alone
// lets a command refuse a bad output name before doing any work.
void check_recording_output(const std::string& path);
// The "schema" every JSON output of a command carries: "kata.<command>/1"; the number
// rises when a key changes meaning or goes.
inline std::string json_schema(const std::string& command) { return "kata." + command + "/1"; }
void write_recording(const Recording& recording, const std::string& path);

}  // namespace kata::cli
