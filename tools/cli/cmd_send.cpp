// kata send: plays a recording as a live stream, so that integrators can test without
// a capture system and the tests have a second, independent path into kata run:
//  - kmrk: KMRK datagrams (docs/protocol.md) of the --tables' user markers in order,
//    to --to;
//  - natnet: a NatNet 3.0 server whose command port binds --to, streaming the
//    recording's markers as labelled markers of its assets (tools/send/natnet_server).
// Frames go out at --rate (the recording resampled to it; default: its own rate), on
// absolute deadlines of the monotonic clock, from the first frame, or looping, until
// the last frame, --duration-s or SIGINT/SIGTERM.
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "engine/core/resample.hpp"
#include "engine/protocol/marker_datagram.hpp"
#include "engine/tables/tables.hpp"
#include "hal/net/endpoint.hpp"
#include "hal/net/udp_pose_sink.hpp"
#include "platform/linux/monotonic_clock.hpp"
#include "platform/linux/stop_signals.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"
#include "tools/cli/recording_options.hpp"
#include "tools/send/natnet_server.hpp"

namespace kata::cli {
namespace {

struct SendOptions {
  RecordingInput input;
  std::string to;
  std::string format = "kmrk";
  std::string tables;
  double rate_hz = 0.0;
  bool loop = false;
  double duration_s = 0.0;
  bool wait_for_client = false;
  NatNetServerOptions natnet;
};

void run_send(const SendOptions& o) {
  if (o.to.rfind("udp:", 0) != 0) throw usage_error("--to '" + o.to + "': expected udp:HOST:PORT");
  const std::string endpoint = o.to.substr(4);
  Recording recording = o.input.read();
  if (o.format == "kmrk") {
    if (o.tables.empty()) {
      throw usage_error("--format kmrk: give --tables, whose user markers the datagrams carry, in order");
    }
    recording = select_markers(recording, read_tables(o.tables).user_markers);
  } else if (!o.tables.empty()) {
    recording = select_markers(recording, read_tables(o.tables).user_markers);
  }
  if (o.rate_hz > 0.0 && o.rate_hz != recording.rate_hz()) recording = resample(recording, o.rate_hz);
  if (recording.frame_count() == 0) throw std::invalid_argument(o.input.path + ": no frames to send");
  if (recording.marker_count() > kMaxMarkers) {
    throw std::invalid_argument(o.input.path + ": " + std::to_string(recording.marker_count()) +
                                " markers; a stream carries at most " + std::to_string(kMaxMarkers) +
                                " (choose with --tables)");
  }
  std::vector<Frame> frames;
  frames.reserve(recording.frame_count());
  for (std::size_t f = 0; f < recording.frame_count(); ++f) frames.push_back(recording.frame(f));

  MonotonicClock clock;
  std::unique_ptr<NatNetServer> server;
  // KMRK goes out as the pose link does: a datagram each, sent without blocking, a
  // failure (no receiver yet, a full buffer) counted and logged once per kind.
  std::unique_ptr<net::UdpPoseSink> kmrk;
  if (o.format == "natnet") {
    NatNetServerOptions options = o.natnet;
    options.command = net::parse_bind_spec(endpoint);
    server = std::make_unique<NatNetServer>(options, recording.layout(), clock);
    std::fprintf(stderr, "kata send: NatNet 3.0 server, command port %u, frames %s\n", server->command_port(),
                 options.unicast ? "unicast to the clients that connect"
                                 : (options.multicast_group + ":" + std::to_string(options.data_port)).c_str());
  } else {
    kmrk = std::make_unique<net::UdpPoseSink>(net::parse_host_port(endpoint));
  }
  install_stop_signal_handlers();
  const auto period = static_cast<std::int64_t>(1e9 / recording.rate_hz());
  std::fprintf(stderr, "kata send: %s, %zu markers, %zu frames at %g Hz -> %s%s (Ctrl-C stops)\n", o.input.path.c_str(),
               recording.marker_count(), frames.size(), recording.rate_hz(), o.to.c_str(), o.loop ? ", looping" : "");
  if (server && o.wait_for_client) {
    while (server->clients() == 0 && !stop_requested()) server->serve_commands_until(clock.now_ns() + 100'000'000);
  }
  std::int64_t next = clock.now_ns();
  const std::int64_t end = o.duration_s > 0.0 ? next + static_cast<std::int64_t>(o.duration_s * 1e9) : INT64_MAX;
  std::uint64_t sent = 0;
  std::array<std::uint8_t, kMarkerDatagramMaxBytes> datagram{};
  for (std::size_t i = 0; !stop_requested() && next < end; ++i) {
    if (i == frames.size()) {
      if (!o.loop) break;
      i = 0;
    }
    if (server) {
      server->serve_commands_until(next);
    } else {
      clock.sleep_until(next);
    }
    const std::int64_t now = clock.now_ns();
    if (server) {
      server->send_frame(frames[i], static_cast<std::int32_t>(sent), static_cast<double>(sent) / recording.rate_hz(),
                         now);
    } else {
      const std::size_t size = encode_marker_datagram(frames[i], 0, static_cast<std::uint32_t>(sent),
                                                      static_cast<std::uint64_t>(now), datagram);
      kmrk->send({datagram.data(), size});
    }
    ++sent;
    next += period;
  }
  const std::uint64_t failed = server ? server->send_failures() : kmrk->counters().failures;
  std::printf("sent %llu frames of %s at %g Hz (%llu sends failed)\n", static_cast<unsigned long long>(sent),
              o.input.path.c_str(), recording.rate_hz(), static_cast<unsigned long long>(failed));
}

}  // namespace

void add_send_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "send",
      "Play a recording as a live stream, to test an installation without a capture system: KMRK datagrams of the "
      "--tables' user markers (--format kmrk, to --to), or a NatNet 3.0 server (--format natnet: its command port "
      "binds --to; frames multicast to --natnet-group:--natnet-data-port, or unicast to the clients that connect), "
      "which kata run --source natnet: (and any NatNet client) reads. Ends after the last frame, or loops with --loop; "
      "SIGINT/SIGTERM stop it");
  auto o = std::make_shared<SendOptions>();
  o->input.add_as_option(*command, "--from", "the recording to play (any recording kata reads)")->required();
  command->add_option("--to", o->to, "udp:HOST:PORT: the KMRK receiver, or where the NatNet command port binds")
      ->required();
  command->add_option("--format", o->format, "kmrk or natnet")
      ->check(CLI::IsMember({"kmrk", "natnet"}))
      ->capture_default_str();
  command
      ->add_option("--tables", o->tables,
                   "tables file whose user markers are sent, in order (required for kmrk; with natnet, only "
                   "those markers)")
      ->check(CLI::ExistingFile);
  command->add_option("--rate", o->rate_hz, "frames per second, the recording resampled to it (default: its own)")
      ->check(number_above(0.0, 10000.0));
  command->add_flag("--loop", o->loop, "start again after the last frame (frame numbers go on)");
  command->add_option("--duration-s", o->duration_s, "stop after this many seconds of frames")
      ->check(number_above(0.0, 1e7));
  // The NatNet server's options: with --format kmrk they would be ignored, so they are refused.
  std::vector<CLI::Option*> natnet_only;
  natnet_only.push_back(command->add_option("--natnet-group", o->natnet.multicast_group, "natnet: the multicast group")
                            ->capture_default_str());
  natnet_only.push_back(
      command->add_option("--natnet-data-port", o->natnet.data_port, "natnet: the data port")->capture_default_str());
  natnet_only.push_back(
      command->add_flag("--natnet-unicast", o->natnet.unicast,
                        "natnet: frames to each client that connected (at most 8), not to the group"));
  natnet_only.push_back(command->add_option(
      "--natnet-local", o->natnet.interface_address,
      "natnet: the local interface's IPv4 address the multicast goes out of (default: the system's choice)"));
  natnet_only.push_back(command
                            ->add_option("--natnet-asset", o->natnet.default_asset,
                                         "natnet: the asset of markers whose labels have no 'Asset:' prefix")
                            ->capture_default_str());
  natnet_only.push_back(command->add_flag(
      "--wait-for-client", o->wait_for_client,
      "natnet: start the recording when the first client connects (so that it sees it from its start)"));
  command->callback([o, natnet_only]() {
    if (o->format != "natnet") {
      for (const CLI::Option* option : natnet_only) {
        if (option->count() > 0) {
          throw usage_error(option->get_name() + " belongs to --format natnet (the " + o->format +
                            " stream has no NatNet server)");
        }
      }
    }
    run_send(*o);
  });
}

}  // namespace kata::cli
