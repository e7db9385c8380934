#include "tools/run/control_port.hpp"

#include "hal/crypto/control_key.hpp"

namespace kata::cli {
namespace {

HmacSha256 mac_from_file(const std::string& path) {
  if (path.empty()) throw std::invalid_argument("control port: no key file configured");
  const ControlKey key = load_control_key(path);  // wiped when it goes out of scope
  return HmacSha256(key.bytes());
}

net::ControlReceiverOptions with_clocks(net::ControlReceiverOptions options, Clock& wall, Clock& monotonic) {
  if (options.wall_clock == nullptr) options.wall_clock = &wall;
  if (options.monotonic_clock == nullptr) options.monotonic_clock = &monotonic;
  return options;
}

}  // namespace

ControlPort::ControlPort(const ControlPortOptions& options, net::ControlDelivery delivery)
    : mac_(mac_from_file(options.key_path)),
      receiver_(with_clocks(options.receiver, wall_clock_, monotonic_clock_), mac_, delivery) {}

}  // namespace kata::cli
