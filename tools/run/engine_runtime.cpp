#include "tools/run/engine_runtime.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <stdexcept>
#include <utility>

#include "engine/loop/label_mapped_source.hpp"
#include "engine/protocol/link_log.hpp"
#include "hal/net/endpoint.hpp"
#include "hal/net/udp_marker_source.hpp"
#include "hal/net/udp_pose_sink.hpp"
#include "hal/replay/replay_source.hpp"
#include "hal/serial/serial_pose_sink.hpp"
#if KATA_WITH_OSC
#include "hal/osc/osc_sink.hpp"
#endif
#if KATA_WITH_WEB
#include "hal/web/web_display_server.hpp"
#include "tools/web/actor_json.hpp"
#include "tools/web/web_assets.hpp"
#endif
#include "tools/cli/option_checks.hpp"
#include "tools/instrument/allocation_counter.hpp"
#include "tools/run/deferred_source.hpp"
#include "tools/run/link_kinds.hpp"
#include "tools/run/marker_map.hpp"
#if KATA_WITH_REACTOR
#include "hal/reactor/reactor_source.hpp"
#endif
#if KATA_WITH_GPIO
#include "hal/gpio/libgpiod_gpio.hpp"
#endif

namespace kata::cli {
namespace {

const std::map<std::string, RecogniserKind> kRecognisers{{"instant", RecogniserKind::kInstant},
                                                         {"one_pass_dp", RecogniserKind::kOnePassDp},
                                                         {"smoothed", RecogniserKind::kSmoothed}};
const std::map<std::string, RetrieverKind> kRetrievers{
    {"nearest", RetrieverKind::kNearest}, {"pq", RetrieverKind::kPq}, {"predicted", RetrieverKind::kPredicted}};

// A device source and the label mapping in front of it, owned together.
class MappedSource final : public MocapSource {
 public:
  MappedSource(std::unique_ptr<MocapSource> device, const std::vector<std::string>& labels, const std::string& name)
      : device_(std::move(device)), mapped_(*device_, labels, name) {}
  const MarkerLayout& layout() const noexcept override { return mapped_.layout(); }
  SourceStatus next_frame(Frame& out, std::int64_t timeout_ns) noexcept override {
    return mapped_.next_frame(out, timeout_ns);
  }
  SourceCounters counters() const noexcept override { return mapped_.counters(); }
  double rate_hz() const noexcept override { return mapped_.rate_hz(); }
  const char* waiting_for() const noexcept override { return mapped_.waiting_for(); }

 private:
  std::unique_ptr<MocapSource> device_;
  LabelMappedSource mapped_;
};

// A device source, behind the label mapping when markers are wanted by label.
std::unique_ptr<MocapSource> mapped_if_wanted(std::unique_ptr<MocapSource> device, const SourceWants& wants,
                                              const std::string& name) {
  if (wants.labels.empty()) return device;
  return std::make_unique<MappedSource>(std::move(device), wants.labels, name);
}

}  // namespace

std::string source_spec_problem(const std::string& spec) {
  const auto [kind, rest] = split_kind(spec);
  if (!is_kind(kSourceKinds, kind)) return "'" + spec + "': expected " + kind_forms(kSourceKinds);
  if (kind == "replay") return rest.empty() ? "replay:FILE: no file given" : "";
  if (kind == "udp") {
    if (rest.empty()) return "udp:[ADDR:]PORT: no port given";
    return parse_problem(rest, [](const std::string& s) { net::parse_bind_spec(s); });
  }
  if (kind == "reactor") {
#if KATA_WITH_REACTOR
    return parse_problem(rest, [](const std::string& s) {
      if (!s.empty()) reactor::parse_usb_device_id(s);
    });
#else
    return "reactor: this kata was built without the ReActor driver (libusb-1.0 missing)";
#endif
  }
  if (rest.empty()) return "natnet:SERVER[:COMMAND_PORT]: no server given";
  return parse_problem(rest, [](const std::string& s) { natnet_source_options(s, NatNetSpec{}); });
}

std::string sink_spec_problem(const std::string& spec) {
  const auto [kind, rest] = split_kind(spec);
  if (!is_kind(kSinkKinds, kind)) return "'" + spec + "': expected " + kind_forms(kSinkKinds);
  if (kind == "udp" || kind == "osc") {
#if !KATA_WITH_OSC
    if (kind == "osc") return "osc: this kata was built without OSC (liblo-dev missing)";
#endif
    if (rest.empty()) return kind + ":HOST:PORT: no destination given";
    return parse_problem(rest, [](const std::string& s) { net::parse_host_port(s); });
  }
  if (kind == "serial") {
    if (rest.empty()) return "serial:DEVICE[@BAUD]: no device given";
    return parse_problem(rest, [](const std::string& s) { serial::parse_serial_spec(s); });
  }
#if !KATA_WITH_WEB
  return "ws: this kata was built without the web display (libcivetweb-dev missing)";
#else
  if (rest.empty()) return "ws:[ADDR:]PORT: no port given";
  return parse_problem(rest, [](const std::string& s) { net::parse_bind_spec(s); });
#endif
}

std::string gpio_spec_problem(const std::string& spec) {
#if KATA_WITH_GPIO
  return parse_problem(spec, [](const std::string& s) { parse_gpio_spec(s); });
#else
  (void)spec;
  return "this kata was built without GPIO support (libgpiod-dev missing)";
#endif
}

std::string replay_options_problem(const EngineSpec& o) {
  if (split_kind(o.source).first == "replay" || (o.replay_pace == "file" && !o.replay_loop)) return {};
  return "--replay-pace and --replay-loop apply to --source replay:FILE only";
}

std::unique_ptr<MocapSource> open_source(const EngineSpec& o, const SourceWants& wants, Clock& clock, bool& pulled) {
  if (const std::string problem = source_spec_problem(o.source); !problem.empty())
    throw std::invalid_argument("--source " + problem);
  if (const std::string problem = replay_options_problem(o); !problem.empty()) throw std::invalid_argument(problem);
  const auto [kind, rest] = split_kind(o.source);
  pulled = false;
  if (kind == "replay") {
    ReplayOptions options;
    // The frames the tables were trained at, as kata eval plays them; else the file's.
    if (wants.replay_rate_hz > 0.0) options.rate_hz = wants.replay_rate_hz;
    options.loop = o.replay_loop;
    pulled = o.replay_pace == "loop";
    options.pacing = pulled ? ReplayPacing::kPulledByLoop : ReplayPacing::kOwnRate;
    if (!o.skeleton.empty()) options.read.skeleton = o.skeleton;
    return std::make_unique<ReplaySource>(rest, wants.labels, clock, options);
  }
  if (kind == "udp") {
    if (wants.labels.empty()) {
      throw std::invalid_argument(
          "--source udp: KMRK datagrams carry no labels; give --tables, whose user markers "
          "name the datagrams' markers in order");
    }
    MarkerLayout layout;
    layout.labels = wants.labels;  // KMRK carries no labels: markers in the tables' order
    return std::make_unique<net::UdpMarkerSource>(net::parse_bind_spec(rest), layout, clock);
  }
  const std::string name = "--source " + o.source;
  if (kind == "reactor") {
#if KATA_WITH_REACTOR
    reactor::ReactorSourceConfig config;
    if (!rest.empty()) config.usb.id = reactor::parse_usb_device_id(rest);
    // A device not there yet (a kiosk switched on before it, a slow enumeration) is
    // waited for: the loop runs and sends no-input packets, and the device is taken the
    // moment it appears, as after an unplug.
    config.require_device = false;
    auto device = std::make_unique<reactor::ReactorSource>(config, clock);
    if (!device->streaming()) {
      std::fprintf(stderr, "kata: waiting for the ReActor (%s); it is taken when it appears\n",
                   device->last_problem().c_str());
    }
    return mapped_if_wanted(std::move(device), wants, name);
#endif
  }
  if (kind == "natnet") {
    // The server's markers are named "Asset:Marker".
    const natnet::NatNetSourceOptions options = natnet_source_options(rest, o.natnet);
    auto open = [options, wants, name, &clock] {
      return mapped_if_wanted(std::make_unique<natnet::NatNetSource>(options, clock), wants, name);
    };
    try {
      return open();
    } catch (const natnet::NatNetServerAbsent& e) {
      if (!wants.wait_for_server || wants.labels.empty()) throw;
      // Not there yet (Motive started after the kiosk): the loop runs, sends no-input
      // packets and says it waits; the server is taken when it answers.
      std::fprintf(stderr, "kata: waiting for the NatNet server (%s); it is taken when it answers\n", e.what());
      const std::uint16_t port = options.server.port == 0 ? natnet::kDefaultCommandPort : options.server.port;
      return std::make_unique<DeferredSource>(MarkerLayout{wants.labels},
                                              "the NatNet server " + options.server.host + ":" + std::to_string(port),
                                              open, clock);
    }
  }
  throw std::invalid_argument("--source '" + o.source + "': expected " + kind_forms(kSourceKinds));
}

namespace {

// A queued sink's writer polls its queue this often when it is empty: a packet waits at
// most this long for a browser (a screen refreshes every 7-17 ms).
constexpr std::int64_t kSinkWriterPollNs = 1'000'000;

// One --sink spec opened; a sink that may block comes back as it is (the caller queues it).
std::unique_ptr<PoseSink> open_sink(const std::string& spec, const EngineSpec& o, const Tables& tables, Clock& clock) {
  if (const std::string problem = sink_spec_problem(spec); !problem.empty())
    throw std::invalid_argument("--sink " + problem);
  const auto [kind, rest] = split_kind(spec);
  if (kind == "udp") {
    return std::make_unique<net::UdpPoseSink>(net::parse_host_port(rest));
  }
  if (kind == "serial") {
    const serial::SerialSpec serial_spec = serial::parse_serial_spec(rest);
    serial::SerialSinkOptions options;
    options.device = serial_spec.device;
    options.baud = serial_spec.baud;
    return std::make_unique<serial::SerialPoseSink>(options, clock);
  }
  if (kind == "osc") {
#if KATA_WITH_OSC
    return std::make_unique<osc::OscSink>(net::parse_host_port(rest), tables, o.osc_prefix);
#endif
  }
  if (kind == "ws") {
#if KATA_WITH_WEB
    const net::HostPort bind = net::parse_bind_spec(rest);
    web::WebDisplayOptions options;
    options.bind = bind.host;
    options.port = bind.port;
    options.assets = web::web_assets();
    options.actor_json = web::actor_json(tables);
    return std::make_unique<web::WebDisplayServer>(std::move(options));
#endif
  }
  (void)o;
  (void)tables;
  throw std::invalid_argument("--sink '" + spec + "': expected " + kind_forms(kSinkKinds));
}

std::unique_ptr<Gpio> open_gpio(const EngineSpec& o, Clock& clock) {
  if (o.gpio.empty()) return nullptr;
  if (const std::string problem = gpio_spec_problem(o.gpio); !problem.empty())
    throw std::invalid_argument("--gpio: " + problem);
#if KATA_WITH_GPIO
  return std::make_unique<LibgpiodGpio>(parse_gpio_spec(o.gpio), clock);
#else
  (void)clock;
  return nullptr;  // refused above
#endif
}

}  // namespace

std::string kiosk_option_name(std::string_view field) {
  std::string option(field);
  std::replace(option.begin(), option.end(), '_', '-');
  return "--kiosk-" + option;
}

std::string kiosk_options_problem_for_cli(const KioskOptions& options, const Tables& tables) {
  const std::string problem = kiosk_options_problem(options, tables);
  if (problem.empty()) return problem;
  // The problem starts with the field's name, which is the key's: "min_r2: ...".
  const auto colon = problem.find(':');
  if (colon == std::string::npos) return "--kiosk: " + problem;
  // "session_motions[1]: ..." names an entry: the key is the part before '['.
  const std::string entry = problem.substr(0, colon);
  const std::string field = entry.substr(0, entry.find('['));
  const std::string index = entry.substr(field.size());
  return kiosk_option_name(field) + " (config kiosk." + field + ")" + (index.empty() ? "" : " " + index) +
         problem.substr(colon);
}

natnet::NatNetSourceOptions natnet_source_options(const std::string& server, const NatNetSpec& spec) {
  natnet::NatNetSourceOptions options;
  // "HOST" or "HOST:PORT" ("[IPV6]:PORT" is refused below: NatNet is IPv4).
  options.server = server.find(':') == std::string::npos ? net::HostPort{server, natnet::kDefaultCommandPort}
                                                         : net::parse_host_port(server);
  options.local_address = spec.local;
  options.force_unicast = spec.unicast;
  if (spec.up != "y" && spec.up != "z") throw std::invalid_argument("--natnet-up: 'y' or 'z', not '" + spec.up + "'");
  options.server_up = spec.up == "z" ? UpAxis::Z : UpAxis::Y;
  return options;
}

std::vector<std::string> source_names_of(const EngineSpec& o, const std::vector<std::string>& labels) {
  if (o.marker_map.empty()) return labels;
  return source_names_from_file(labels, o.marker_map);
}

void add_natnet_options(CLI::App& command, NatNetSpec& spec) {
  command.add_option("--natnet-local", spec.local,
                     "natnet only: the local interface's IPv4 address, on which the multicast group is joined and "
                     "from which commands are sent (Motive's 'Local Interface' seen from this host); default: any");
  command.add_flag("--natnet-unicast", spec.unicast,
                   "natnet only: read frames as unicast (sent to this client, kept alive by keep-alives) whatever "
                   "the server's info says");
  command.add_option("--natnet-up", spec.up, "natnet only: the up axis Motive streams (its 'Up Axis' setting): y or z")
      ->check(CLI::IsMember({"y", "z"}))
      ->capture_default_str();
}

void add_marker_map_option(CLI::App& command, EngineSpec& spec) {
  command
      .add_option("--marker-map", spec.marker_map,
                  "TOML file naming the source's marker for a tables' marker, \"TABLE\" = \"SOURCE\", where the labels "
                  "differ by more than a subject or asset prefix (docs/sources.md)")
      ->check(CLI::ExistingFile);
}

void add_engine_options(CLI::App& command, EngineSpec& spec, const std::string& source_help) {
  command.add_option("--tables", spec.tables, "tables file written by kata train")
      ->required()
      ->check(CLI::ExistingFile);
  command.add_option("--source", spec.source, source_help)->required();
  command.add_option("--skeleton", spec.skeleton, "ASF skeleton of a replayed .amc file")->check(CLI::ExistingFile);
  add_marker_map_option(command, spec);
  command.add_flag("--output-thread", spec.output_thread,
                   "send pose packets from the output thread (through a queue) even where the sink never blocks; "
                   "by default control sends UDP and serial packets itself right after the step (docs/realtime.md)");
  command
      .add_option("--cpu-latency-us", spec.cpu_latency_us,
                  "while running, keep every CPU out of idle states that take longer than this to leave (a PM QoS "
                  "request on /dev/cpu_dma_latency, as cyclictest makes with 0): a thread woken by its timer finds "
                  "its CPU awake, for the power deeper idle saves; needs root (said, not fatal, when refused). "
                  "Default: no request")
      ->check(number_in(0, 100000));
  command.add_option("--recogniser", spec.recogniser, "recogniser: instant, one_pass_dp or smoothed")
      ->check(CLI::IsMember(kRecognisers))
      ->capture_default_str();
  command.add_option("--retriever", spec.retriever, "retrieval rule: nearest, pq or predicted")
      ->check(CLI::IsMember(kRetrievers))
      ->capture_default_str();
}

EngineRuntime::EngineRuntime(const EngineSpec& spec)
    : tables_(read_tables(spec.tables)), cpu_latency_us_(spec.cpu_latency_us) {
  source_ = open_source(spec, SourceWants{source_names_of(spec, tables_.user_markers), tables_.rate_hz, true}, clock_,
                        pulled_);
  if (dynamic_cast<const DeferredSource*>(source_.get()) != nullptr)
    also_allocating_ = "the thread that waits for the NatNet server";
  if (spec.sinks.empty()) throw std::invalid_argument("no --sink given");
  // Half a second of frames and packets may queue between threads (at least 8): a
  // thread held off by the system that long loses nothing; beyond, drops are counted.
  const auto half_second = static_cast<std::size_t>(spec.rate_hz / 2.0 + 0.5);
  const std::size_t queue_capacity =
      spec.queue_capacity != 0 ? spec.queue_capacity : (half_second > 8 ? half_second : 8);
  for (const std::string& sink_spec : spec.sinks) {
    OpenSink open{sink_spec, open_sink(sink_spec, spec, tables_, clock_), nullptr};
#if KATA_WITH_WEB
    if (const auto* web = dynamic_cast<const web::WebDisplayServer*>(open.sink.get())) {
      web_port_ = web->port();
      also_allocating_ = "the web server's threads";
    }
#endif
    // Twice the loop's queue (each period may send a pose and a move event).
    if (!open.sink->never_blocks())
      open.queued = std::make_unique<QueuedSink>(*open.sink, 2 * queue_capacity, clock_, kSinkWriterPollNs);
    sinks_.push_back(std::move(open));
  }
  if (sinks_.size() == 1 && !sinks_.front().queued) {
    loop_sink_ = sinks_.front().sink.get();
  } else {
    std::vector<PoseSink*> outer;
    for (OpenSink& open : sinks_) outer.push_back(&open.outer());
    fanout_ = std::make_unique<SinkFanout>(std::move(outer), &clock_);
    loop_sink_ = fanout_.get();
  }
  gpio_ = open_gpio(spec, clock_);

  FrameStepParams params;
  params.recogniser.kind = kRecognisers.at(spec.recogniser);
  params.retriever.kind = kRetrievers.at(spec.retriever);
  step_ = std::make_unique<FrameStep>(tables_, params);
  // A step of its own, so that the loop's starts fresh: ten seconds of frames at the
  // tables' rate (at least 100), timed before anything runs.
  step_work_ = measure_step_work(tables_, params, clock_,
                                 std::max<std::size_t>(100, static_cast<std::size_t>(10.0 * tables_.rate_hz)));
  step_work_problem_ = kata::step_work_problem(
      step_work_, spec.unpaced ? 0 : static_cast<std::int64_t>(std::llround(1e9 / spec.rate_hz)));

  ControlLoopOptions options;
  options.rate_hz = spec.rate_hz;
  options.unpaced = spec.unpaced;
  options.source_paced_by_loop = pulled_;
  options.send_on_control = loop_sink_->never_blocks() && !spec.output_thread;
  options.max_frames = spec.frames;
  options.wake_samples_kept = spec.wake_samples_kept;
  options.frame_queue_capacity = queue_capacity;
  options.packet_queue_capacity = options.frame_queue_capacity;
  if (spec.control && !spec.kiosk) {
    throw std::invalid_argument("the --control-* options need --kiosk: without the kiosk there is nothing to command");
  }
  if (spec.kiosk) {
    const std::string problem = kiosk_options_problem_for_cli(spec.kiosk_options, tables_);
    if (!problem.empty()) throw std::invalid_argument(problem);
    trainer_ = std::make_unique<CalibrationTrainer>(tables_, spec.kiosk_options, params);
    auto kiosk = std::make_unique<KioskProcessor>(tables_, spec.kiosk_options, params, *trainer_, clock_.now_ns());
    kiosk_ = kiosk.get();
    processor_ = std::move(kiosk);
    if (spec.control)
      control_port_ = std::make_unique<ControlPort>(spec.control_options, net::deliver_to_queue(kiosk_->commands()));
  } else {
    processor_ = std::make_unique<StepProcessor>(*step_);
  }
  loop_ = std::make_unique<ControlLoop>(*source_, *processor_, *loop_sink_, clock_, gpio_.get(), options);
}

const LatencyHistogram& EngineRuntime::sink_latency(std::size_t i) const noexcept {
  if (sinks_[i].queued) return sinks_[i].queued->latency();
  if (fanout_) return *fanout_->latency(i);
  return loop_->latency(LoopLatency::kStepEndToWritten);
}

EngineRuntime::~EngineRuntime() {
  // Threads still running (start() succeeded, join() never came: an exception) are
  // told to stop and joined before what they use goes away.
  if (!threads_.empty() || !auxiliary_.empty() || !writers_.empty()) {
    loop_->request_stop();
    join();
  }
  defer_link_log(false);  // also when start() failed before its first thread
}

RealtimeReport EngineRuntime::start(double stats_s, StatsLineFn emit, std::function<void()> control_body) {
  // Everything is allocated: lock it in and start the threads from the one table.
  RealtimeReport report = lock_and_prefault_memory(256 * 1024, 8 * 1024 * 1024);
  if (cpu_latency_us_ >= 0) cpu_latency_ = CpuLatencyRequest(cpu_latency_us_, report);
  // From here the adapters' fault lines are queued, not written from their threads
  // (link_log.hpp); housekeeping writes them, and join() the rest.
  defer_link_log(true);
  ControlLoop& loop = *loop_;
  if (!control_body) control_body = [&loop] { loop.run_control(); };
  // Each of the loop's threads runs its body through this, which first switches its own
  // allocation counting on when asked (count_loop_thread_allocations).
  const bool count = count_loop_threads_;
  auto counted = [count](std::function<void()> body) {
    return [count, body = std::move(body)] {
      if (count) set_thread_allocation_counting(true);
      body();
    };
  };
  // Control first and housekeeping last: should a thread fail to start, every one
  // already running ends once stopped (output ends after control, housekeeping after
  // both), so the destructor's join cannot hang.
  threads_.push_back(RealtimeThread::start(thread_spec(ThreadRole::kControl), counted(std::move(control_body))));
  threads_.push_back(RealtimeThread::start(thread_spec(ThreadRole::kOutput), counted([&loop] { loop.run_output(); })));
  if (!pulled_) {
    threads_.push_back(
        RealtimeThread::start(thread_spec(ThreadRole::kAcquisition), counted([&loop] { loop.run_acquisition(); })));
  }
  threads_.push_back(RealtimeThread::start(thread_spec(ThreadRole::kHousekeeping),
                                           [&loop, stats_s, emit] { loop.run_housekeeping(stats_s, emit); }));
  // Started after the loop's, so a failure here leaves only threads that end with the run
  // or that join() stops.
  for (OpenSink& open : sinks_) {
    if (!open.queued) continue;
    QueuedSink& queued = *open.queued;
    writers_.push_back(RealtimeThread::start(thread_spec(ThreadRole::kSinkWriter), [&queued] { queued.run(); }));
  }
  if (trainer_) {
    CalibrationTrainer& trainer = *trainer_;
    auxiliary_.push_back(RealtimeThread::start(thread_spec(ThreadRole::kTraining), [this, &trainer] {
      // Training allocates and may run out of memory: the kiosk then times the
      // calibration out to the default tables (training_timeout_s); the run goes on.
      try {
        trainer.run(clock_);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "kata run: the kiosk's trainer stopped: %s\n", e.what());
      }
    }));
  }
  if (control_port_) {
    net::UdpControlReceiver& receiver = control_port_->receiver();
    auxiliary_.push_back(RealtimeThread::start(thread_spec(ThreadRole::kControlPort), [&loop, &receiver] {
      // Wakes on a datagram at once; the timeout only bounds noticing the run's end.
      while (!loop.finished()) receiver.wait_and_poll(100'000'000);
    }));
  }
  for (const RealtimeThread& t : threads_) report.merge(t.report());
  for (const RealtimeThread& t : auxiliary_) report.merge(t.report());
  for (const RealtimeThread& t : writers_) report.merge(t.report());
  return report;
}

void EngineRuntime::join() {
  for (RealtimeThread& t : threads_) t.join();
  threads_.clear();
  if (trainer_) trainer_->request_stop();
  for (RealtimeThread& t : auxiliary_) t.join();
  auxiliary_.clear();
  // The loop has sent its last packet: the writers write what is queued, then end.
  for (OpenSink& open : sinks_) {
    if (open.queued) open.queued->stop();
  }
  for (RealtimeThread& t : writers_) t.join();
  writers_.clear();
  defer_link_log(false);  // writes what is still queued
}

}  // namespace kata::cli
