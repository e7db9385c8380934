#include "hal/net/endpoint.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <unistd.h>

#include <cerrno>

#include <charconv>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace kata::net {
namespace {

std::uint16_t parse_port(std::string_view text, std::string_view spec, bool allow_zero) {
  unsigned value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc{} || end != text.data() + text.size() || value > 65535 ||
      (value == 0 && !allow_zero)) {
    throw std::invalid_argument("'" + std::string(spec) + "': port '" + std::string(text) + "' is not " +
                                (allow_zero ? "0..65535" : "1..65535"));
  }
  return static_cast<std::uint16_t>(value);
}

// Splits "HOST:PORT" / "[V6]:PORT"; `host` empty when the spec has no colon.
HostPort split(std::string_view spec, bool host_required, bool allow_zero) {
  HostPort result;
  std::string_view port_text = spec;
  if (!spec.empty() && spec.front() == '[') {
    const std::size_t close = spec.find(']');
    if (close == std::string_view::npos || close + 1 >= spec.size() || spec[close + 1] != ':') {
      throw std::invalid_argument("'" + std::string(spec) + "': expected [IPV6]:PORT");
    }
    result.host = std::string(spec.substr(1, close - 1));
    port_text = spec.substr(close + 2);
  } else if (const std::size_t colon = spec.rfind(':'); colon != std::string_view::npos) {
    result.host = std::string(spec.substr(0, colon));
    if (result.host.find(':') != std::string::npos) {
      throw std::invalid_argument("'" + std::string(spec) + "': write an IPv6 address in brackets, [ADDR]:PORT");
    }
    port_text = spec.substr(colon + 1);
  }
  if (host_required && result.host.empty()) {
    throw std::invalid_argument("'" + std::string(spec) + "': expected HOST:PORT");
  }
  result.port = parse_port(port_text, spec, allow_zero);
  return result;
}

}  // namespace

HostPort parse_host_port(std::string_view spec) { return split(spec, true, false); }

HostPort parse_bind_spec(std::string_view spec, std::string_view bare_port_host) {
  HostPort endpoint = split(spec, false, true);
  if (endpoint.host.empty()) endpoint.host = std::string(bare_port_host);
  return endpoint;
}

HostPort receiving_address(const HostPort& endpoint) {
  return endpoint.host.empty() ? HostPort{"127.0.0.1", endpoint.port} : endpoint;
}

ResolvedAddress resolve_udp(const HostPort& endpoint, bool passive) {
  ResolvedAddress result;
  if (endpoint.host.empty() && passive) {
    auto* v4 = reinterpret_cast<sockaddr_in*>(&result.address);
    v4->sin_family = AF_INET;
    v4->sin_port = htons(endpoint.port);
    v4->sin_addr.s_addr = htonl(INADDR_ANY);
    result.length = sizeof(sockaddr_in);
    result.family = AF_INET;
    return result;
  }
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = AI_NUMERICSERV | (passive ? AI_PASSIVE : 0);
  addrinfo* found = nullptr;
  const std::string port = std::to_string(endpoint.port);
  const int status = getaddrinfo(endpoint.host.c_str(), port.c_str(), &hints, &found);
  if (status != 0 || found == nullptr) {
    throw std::runtime_error("cannot resolve '" + endpoint.host + "': " + gai_strerror(status));
  }
  std::memcpy(&result.address, found->ai_addr, found->ai_addrlen);
  result.length = found->ai_addrlen;
  result.family = found->ai_family;
  freeaddrinfo(found);
  return result;
}

timespec wait_timespec(std::int64_t ns) noexcept {
  if (ns < 0) ns = 0;
  return timespec{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

void format_address(const sockaddr_storage& address, char* out, std::size_t size) noexcept {
  char host[INET6_ADDRSTRLEN] = "?";
  unsigned port = 0;
  if (address.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&address);
    inet_ntop(AF_INET, &v4->sin_addr, host, sizeof host);
    port = ntohs(v4->sin_port);
    std::snprintf(out, size, "%s:%u", host, port);
  } else if (address.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&address);
    inet_ntop(AF_INET6, &v6->sin6_addr, host, sizeof host);
    port = ntohs(v6->sin6_port);
    std::snprintf(out, size, "[%s]:%u", host, port);
  } else {
    std::snprintf(out, size, "(unknown address family %d)", address.ss_family);
  }
}

const char* error_text(int error) noexcept {
  const char* text = strerrordesc_np(error);
  return text != nullptr ? text : "unknown error";
}

BoundUdp bind_udp(const ResolvedAddress& address, std::string_view what, const UdpBindOptions& options) {
  const std::string who(what);
  const int flags = SOCK_DGRAM | SOCK_CLOEXEC | (options.nonblocking ? SOCK_NONBLOCK : 0);
  BoundUdp socket;
  socket.fd = ::socket(address.family, flags, 0);
  if (socket.fd < 0) throw std::runtime_error(who + ": socket: " + error_text(errno));
  if (options.receive_buffer_bytes > 0) {
    const int bytes = options.receive_buffer_bytes;
    if (::setsockopt(socket.fd, SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof bytes) != 0) {
      ::setsockopt(socket.fd, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes);
    }
  }
  const int on = 1;
  if (options.reuse_address && ::setsockopt(socket.fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on) != 0) {
    const int error = errno;
    ::close(socket.fd);
    throw std::runtime_error(who + ": SO_REUSEADDR: " + error_text(error));
  }
  sockaddr_storage bound{};
  socklen_t length = sizeof bound;
  if (::bind(socket.fd, reinterpret_cast<const sockaddr*>(&address.address), address.length) != 0 ||
      ::getsockname(socket.fd, reinterpret_cast<sockaddr*>(&bound), &length) != 0) {
    const int error = errno;
    ::close(socket.fd);
    char text[64];
    format_address(address.address, text, sizeof text);
    throw std::runtime_error(who + ": cannot bind " + text + ": " + error_text(error));
  }
  format_address(bound, socket.text, sizeof socket.text);
  socket.port = ntohs(bound.ss_family == AF_INET6 ? reinterpret_cast<const sockaddr_in6*>(&bound)->sin6_port
                                                  : reinterpret_cast<const sockaddr_in*>(&bound)->sin_port);
  return socket;
}

UdpSocket::~UdpSocket() {
  if (bound_.fd >= 0) ::close(bound_.fd);
}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    if (bound_.fd >= 0) ::close(bound_.fd);
    bound_ = other.bound_;
    other.bound_.fd = -1;
  }
  return *this;
}

void join_multicast(int fd, std::string_view group, std::string_view interface_address, std::string_view what) {
  const std::string group_text(group);
  const std::string interface_text = interface_address.empty() ? "0.0.0.0" : std::string(interface_address);
  ip_mreq request{};
  if (::inet_pton(AF_INET, group_text.c_str(), &request.imr_multiaddr) != 1 ||
      !IN_MULTICAST(ntohl(request.imr_multiaddr.s_addr))) {
    throw std::runtime_error(std::string(what) + ": '" + group_text + "' is not an IPv4 multicast group");
  }
  if (::inet_pton(AF_INET, interface_text.c_str(), &request.imr_interface) != 1) {
    throw std::runtime_error(std::string(what) + ": '" + interface_text + "' is not a local IPv4 address");
  }
  if (::setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &request, sizeof request) != 0) {
    throw std::runtime_error(std::string(what) + ": cannot join " + group_text + " on " + interface_text + ": " +
                             error_text(errno));
  }
}

}  // namespace kata::net
