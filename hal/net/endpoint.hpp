#pragma once
// Network endpoints of the command line's specs ("HOST:PORT", "[ADDR:]PORT"), parsed
// and resolved before the loop starts. Errors are std::invalid_argument (a malformed
// spec) or std::runtime_error (a name that does not resolve), each naming the spec.
#include <cstdint>
#include <string>
#include <string_view>

#include <sys/socket.h>
#include <time.h>

namespace kata::net {

struct HostPort {
  std::string host;  // name, IPv4 dotted quad or IPv6 literal (without brackets); "" = any
  std::uint16_t port = 0;
};

// "HOST:PORT", "[IPV6]:PORT". A port is 1..65535 (the sink needs a real one).
HostPort parse_host_port(std::string_view spec);
// "PORT" or "ADDR:PORT" / "[IPV6]:PORT"; port 0 asks the system for a free one (tests).
// A bare PORT binds `bare_port_host`: loopback for what receives (a port is opened to
// other hosts only when its address says so, "0.0.0.0:PORT"); "" (any) for the local
// end of something that only sends (kata control --from).
HostPort parse_bind_spec(std::string_view spec, std::string_view bare_port_host = "127.0.0.1");
// The address a receiving end binds: `endpoint`, its empty host made 127.0.0.1 (the
// same rule as a bare port, for an endpoint built without parsing a spec).
HostPort receiving_address(const HostPort& endpoint);

struct ResolvedAddress {
  sockaddr_storage address{};
  socklen_t length = 0;
  int family = 0;  // AF_INET or AF_INET6
};

// Resolves for UDP; an empty host with `passive` is IPv4 any (0.0.0.0).
ResolvedAddress resolve_udp(const HostPort& endpoint, bool passive);

// A UDP socket bound to an address, as every receiving end opens one (the marker
// source, the control port, kata display, the bench's loopback receiver).
struct BoundUdp {
  int fd = -1;             // the caller's to close
  std::uint16_t port = 0;  // the bound port (the system's choice for port 0)
  char text[64] = {};      // the bound address, "127.0.0.1:7000", for logs
};
struct UdpBindOptions {
  bool nonblocking = true;
  // > 0: raise the receive buffer to this (SO_RCVBUFFORCE where permitted: root or
  // CAP_NET_ADMIN passes the system's cap; else the capped SO_RCVBUF is what there is).
  int receive_buffer_bytes = 0;
  // SO_REUSEADDR: several receivers of one multicast port on a host (a NatNet data port).
  bool reuse_address = false;
};
// Opens (close-on-exec) and binds; throws std::runtime_error "<what>: socket: ..." or
// "<what>: cannot bind ADDR: ..." (the socket closed).
BoundUdp bind_udp(const ResolvedAddress& address, std::string_view what, const UdpBindOptions& options = {});

// A BoundUdp that closes its socket when it goes (move-only), for an owner that would
// otherwise close it by hand on every path out of its constructor.
class UdpSocket {
 public:
  UdpSocket() = default;
  explicit UdpSocket(const BoundUdp& bound) noexcept : bound_(bound) {}
  ~UdpSocket();
  UdpSocket(UdpSocket&& other) noexcept : bound_(other.bound_) { other.bound_.fd = -1; }
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  int fd() const noexcept { return bound_.fd; }
  std::uint16_t port() const noexcept { return bound_.port; }
  const char* text() const noexcept { return bound_.text; }

 private:
  BoundUdp bound_;
};

// Joins the IPv4 multicast `group` ("239.255.42.99") on the interface of local address
// `interface_address` ("" or "0.0.0.0": the system's choice); throws std::runtime_error
// "<what>: cannot join GROUP on INTERFACE: ...".
void join_multicast(int fd, std::string_view group, std::string_view interface_address, std::string_view what);

// A wait of `ns` nanoseconds (negative: none) as ppoll takes it.
timespec wait_timespec(std::int64_t ns) noexcept;

// "1.2.3.4:5" / "[::1]:5" for logs, into a caller buffer (always terminated).
void format_address(const sockaddr_storage& address, char* out, std::size_t size) noexcept;

// The description of an errno value ("Connection refused"); never null, thread-safe.
const char* error_text(int error) noexcept;

}  // namespace kata::net
