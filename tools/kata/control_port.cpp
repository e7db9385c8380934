#include "tools/kata/control_port.hpp"

#include "platform/linux/control_key.hpp"

namespace kata::cli {
namespace {

HmacSha256 mac_from_file(const std::string& path) {
  if (path.empty()) throw std::invalid_argument("control port: no key file configured");
  const ControlKey key = load_control_key(path);  // wiped when it goes out of scope
  return HmacSha256(key.bytes());
}

}  // namespace

ControlPort::ControlPort(const ControlPortOptions& options, net::ControlDelivery delivery)
    : mac_(mac_from_file(options.key_path)), receiver_(options.receiver, mac_, delivery) {}

}  // namespace kata::cli
