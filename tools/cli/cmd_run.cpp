// kata run: the real-time engine. Loads the tables, opens the source and the sink the
// command line (and the --config file under it) names, wires them to the control loop
// (engine/loop) and runs its threads with the real-time settings of platform/linux
// (tools/run/engine_runtime) until the source ends, --frames are stepped, or
// SIGINT/SIGTERM arrives; then prints the final stats. Meanwhile the main thread
// supervises: it tells the service manager READY=1 once the first period ran, feeds
// its watchdog only while the loop is healthy (engine/loop/loop_health.hpp) and says
// STOPPING=1 at the end; housekeeping sends the status line (service_status.hpp).
#include <array>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "engine/kiosk/kiosk_options.hpp"
#include "engine/kiosk/kiosk_processor.hpp"
#include "engine/loop/loop_health.hpp"
#include "hal/net/endpoint.hpp"
#include "platform/linux/service_notifier.hpp"
#include "platform/linux/stop_signals.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"
#include "tools/instrument/allocation_counter.hpp"
#include "tools/run/config_file.hpp"
#include "tools/run/control_port.hpp"
#include "tools/run/engine_runtime.hpp"
#include "tools/run/link_kinds.hpp"
#include "tools/run/service_status.hpp"
#if KATA_WITH_OSC
#include "hal/osc/osc_sink.hpp"
#endif

namespace kata::cli {
namespace {

// The tables a configuration file may group options under ([replay] pace = "loop").
// The kiosk's options, named --kiosk-*, belong in [kiosk], the control port's in [control].
const std::vector<std::string> kConfigSections{"replay", "kiosk", "control"};

struct RunOptions {
  EngineSpec engine;
  // The control port's options as given (turned into engine.control_options once read).
  std::string control_bind;
  std::vector<std::string> control_peers;
  std::string control_key;
  double control_window_s = 30.0;
  double stats_s = 5.0;
  std::string config;
  bool check_config = false;
  std::string status = "stderr";
  std::string status_bind;
};

// The supervisor's window: how often health is judged and, when healthy, the watchdog
// fed. At most a second, and at most half the manager's watchdog timeout, so one
// healthy window always falls inside it.
std::int64_t supervision_window_ns(std::int64_t watchdog_ns) {
  constexpr std::int64_t kSecond = 1'000'000'000;
  return watchdog_ns > 0 && watchdog_ns / 2 < kSecond ? watchdog_ns / 2 : kSecond;
}

// The status line's mode with the kiosk: its mode, and what it is doing in it
// ("calibrate (recording motion 1/2)", "play (visitor tables)"). Housekeeping's only.
ModeSource kiosk_mode_source(const KioskProcessor& kiosk) {
  auto text = std::make_shared<std::array<char, 128>>();
  return [&kiosk, text]() -> const char* {
    const KioskStatus s = kiosk.status();
    switch (s.mode) {
      case KioskMode::kAttract: std::snprintf(text->data(), text->size(), "attract"); break;
      case KioskMode::kCalibrate:
        std::snprintf(text->data(), text->size(), "calibrate (%s motion %u)", describe(s.phase),
                      static_cast<unsigned>(s.calibration_index) + 1u);
        break;
      case KioskMode::kPlay:
        // Which tables play: the visitor's own, or the installation's, and why (no
        // calibration asked for, or the calibration's fallback).
        if (s.visitor_tables) {
          std::snprintf(text->data(), text->size(), "play (visitor tables)");
        } else if (s.outcome == CalibrationOutcome::kNone || s.outcome == CalibrationOutcome::kAbandoned) {
          std::snprintf(text->data(), text->size(), "play (installation tables)");
        } else {
          std::snprintf(text->data(), text->size(), "play (installation tables; %s)", describe(s));
        }
        break;
    }
    return text->data();
  };
}

// "control accepted 1 rejected 2 (bad-mac 2)": the control port's counters, the
// rejections by kind when there are any.
ModeSource control_counts_source(const net::UdpControlReceiver& receiver) {
  static constexpr const char* kShortNames[net::kControlRejectionKinds] = {
      "unknown-peer", "malformed", "bad-mac", "unknown-command", "replayed", "stale", "dropped", "receive-error"};
  auto text = std::make_shared<std::array<char, 256>>();
  return [&receiver, text]() -> const char* {
    const net::ControlReceiverCounters c = receiver.counters();
    std::uint64_t rejected = 0;
    for (const std::uint64_t n : c.rejected) rejected += n;
    char* out = text->data();
    std::size_t left = text->size();
    auto append = [&out, &left](int n) {
      const std::size_t used = n < 0 ? 0 : static_cast<std::size_t>(n) < left ? static_cast<std::size_t>(n) : left - 1;
      out += used;
      left -= used;
    };
    append(std::snprintf(out, left, "control accepted %llu rejected %llu", static_cast<unsigned long long>(c.accepted),
                         static_cast<unsigned long long>(rejected)));
    const char* separator = " (";
    for (std::size_t k = 0; k < net::kControlRejectionKinds; ++k) {
      if (c.rejected[k] == 0) continue;
      append(std::snprintf(out, left, "%s%s %llu", separator, kShortNames[k],
                           static_cast<unsigned long long>(c.rejected[k])));
      separator = " ";
    }
    if (rejected != 0) append(std::snprintf(out, left, ")"));
    return text->data();
  };
}

// The status line's sink field with several sinks: "ok", or "failing (SPEC, ...)" naming
// each sink that lost packets (to its link or its full queue) since the last line.
// Housekeeping's: formats into a buffer of its own, no allocation per call.
ModeSource sink_state_source(const EngineRuntime& engine) {
  struct State {
    std::vector<std::uint64_t> last_lost;
    std::array<char, 512> text{};
  };
  auto state = std::make_shared<State>();
  state->last_lost.assign(engine.sink_count(), 0);
  return [&engine, state]() -> const char* {
    char* out = state->text.data();
    std::size_t left = state->text.size();
    int failing = 0;
    for (std::size_t i = 0; i < engine.sink_count(); ++i) {
      const SinkCounters c = engine.sink_counters(i);
      const std::uint64_t lost = c.failures + c.queue_drops;
      if (lost != state->last_lost[i]) {
        const int n =
            std::snprintf(out, left, "%s%s", failing++ == 0 ? "failing (" : ", ", engine.sink_spec(i).c_str());
        if (n > 0 && static_cast<std::size_t>(n) < left) {
          out += n;
          left -= static_cast<std::size_t>(n);
        }
      }
      state->last_lost[i] = lost;
    }
    if (failing == 0) return "ok";
    std::snprintf(out, left, ")");
    return state->text.data();
  };
}

std::string joined_sinks(const std::vector<std::string>& sinks) {
  std::string text;
  for (const std::string& sink : sinks) text += (text.empty() ? "" : " + ") + sink;
  return text;
}

void run(const RunOptions& o) {
  ServiceNotifier notifier;
  // Declared before the engine, so it outlives the housekeeping thread that reports
  // through it even when an exception unwinds (the engine joins its threads first).
  std::unique_ptr<StatusReporter> status;
  EngineRuntime engine(o.engine);
  ControlLoop& loop = engine.loop();
  status = std::make_unique<StatusReporter>(parse_status_destination(o.status), o.status_bind, loop, notifier,
                                            &engine.source());
  StatusReporter& reporter = *status;
  if (const KioskProcessor* kiosk = engine.kiosk()) reporter.set_mode_source(kiosk_mode_source(*kiosk));
  if (engine.sink_count() > 1) reporter.set_sink_source(sink_state_source(engine));
  if (const ControlPort* port = engine.control_port()) {
    reporter.set_extra_source(control_counts_source(port->receiver()));
    std::fprintf(stderr, "kata run: control datagrams on %s:%u\n", o.engine.control_options.receiver.bind.host.c_str(),
                 static_cast<unsigned>(port->receiver().bound_port()));
  }
  StatusReporter::activate(&reporter);
  install_stop_signal_handlers();
  // With the kiosk (whose trainer allocates by design on its own thread) or a sink whose
  // server does (ws:), the frame path's threads count their own allocations from their
  // start; otherwise the whole process, from below.
  const bool count_loop_threads = o.engine.kiosk || engine.also_allocating() != nullptr;
  if (count_loop_threads) {
    reset_allocation_count();
    engine.count_loop_thread_allocations();
  }
  std::fprintf(stderr, "kata run: the frame step, measured on the tables' poses: %s\n",
               step_work_text(engine.step_work()).c_str());
  if (!engine.step_work_problem().empty())
    std::fprintf(stderr, "kata run: warning: %s\n", engine.step_work_problem().c_str());
  const RealtimeReport report = engine.start(o.stats_s, &StatusReporter::emit_to_active);
  // Said once; the run goes on with whatever was granted.
  std::fprintf(stderr, "kata run: %s\n", report.summary().c_str());
  const std::string sinks = joined_sinks(o.engine.sinks);
  std::fprintf(stderr, "kata run: running at %.6g Hz: %s -> %s (Ctrl-C stops)\n", o.engine.rate_hz,
               o.engine.source.c_str(), sinks.c_str());
  if (engine.web_port() != 0) {
    std::fprintf(stderr, "kata run: web display on port %u (http://ADDR:%u/)\n",
                 static_cast<unsigned>(engine.web_port()), static_cast<unsigned>(engine.web_port()));
  }
  if (reporter.local_address()[0] != '\0') {
    std::fprintf(stderr, "kata run: status lines to %s from %s\n", o.status.c_str(), reporter.local_address());
  }

  // From here on the frame path allocates nothing; the whole process is counted unless
  // the frame path's threads count their own (above).
  if (!count_loop_threads) {
    reset_allocation_count();
    set_allocation_counting(true);
  }

  MonotonicClock& clock = engine.clock();
  LoopHealth health(o.engine.unpaced ? 0.0 : o.engine.rate_hz);
  const std::int64_t window_ns = supervision_window_ns(notifier.watchdog_timeout_ns());
  bool ready = false, stopping = false, healthy = true;
  std::int64_t next_check_ns = 0;
  char text[256];
  while (!loop.finished()) {
    if (stop_requested()) loop.request_stop();
    const std::int64_t now = clock.now_ns();
    if (!ready && loop.stats().periods > 0) {
      std::snprintf(text, sizeof text, "running at %.6g Hz: %s -> %s", o.engine.rate_hz, o.engine.source.c_str(),
                    sinks.c_str());
      notifier.ready(text);
      health.start(loop.stats(), now);
      next_check_ns = now + window_ns;
      ready = true;
    }
    if (!stopping && (stop_requested() || loop.control_done())) {
      notifier.stopping(stop_requested() ? "stopping: signal" : "stopping: the run has ended");
      stopping = true;
    }
    // Once stopping, nothing is judged: no keep-alive, and STATUS stays "stopping".
    if (ready && !stopping && now >= next_check_ns) {
      const LoopHealthVerdict verdict = health.evaluate(loop.stats(), loop.control_done(), now);
      if (verdict.healthy) {
        notifier.watchdog();
      } else {
        format_health(verdict, text, sizeof text);
        notifier.status(text);
      }
      if (verdict.healthy != healthy) {
        if (verdict.healthy) format_health(verdict, text, sizeof text);
        std::fprintf(stderr, "kata run: %s%s\n", text, verdict.healthy ? "" : " (watchdog not fed)");
      }
      healthy = verdict.healthy;
      next_check_ns = now + window_ns;
    }
    clock.sleep_until(clock.now_ns() + 20'000'000);
  }
  if (!stopping) notifier.stopping("stopping: the run has ended");
  set_allocation_counting(false);
  const std::uint64_t allocations = allocation_count();
  engine.join();
  StatusReporter::activate(nullptr);

  char line[512];
  format_stats_line(loop.stats(), line, sizeof line);
  const int signal = stop_signal();
  std::printf("final %s\n", line);
  // The one line tests read: "allocations after start: N", then what was counted.
  std::string counted = malloc_counted() ? "" : " operator new (malloc not counted in this build)";
  if (count_loop_threads) {
    counted += std::string(" (the frame path's threads; not counted, allocating by design: ") +
               (o.engine.kiosk ? "the kiosk's trainer" : engine.also_allocating()) + ")";
  }
  std::printf("allocations after start: %llu%s\n", static_cast<unsigned long long>(allocations), counted.c_str());
  if (const ControlPort* port = engine.control_port()) {
    // The control port's final counts (the status lines' are up to --stats old).
    std::printf("%s\n", control_counts_source(port->receiver())());
  }
  for (std::size_t i = 0; i < engine.sink_count(); ++i) {
    const SinkCounters c = engine.sink_counters(i);
    std::printf("sink %s: packets %llu failures %llu queue drops %llu reopens %llu\n", engine.sink_spec(i).c_str(),
                static_cast<unsigned long long>(c.packets), static_cast<unsigned long long>(c.failures),
                static_cast<unsigned long long>(c.queue_drops), static_cast<unsigned long long>(c.reopens));
  }
  if (signal != 0) std::printf("stopped by signal %d\n", signal);
  std::fflush(stdout);
}

// Spec checks as CLI11 validators, so a bad spec is refused the same way from the
// command line and from the configuration file (there with the key's file:line).
CLI::Validator source_spec() {
  return CLI::Validator([](std::string& spec) { return source_spec_problem(spec); }, "SOURCE");
}

CLI::Validator sink_spec() {
  return CLI::Validator([](std::string& spec) { return sink_spec_problem(spec); }, "SINK");
}

CLI::Validator gpio_spec() {
  return CLI::Validator([](std::string& spec) { return gpio_spec_problem(spec); }, "CHIP:BUTTON,LED,PIN");
}

CLI::Validator osc_prefix_spec() {
  return CLI::Validator(
      [](std::string& prefix) {
#if KATA_WITH_OSC
        return osc::address_prefix_problem(prefix);
#else
        (void)prefix;
        return std::string();  // no OSC sink to use it: --sink osc: says so
#endif
      },
      "PREFIX");
}

CLI::Validator status_spec() {
  return CLI::Validator(
      [](std::string& spec) {
        if (spec == "stderr" || spec == "journal") return std::string();
        if (spec.rfind("udp:", 0) != 0) return "'" + spec + "': expected " + kind_forms(kStatusKinds);
        return parse_problem(spec.substr(4), [](const std::string& s) { net::parse_host_port(s); });
      },
      "DEST");
}

// Options that do not go together, found once the command line and the configuration
// file were both read: with a file, the configuration is refused (exit 1, as for its
// other problems, which the unit does not restart); without one, the command line (a
// usage error, 2).
[[noreturn]] void refuse_options(const RunOptions& o, const std::string& what) {
  if (!o.config.empty()) throw std::invalid_argument(what);
  throw usage_error(what);
}

// --tables, --source and --sink may come from the configuration: checked once both
// were read.
void check_required(const RunOptions& o) {
  std::string missing;
  if (o.engine.tables.empty()) missing += " --tables (key 'tables')";
  if (o.engine.source.empty()) missing += " --source (key 'source')";
  if (o.engine.sinks.empty()) missing += " --sink (key 'sink')";
  if (!missing.empty()) refuse_options(o, "kata run needs" + missing + ", on the command line or in the --config file");
}

CLI::Validator bind_spec() {
  return CLI::Validator(
      [](std::string& spec) { return parse_problem(spec, [](const std::string& s) { net::parse_bind_spec(s); }); },
      "ADDR:PORT");
}

CLI::Validator peer_spec() {
  return CLI::Validator(
      [](std::string& spec) { return parse_problem(spec, [](const std::string& s) { net::parse_control_peer(s); }); },
      "ADDR[:PORT]");
}

// The kiosk's options, one per KioskOptions field, named after it (docs/kiosk.md). The
// session's motions are judged against the tables when they are read.
void add_kiosk_options(CLI::App& command, EngineSpec& e) {
  // "--kiosk-enabled" first, so its configuration key is kiosk.enabled (a top-level
  // `kiosk = true` could not stand beside the [kiosk] table in TOML).
  command.add_flag("--kiosk-enabled,--kiosk", e.kiosk,
                   "run the kiosk (docs/kiosk.md) instead of the plain frame step: ATTRACT plays the actor's motions "
                   "(demo poses), the button or a control datagram starts a session, CALIBRATE trains the visitor's "
                   "tables on a thread of its own, PLAY steps them; in the configuration: [kiosk] enabled = true");
  KioskOptions& k = e.kiosk_options;
  command
      .add_option("--kiosk-play-first", k.play_first,
                  "true: the button in ATTRACT starts PLAY at once on the installation's tables (pooled from many "
                  "people) and the button in PLAY starts a calibration that refines them for the visitor; false: "
                  "every session calibrates first")
      ->capture_default_str();
  command.add_option("--kiosk-session-motions", k.session_motions,
                     "installation motion ids a visitor calibrates, in order (default: every motion)");
  // The kiosk's numbers, each with its unit in its name; defaults from KioskOptions, the
  // ranges and help from kiosk_numbers() (so a bad value, typed or in a configuration
  // file, is refused with the others at its place, before anything opens).
  for (const KioskNumber& number : kiosk_numbers()) {
    command.add_option(kiosk_option_name(number.field), k.*number.member, number.what)
        ->check(number.above_low ? number_above(number.low, number.high) : number_in(number.low, number.high))
        ->capture_default_str();
  }
}

// The control port's options (docs/control.md): need --kiosk.
void add_control_options(CLI::App& command, RunOptions& o) {
  command
      .add_option("--control-bind", o.control_bind,
                  "[ADDR:]PORT the control port binds (a bare port: 127.0.0.1; 0.0.0.0:PORT for every interface): "
                  "signed control datagrams from kata "
                  "control start/attract reach the kiosk; needs --kiosk and --control-key")
      ->check(bind_spec());
  command
      .add_option("--control-peer", o.control_peers,
                  "a numeric address, optionally with :PORT, allowed to send commands (repeatable; default this "
                  "host only: 127.0.0.1 and ::1)")
      ->check(peer_spec());
  command.add_option("--control-key", o.control_key, "the key file (64-128 hex digits, readable by kata's user only)");
  command
      .add_option("--control-window-s", o.control_window_s,
                  "freshness window (s): a datagram signed further from this host's clock is refused")
      ->capture_default_str()
      ->check(number_above(0.0, 3600.0));
}

// The kiosk's values without the kiosk are refused, as the control port's are: they
// would be ignored, and a typo'd `enabled` would go unnoticed.
void refuse_kiosk_values_without_kiosk(CLI::App& command, const RunOptions& o) {
  if (o.engine.kiosk) return;
  for (const CLI::Option* option : command.get_options()) {
    const std::string& name = option->get_name();
    if (name.rfind("--kiosk-", 0) == 0 && name != "--kiosk-enabled" && option->count() > 0) {
      refuse_options(o, name +
                            " (the [kiosk] table) needs --kiosk ([kiosk] enabled = true): without the kiosk it "
                            "would be ignored");
    }
  }
}

// The control port from its options once both the command line and the file were
// read; refused without the kiosk (nothing to command) or without a bind or key.
void resolve_control(CLI::App& command, RunOptions& o) {
  bool given = false;
  for (const char* name : {"--control-bind", "--control-peer", "--control-key", "--control-window-s"}) {
    if (command.get_option(name)->count() > 0) given = true;
  }
  if (!given) return;
  if (!o.engine.kiosk) {
    refuse_options(o,
                   "--control-bind/--control-peer/--control-key/--control-window-s (the [control] table) need --kiosk "
                   "([kiosk] enabled = true): without the kiosk there is nothing to command");
  }
  if (o.control_bind.empty() || o.control_key.empty()) {
    refuse_options(o,
                   "the control port needs both --control-bind (key control.bind) and --control-key "
                   "(key control.key)");
  }
  ControlPortOptions& c = o.engine.control_options;
  c.receiver.bind = net::parse_bind_spec(o.control_bind);
  if (!o.control_peers.empty()) {
    c.receiver.peers.clear();
    for (const std::string& p : o.control_peers) c.receiver.peers.push_back(net::parse_control_peer(p));
  }
  c.receiver.freshness_window_ns = static_cast<std::int64_t>(o.control_window_s * 1e9);
  c.key_path = o.control_key;
  o.engine.control = true;
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "run",
      "Run the real-time engine: live marker frames from --source -> the frame step (recogniser + retrieval rule over "
      "the tables) every control period -> one 48-byte pose packet per period to each --sink (docs/protocol.md; "
      "several "
      "at once: docs/display.md). Before the loop starts it times the frame step on the tables' own poses and "
      "prints its median, p90 and max, with a warning when the p90 takes more than half the period. Threads "
      "for acquisition, control, output and housekeeping get SCHED_FIFO priorities and locked memory when permitted "
      "(without permission kata says so once and runs anyway). Ends when the source ends (a replay without "
      "--replay-loop), after --frames, or on SIGINT/SIGTERM, then prints the final stats line. Every option can also "
      "be given in a --config file (docs/service.md); under systemd (NOTIFY_SOCKET set) it reports READY, STATUS, "
      "STOPPING and feeds the watchdog while the loop is healthy");
  auto o = std::make_shared<RunOptions>();
  EngineSpec& e = o->engine;
  add_engine_options(*command, e,
                     "where frames come from: replay:FILE (any recording kata reads, resampled to the tables' rate, "
                     "markers matched to the tables' user markers by label), udp:[ADDR:]PORT (KMRK datagrams carrying "
                     "the tables' user markers in order; ADDR defaults to 127.0.0.1, 0.0.0.0 for every interface), "
                     "reactor[:VID:PID] (the ReActor over USB, ids in hex; its "
                     "markers matched to the tables' user markers by label) or natnet:SERVER[:COMMAND_PORT] (an "
                     "OptiTrack Motive server, command port 1510 by default; its labelled markers, named "
                     "Asset:Marker, matched to the tables' user markers by label; docs/sources.md). Labels match "
                     "exactly, or without a subject/asset prefix ('male:LFHD' finds 'Bastian:LFHD') when that is "
                     "unique");
  add_natnet_options(*command, e.natnet);
  // Required, but possibly from the configuration file (check_required).
  const std::string required = " (required, here or in the --config file)";
  for (const char* name : {"--tables", "--source"}) {
    CLI::Option* option = command->get_option(name);
    option->required(false)->description(option->get_description() + required);
  }
  command->get_option("--source")->check(source_spec());
  command
      ->add_option("--sink", e.sinks,
                   "where pose packets and move events go; give it more than once for several at once, each "
                   "getting every packet, none able to delay another (docs/display.md): udp:HOST:PORT (one packet "
                   "per datagram), serial:DEVICE[@BAUD] (raw termios, COBS frames ended by 0x00; default 115200 "
                   "baud), osc:HOST:PORT (OSC messages PREFIX/pose and PREFIX/move, docs/protocol.md) or "
                   "ws:[ADDR:]PORT (the web display at http://ADDR:PORT/ and the packets on its WebSocket /pose; "
                   "ADDR defaults to 127.0.0.1)" +
                       required)
      ->check(sink_spec())
      ->take_all()
      ->allow_extra_args(false);
  command
      ->add_option("--osc-prefix", e.osc_prefix,
                   "the address prefix of the OSC sink's messages ('' for /pose and /move)")
      ->capture_default_str()
      ->check(osc_prefix_spec());
  command->add_option("--rate", e.rate_hz, "control periods (= packets) per second")
      ->capture_default_str()
      ->check(loop_rate());
  command
      ->add_option("--gpio", e.gpio,
                   "GPIO lines CHIP:BUTTON,LED,PIN (e.g. gpiochip0:17,27,22): the start/mode button (a press "
                   "resets the recognition for a new user), the status LED (on while periods run) and the latency "
                   "pin (toggled each time a packet is sent)")
      ->check(gpio_spec());
  auto* stats = command
                    ->add_option("--stats-s,--stats", o->stats_s,
                                 "seconds between status lines (0: only the final stats line); default 5 with "
                                 "--status stderr, 1 with journal or udp")
                    ->check(number_in(0.0, 86400.0));
  command
      ->add_option("--status", o->status,
                   "where the status line goes (mode, source/sink state, the stats line): stderr, journal (the "
                   "systemd journal) or udp:HOST:PORT (one datagram per line, sent from --status-bind)")
      ->capture_default_str()
      ->check(status_spec());
  command->add_option("--status-bind", o->status_bind,
                      "local address the UDP status socket binds to (default: loopback, so status stays on this "
                      "host unless configured otherwise)");
  command->add_option("--frames", e.frames, "stop after stepping this many frames (0: no limit)")
      ->capture_default_str()
      ->check(number_in(0, 1e15));
  command
      ->add_option("--replay-pace", e.replay_pace,
                   "replay only: 'file' plays frames at the tables' rate on the clock; 'loop' hands one frame to "
                   "each control period, so the file plays at --rate and every frame is stepped exactly once")
      ->check(CLI::IsMember({"file", "loop"}))
      ->capture_default_str();
  command->add_flag("--replay-loop", e.replay_loop, "replay only: start the file again after its last frame");
  add_kiosk_options(*command, e);
  add_control_options(*command, *o);
  command
      ->add_option("--config", o->config,
                   "TOML file holding any of these options, each under the key of its long name with '_' for "
                   "'-' (rate = 60, status = \"journal\"), the replay options in a [replay] table (pace, loop), the "
                   "kiosk's in [kiosk] (enabled, min_r2, ...), the control "
                   "port's in [control] (bind, peer, key, window_s); "
                   "the command line overrides the file. Every bad key (unknown, wrong type, impossible value) is "
                   "reported with FILE:LINE:COLUMN, all of them, and nothing runs")
      ->check(CLI::ExistingFile);
  command->add_flag("--check-config", o->check_config,
                    "only check the options and the --config file (keys, types, values), open nothing, and exit");
  command->callback([o, command, stats]() {
    if (!o->config.empty()) throw_if_problems(o->config, apply_config_file(*command, o->config, kConfigSections));
    check_required(*o);
    if (const std::string problem = replay_options_problem(o->engine); !problem.empty()) refuse_options(*o, problem);
    refuse_kiosk_values_without_kiosk(*command, *o);
    resolve_control(*command, *o);
    if (stats->count() == 0 && o->status != "stderr") o->stats_s = 1.0;
    if (o->check_config) {
      if (o->engine.kiosk) {
        // The kiosk's values, without reading the tables (opens nothing): against
        // tables of the most motions, so only whether the session's exist is left to the run.
        Tables any;
        any.motions.resize(kMaxMotions);
        const std::string problem = kiosk_options_problem_for_cli(o->engine.kiosk_options, any);
        if (!problem.empty()) throw std::invalid_argument(problem);
      }
      std::printf("kata run: configuration OK%s%s\n", o->config.empty() ? "" : ": ", o->config.c_str());
      return;
    }
    run(*o);
  });
}

}  // namespace kata::cli
