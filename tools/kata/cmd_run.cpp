// kata run: the real-time engine. Loads the tables, opens the source and the sink the
// command line names, wires them to the control loop (engine/loop) and runs its
// threads with the real-time settings of platform/linux until the source ends,
// --frames are stepped, or SIGINT/SIGTERM arrives; then prints the final stats.
#include <cinttypes>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/loop/control_loop.hpp"
#include "engine/loop/label_mapped_source.hpp"
#include "engine/runtime/frame_step.hpp"
#include "engine/tables/tables.hpp"
#include "hal/net/endpoint.hpp"
#include "hal/net/udp_marker_source.hpp"
#include "hal/net/udp_pose_sink.hpp"
#include "hal/replay/replay_source.hpp"
#include "hal/serial/serial_pose_sink.hpp"
#include "platform/linux/monotonic_clock.hpp"
#include "platform/linux/realtime.hpp"
#include "platform/linux/stop_signals.hpp"
#include "tools/kata/commands.hpp"
#if KATA_WITH_REACTOR
#include "hal/reactor/reactor_source.hpp"
#endif
#if KATA_WITH_GPIO
#include "hal/gpio/libgpiod_gpio.hpp"
#endif

namespace kata::cli {
namespace {

struct RunOptions {
  std::string tables;
  std::string source;
  std::string sink;
  std::string skeleton;
  double rate_hz = 30.0;
  std::string gpio;
  double stats_s = 5.0;
  std::uint64_t frames = 0;
  std::string replay_pace = "file";
  bool replay_loop = false;
  std::string recogniser = "smoothed";
  std::string retriever = "predicted";
};

const std::map<std::string, RecogniserKind> kRecognisers{
    {"instant", RecogniserKind::kInstant}, {"one_pass_dp", RecogniserKind::kOnePassDp}, {"smoothed", RecogniserKind::kSmoothed}};
const std::map<std::string, RetrieverKind> kRetrievers{
    {"nearest", RetrieverKind::kNearest}, {"pq", RetrieverKind::kPq}, {"predicted", RetrieverKind::kPredicted}};

// "KIND:REST" -> {KIND, REST}; "KIND" -> {KIND, ""}.
std::pair<std::string, std::string> split_kind(const std::string& spec) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos) return {spec, ""};
  return {spec.substr(0, colon), spec.substr(colon + 1)};
}

// A device source and the label mapping in front of it, owned together.
template <class Device>
class MappedSource final : public MocapSource {
 public:
  template <class... Args>
  MappedSource(const std::vector<std::string>& labels, const std::string& name, Args&&... args)
      : device_(std::forward<Args>(args)...), mapped_(device_, labels, name) {}
  const MarkerLayout& layout() const noexcept override { return mapped_.layout(); }
  SourceStatus next_frame(Frame& out, std::int64_t timeout_ns) noexcept override {
    return mapped_.next_frame(out, timeout_ns);
  }
  SourceCounters counters() const noexcept override { return mapped_.counters(); }

 private:
  Device device_;
  LabelMappedSource mapped_;
};

std::unique_ptr<MocapSource> open_source(const RunOptions& o, const Tables& tables, Clock& clock, bool& pulled) {
  const auto [kind, rest] = split_kind(o.source);
  pulled = false;
  if (kind == "replay") {
    if (rest.empty()) throw std::invalid_argument("--source replay:FILE: no file given");
    ReplayOptions options;
    options.rate_hz = tables.rate_hz;  // the frames the tables were trained at, as kata eval plays them
    options.loop = o.replay_loop;
    pulled = o.replay_pace == "loop";
    options.pacing = pulled ? ReplayPacing::kPulledByLoop : ReplayPacing::kOwnRate;
    if (!o.skeleton.empty()) options.read.skeleton = o.skeleton;
    return std::make_unique<ReplaySource>(rest, tables.user_markers, clock, options);
  }
  if (o.replay_pace != "file" || o.replay_loop) {
    throw std::invalid_argument("--replay-pace and --replay-loop apply to --source replay:FILE only");
  }
  if (kind == "udp") {
    if (rest.empty()) throw std::invalid_argument("--source udp:[ADDR:]PORT: no port given");
    MarkerLayout layout;
    layout.labels = tables.user_markers;  // KMRK carries no labels: markers in the tables' order
    return std::make_unique<net::UdpMarkerSource>(net::parse_bind_spec(rest), layout, clock);
  }
  if (kind == "reactor") {
#if KATA_WITH_REACTOR
    reactor::ReactorSourceConfig config;
    if (!rest.empty()) config.usb.id = reactor::parse_usb_device_id(rest);
    // The device's markers, presented by label in the tables' order.
    return std::make_unique<MappedSource<reactor::ReactorSource>>(
        tables.user_markers, "--source " + o.source, config, clock);
#else
    throw std::invalid_argument("--source reactor: this kata was built without the ReActor driver (libusb-1.0 missing)");
#endif
  }
  throw std::invalid_argument("--source '" + o.source + "': expected replay:FILE, udp:[ADDR:]PORT or reactor[:VID:PID]");
}

std::unique_ptr<PoseSink> open_sink(const RunOptions& o, Clock& clock) {
  const auto [kind, rest] = split_kind(o.sink);
  if (kind == "udp") {
    if (rest.empty()) throw std::invalid_argument("--sink udp:HOST:PORT: no destination given");
    return std::make_unique<net::UdpPoseSink>(net::parse_host_port(rest));
  }
  if (kind == "serial") {
    if (rest.empty()) throw std::invalid_argument("--sink serial:DEVICE[@BAUD]: no device given");
    const serial::SerialSpec spec = serial::parse_serial_spec(rest);
    serial::SerialSinkOptions options;
    options.device = spec.device;
    options.baud = spec.baud;
    return std::make_unique<serial::SerialPoseSink>(options, clock);
  }
  throw std::invalid_argument("--sink '" + o.sink + "': expected udp:HOST:PORT or serial:DEVICE[@BAUD]");
}

std::unique_ptr<Gpio> open_gpio(const RunOptions& o, Clock& clock) {
  if (o.gpio.empty()) return nullptr;
#if KATA_WITH_GPIO
  return std::make_unique<LibgpiodGpio>(parse_gpio_spec(o.gpio), clock);
#else
  (void)clock;
  throw std::invalid_argument("--gpio: this kata was built without GPIO support (libgpiod v1 missing)");
#endif
}

void print_stats_line(const char* line) noexcept { std::fprintf(stderr, "kata run: %s\n", line); }

void run(const RunOptions& o) {
  const Tables tables = read_tables(o.tables);
  MonotonicClock clock;
  bool pulled = false;
  std::unique_ptr<MocapSource> source = open_source(o, tables, clock, pulled);
  std::unique_ptr<PoseSink> sink = open_sink(o, clock);
  std::unique_ptr<Gpio> gpio = open_gpio(o, clock);

  FrameStepParams params;
  params.recogniser.kind = kRecognisers.at(o.recogniser);
  params.retriever.kind = kRetrievers.at(o.retriever);
  FrameStep step(tables, params);

  ControlLoopOptions options;
  options.rate_hz = o.rate_hz;
  options.source_paced_by_loop = pulled;
  options.max_frames = o.frames;
  // Half a second of frames and packets may queue between threads (at least 8): a
  // thread held off by the system that long loses nothing; beyond, drops are counted.
  const auto half_second = static_cast<std::size_t>(o.rate_hz / 2.0 + 0.5);
  options.frame_queue_capacity = half_second > 8 ? half_second : 8;
  options.packet_queue_capacity = options.frame_queue_capacity;
  ControlLoop loop(*source, step, *sink, clock, gpio.get(), options);

  install_stop_signal_handlers();
  // Everything is allocated: lock it in and start the threads from the one table.
  RealtimeReport report = lock_and_prefault_memory(256 * 1024, 8 * 1024 * 1024);
  std::vector<RealtimeThread> threads;
  const double stats_s = o.stats_s;
  threads.push_back(RealtimeThread::start(thread_spec(ThreadRole::kHousekeeping),
                                          [&loop, stats_s] { loop.run_housekeeping(stats_s, print_stats_line); }));
  threads.push_back(RealtimeThread::start(thread_spec(ThreadRole::kOutput), [&loop] { loop.run_output(); }));
  threads.push_back(RealtimeThread::start(thread_spec(ThreadRole::kControl), [&loop] { loop.run_control(); }));
  if (!pulled) {
    threads.push_back(RealtimeThread::start(thread_spec(ThreadRole::kAcquisition), [&loop] { loop.run_acquisition(); }));
  }
  for (const RealtimeThread& t : threads) report.merge(t.report());
  // Said once; the run goes on with whatever was granted.
  std::fprintf(stderr, "kata run: %s\n", report.summary().c_str());
  std::fprintf(stderr, "kata run: running at %.6g Hz: %s -> %s (Ctrl-C stops)\n", o.rate_hz, o.source.c_str(),
               o.sink.c_str());

  while (!loop.finished()) {
    if (stop_requested()) loop.request_stop();
    clock.sleep_until(clock.now_ns() + 20'000'000);
  }
  for (RealtimeThread& t : threads) t.join();

  char line[512];
  format_stats_line(loop.stats(), line, sizeof line);
  const int signal = stop_signal();
  std::printf("final %s\n", line);
  if (signal != 0) std::printf("stopped by signal %d\n", signal);
  std::fflush(stdout);
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "run",
      "Run the real-time engine: live marker frames from --source -> the frame step (recogniser + retrieval rule over "
      "the tables) every control period -> one 48-byte pose packet per period to --sink (docs/protocol.md). Threads "
      "for acquisition, control, output and housekeeping get SCHED_FIFO priorities and locked memory when permitted "
      "(without permission kata says so once and runs anyway). Ends when the source ends (a replay without "
      "--replay-loop), after --frames, or on SIGINT/SIGTERM, then prints the final stats line");
  auto o = std::make_shared<RunOptions>();
  command->add_option("--tables", o->tables, "tables file written by kata train")->required()->check(CLI::ExistingFile);
  command->add_option("--source", o->source,
                      "where frames come from: replay:FILE (any recording kata reads, resampled to the tables' rate, "
                      "markers matched to the tables' user markers by label), udp:[ADDR:]PORT (KMRK datagrams carrying "
                      "the tables' user markers in order) or reactor[:VID:PID] (the ReActor over USB, ids in hex; its "
                      "markers matched to the tables' user markers by label)")
      ->required();
  command->add_option("--sink", o->sink,
                      "where pose packets go: udp:HOST:PORT (one packet per datagram) or serial:DEVICE[@BAUD] (raw "
                      "termios, COBS frames ended by 0x00; default 115200 baud)")
      ->required();
  command->add_option("--skeleton", o->skeleton, "ASF skeleton of a replayed .amc file")->check(CLI::ExistingFile);
  command->add_option("--rate", o->rate_hz, "control periods (= packets) per second")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 10000.0));
  command->add_option("--gpio", o->gpio,
                      "GPIO lines CHIP:BUTTON,LED,PIN (e.g. gpiochip0:17,27,22): the start/mode button (a press "
                      "resets the recognition for a new user), the status LED (on while periods run) and the latency "
                      "pin (toggled each time a packet is sent)");
  command->add_option("--stats", o->stats_s, "seconds between stats lines on stderr (0: only the final one)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  command->add_option("--frames", o->frames, "stop after stepping this many frames (0: no limit)")->capture_default_str();
  command->add_option("--replay-pace", o->replay_pace,
                      "replay only: 'file' plays frames at the tables' rate on the clock; 'loop' hands one frame to "
                      "each control period, so the file plays at --rate and every frame is stepped exactly once")
      ->check(CLI::IsMember({"file", "loop"}))
      ->capture_default_str();
  command->add_flag("--replay-loop", o->replay_loop, "replay only: start the file again after its last frame");
  command->add_option("--recogniser", o->recogniser, "recogniser: instant, one_pass_dp or smoothed")
      ->check(CLI::IsMember(kRecognisers))
      ->capture_default_str();
  command->add_option("--retriever", o->retriever, "retrieval rule: nearest, pq or predicted")
      ->check(CLI::IsMember(kRetrievers))
      ->capture_default_str();
  command->callback([o]() { run(*o); });
}

}  // namespace kata::cli
