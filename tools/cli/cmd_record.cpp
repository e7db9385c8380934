// kata record: what a live source delivers, written as a recording (TRC, CSV or C3D),
// so that an installation records its own takes for training with the system it has.
// The source is opened by the same factory as kata run's (tools/run/engine_runtime),
// with its own labels (NatNet: "Asset:Marker") unless --tables names the markers (a
// KMRK stream, which carries none), at its own rate (a file's, the NatNet server's) or
// --rate. Frames are kept as they arrive; the file is written once, at the end (after
// --frames, --duration-s, the source's end, or SIGINT/SIGTERM).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/tables/tables.hpp"
#include "platform/linux/monotonic_clock.hpp"
#include "platform/linux/stop_signals.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"
#include "tools/run/engine_runtime.hpp"
#include "tools/run/link_kinds.hpp"

namespace kata::cli {
namespace {

struct RecordOptions {
  EngineSpec source;  // source, skeleton, natnet; the rest unused
  std::string tables;
  std::string output;
  std::uint64_t frames = 0;
  double duration_s = 0.0;
  double rate_hz = 0.0;
};

void run_record(const RecordOptions& o) {
  check_recording_output(o.output);
  if (o.frames == 0 && o.duration_s <= 0.0 && split_kind(o.source.source).first != "replay") {
    throw usage_error("kata record: give --frames or --duration-s (a live source does not end)");
  }
  SourceWants wants;
  if (!o.tables.empty()) wants.labels = source_names_of(o.source, read_tables(o.tables).user_markers);
  MonotonicClock clock;
  bool pulled = false;
  const std::unique_ptr<MocapSource> source = open_source(o.source, wants, clock, pulled);
  if (o.rate_hz > 0.0 && source->rate_hz() > 0.0 && o.rate_hz != source->rate_hz()) {
    // Writing another rate over the frames as they came would play the take faster or
    // slower than it was performed.
    throw usage_error("--rate " + number_text(o.rate_hz) + ": " + o.source.source + " says its own rate, " +
                      number_text(source->rate_hz()) +
                      " Hz; --rate is for a source that does not (KMRK, the ReActor). To resample a recording, "
                      "kata convert --rate");
  }
  const double rate = o.rate_hz > 0.0 ? o.rate_hz : source->rate_hz();
  if (!(rate > 0.0)) {
    throw std::invalid_argument("kata record: " + o.source.source +
                                " does not say its frame rate; give --rate (the capture's frames per second)");
  }
  const MarkerLayout layout = source->layout();
  Recording recording(layout, rate);
  // Room for the frames asked for, up to ten minutes at the rate: a longer take grows
  // as its frames come, so a large --frames is no request for memory at once.
  if (o.frames > 0) recording.reserve_frames(static_cast<std::size_t>(std::min<double>(o.frames, 600.0 * rate)));

  install_stop_signal_handlers();
  std::fprintf(stderr, "kata record: %zu markers at %g Hz from %s -> %s (Ctrl-C stops)\n", layout.count(), rate,
               o.source.source.c_str(), o.output.c_str());
  const std::int64_t begin = clock.now_ns();
  const std::int64_t end = o.duration_s > 0.0 ? begin + static_cast<std::int64_t>(o.duration_s * 1e9) : INT64_MAX;
  std::vector<Vec3f> positions(layout.count());
  std::vector<bool> valid(layout.count());
  Frame frame;
  while (!stop_requested() && (o.frames == 0 || recording.frame_count() < o.frames)) {
    const std::int64_t now = clock.now_ns();
    if (now >= end) break;
    const SourceStatus status = source->next_frame(frame, std::min<std::int64_t>(100'000'000, end - now));
    if (status == SourceStatus::kEnd) break;
    if (status != SourceStatus::kFrame) continue;
    for (std::size_t m = 0; m < layout.count(); ++m) {
      valid[m] = m < frame.marker_count && frame.valid[m];
      positions[m] = valid[m] ? frame.position_mm[m] : Vec3f::Zero();
    }
    recording.append_frame(positions, valid);
  }
  if (recording.frame_count() == 0) {
    throw std::runtime_error("kata record: no frame came from " + o.source.source + "; nothing written");
  }
  write_recording(recording, o.output);
  const SourceCounters counters = source->counters();
  std::printf("wrote %s: %zu markers, %zu frames at %g Hz, mm, Z up (source: bad input %llu, disconnects %llu)\n",
              o.output.c_str(), recording.marker_count(), recording.frame_count(), recording.rate_hz(),
              static_cast<unsigned long long>(counters.bad_input),
              static_cast<unsigned long long>(counters.disconnects));
}

}  // namespace

void add_record_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "record",
      "Record what a live source delivers as a TRC, CSV or C3D file (mm, Z up) with the source's labels and rate: "
      "NatNet (Motive), KMRK over UDP, the ReActor, or a replayed file; for training on takes recorded with the "
      "capture system an installation has. Ends after --frames or --duration-s, when the source ends, or on "
      "SIGINT/SIGTERM; the file is written at the end");
  auto o = std::make_shared<RecordOptions>();
  command
      ->add_option("--source", o->source.source,
                   "where frames come from, as kata run takes it: natnet:SERVER[:COMMAND_PORT] (markers named "
                   "Asset:Marker, the server's frame rate), udp:[ADDR:]PORT (KMRK: needs --tables to name the "
                   "markers, and --rate), reactor[:VID:PID] or replay:FILE (the file's markers and rate)")
      ->required()
      ->check(CLI::Validator([](std::string& spec) { return source_spec_problem(spec); }, "SOURCE"));
  command->add_option("-o,--output", o->output, "the recording to write: .trc, .csv or .c3d")->required();
  command->add_option("--frames", o->frames, "stop after this many frames")->check(number_in(1, 1e9));
  command->add_option("--duration-s,--duration", o->duration_s, "stop after this many seconds")
      ->check(number_above(0.0, 1e7));
  command
      ->add_option("--rate", o->rate_hz,
                   "the frame rate to write (Hz), where the source does not say it (KMRK, the ReActor)")
      ->check(number_above(0.0, 10000.0));
  command
      ->add_option("--tables", o->tables,
                   "tables file whose user markers name and order the markers (needed for KMRK; with another "
                   "source, records only those markers, matched by label)")
      ->check(CLI::ExistingFile);
  command->add_option("--skeleton", o->source.skeleton, "ASF skeleton of a replayed .amc file")
      ->check(CLI::ExistingFile);
  add_natnet_options(*command, o->source.natnet);
  add_marker_map_option(*command, o->source);
  command->callback([o]() { run_record(*o); });
}

}  // namespace kata::cli
