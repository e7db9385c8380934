// kata control: signs one command for the kiosk's control port with the installation's
// key and sends it as one control datagram (docs/control.md). UDP gives no receipt:
// whether the receiver accepted it is in the receiver's log and counters.
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "engine/protocol/control_datagram.hpp"
#include "hal/crypto/control_key.hpp"
#include "hal/crypto/hmac_sha256.hpp"
#include "hal/net/endpoint.hpp"
#include "platform/linux/monotonic_clock.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"

namespace kata::cli {
namespace {

struct ControlOptions {
  std::string key_path;
  std::string to;
  std::string from;
  std::string command;
};

// The command line's words for the codes (CLI11 has admitted only these two).
KioskCommand command_of(const std::string& word) {
  return word == "attract" ? KioskCommand::kAttract : KioskCommand::kStartSession;
}

// Closes the socket on every way out.
struct Socket {
  int fd = -1;
  ~Socket() {
    if (fd >= 0) ::close(fd);
  }
};

void send_command(const ControlOptions& o) {
  const std::string prefix = "udp:";
  if (o.to.rfind(prefix, 0) != 0) throw usage_error("--to '" + o.to + "': expected udp:HOST:PORT");
  const net::ResolvedAddress destination = net::resolve_udp(
      named_spec("--to", o.to.substr(prefix.size()), [](const std::string& s) { return net::parse_host_port(s); }),
      false);
  char destination_text[64];
  net::format_address(destination.address, destination_text, sizeof destination_text);

  const ControlKey key = load_control_key(o.key_path);
  HmacSha256 mac(key.bytes());

  Socket socket;
  socket.fd = ::socket(destination.family, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (socket.fd < 0) throw std::runtime_error(std::string("socket: ") + net::error_text(errno));
  if (!o.from.empty()) {
    const net::ResolvedAddress source = net::resolve_udp(
        named_spec("--from", o.from, [](const std::string& s) { return net::parse_bind_spec(s, ""); }), true);
    if (source.family != destination.family) {
      throw usage_error("--from '" + o.from + "' and --to '" + o.to + "' are not the same address family");
    }
    if (::bind(socket.fd, reinterpret_cast<const sockaddr*>(&source.address), source.length) != 0) {
      throw std::runtime_error("--from '" + o.from + "': cannot bind: " + net::error_text(errno));
    }
  }

  // The counter is the wall clock in ns: it grows across senders and restarts without
  // any state kept here, and the receiver refuses it once older than its window.
  WallClock wall_clock;
  ControlDatagram datagram;
  datagram.command = command_of(o.command);
  datagram.counter = static_cast<std::uint64_t>(wall_clock.now_ns());
  std::array<std::uint8_t, kControlDatagramBytes> bytes{};
  if (!encode_control_datagram(datagram, mac, bytes)) throw std::runtime_error("HMAC-SHA256 of the datagram failed");

  const ssize_t sent = ::sendto(socket.fd, bytes.data(), bytes.size(), 0,
                                reinterpret_cast<const sockaddr*>(&destination.address), destination.length);
  if (sent < 0) throw std::runtime_error(std::string("send to ") + destination_text + ": " + net::error_text(errno));
  if (static_cast<std::size_t>(sent) != bytes.size()) {
    throw std::runtime_error(std::string("send to ") + destination_text + ": datagram cut");
  }
  std::printf("kata control: sent '%s' to %s (counter %" PRIu64 ")\n", o.command.c_str(), destination_text,
              datagram.counter);
}

}  // namespace

void add_control_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "control",
      "Send one signed command to a running kiosk's control port: a 48-byte control datagram (docs/control.md) with "
      "the sender's clock as its counter and an HMAC-SHA256 tag under the key file. UDP gives no receipt: the "
      "receiver's log and counters say whether it was accepted (it refuses unknown peers, bad tags, replays and "
      "counters more than its freshness window away from its clock)");
  auto o = std::make_shared<ControlOptions>();
  command
      ->add_option("--key", o->key_path,
                   "the installation's key file: 64 to 128 hex digits (32 to 64 bytes), mode 0600 or stricter, "
                   "owned by you or root (make one with: openssl rand -hex 32)")
      ->required();
  command->add_option("--to", o->to, "the kiosk's control port: udp:HOST:PORT")->required();
  command->add_option("--from", o->from,
                      "send from this [ADDR:]PORT (the receiver accepts only its configured peers; default: any "
                      "address and port the system picks)");
  command->add_option("command", o->command, "start (begin a session, as the button does) or attract (end it now)")
      ->required()
      ->check(CLI::IsMember({"start", "attract"}));
  command->callback([o] { send_command(*o); });
}

}  // namespace kata::cli
