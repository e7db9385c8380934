#include "tests/hal/natnet/natnet_test_server.hpp"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace kata::test {
namespace {

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("NatNet test server: cannot read " + path);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

template <class T>
T get(const std::vector<std::uint8_t>& bytes, std::size_t at) {
  T v{};
  std::memcpy(&v, bytes.data() + at, sizeof v);
  return v;
}
template <class T>
void put(std::vector<std::uint8_t>& bytes, std::size_t at, T v) {
  std::memcpy(bytes.data() + at, &v, sizeof v);
}

std::int64_t now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return std::int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec;
}

// The real frame's suffix, counted from its end (NatNet 3.0): timestamp f64, three u64
// clock ticks, i16 params, i32 end of data.
constexpr std::size_t kTimestampFromEnd = 38;
constexpr std::size_t kTicksFromEnd[3] = {30, 22, 14};
constexpr std::size_t kParamsFromEnd = 6;
// The server info: the multicast flag at payload offset 274.
constexpr std::size_t kMulticastFlagAt = 4 + 274;

}  // namespace

NatNetTestServer::NatNetTestServer(NatNetTestServerOptions options) : options_(std::move(options)) {
  const std::string dir = options_.packets_dir + "/";
  server_info_ = read_file(dir + "serverinfo_packet_v3.bin");
  model_definitions_ = read_file(dir + "modeldef_packet_v3.bin");
  frame_ = read_file(dir + "mocapframe_packet_v3.bin");
  echo_response_ = read_file(dir + "echoresponse_packet_v3.bin");
  if (server_info_.size() != 283 || frame_.size() != 336 || echo_response_.size() != 20) {
    throw std::runtime_error("NatNet test server: the packets in " + dir + " are not the Motive 2.1 capture");
  }
  if (options_.unicast) server_info_[kMulticastFlagAt] = 0;
  clock_frequency_hz_ = get<std::uint64_t>(server_info_, 4 + 264);
  const auto data_port = get<std::uint16_t>(server_info_, 4 + 272);
  first_frame_number_ = get<std::int32_t>(frame_, 4);
  first_timestamp_s_ = get<double>(frame_, frame_.size() - kTimestampFromEnd);
  for (int i = 0; i < 3; ++i) first_ticks_[i] = get<std::uint64_t>(frame_, frame_.size() - kTicksFromEnd[i]);

  multicast_.sin_family = AF_INET;
  multicast_.sin_port = htons(data_port);
  std::memcpy(&multicast_.sin_addr, server_info_.data() + 4 + 275, 4);  // the group Motive announced

  command_fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in bind_to{};
  bind_to.sin_family = AF_INET;
  bind_to.sin_port = 0;
  inet_pton(AF_INET, options_.interface_address.c_str(), &bind_to.sin_addr);
  socklen_t length = sizeof bind_to;
  in_addr interface {};
  inet_pton(AF_INET, options_.interface_address.c_str(), &interface);
  const unsigned char loop = 1;
  if (command_fd_ < 0 || ::bind(command_fd_, reinterpret_cast<sockaddr*>(&bind_to), sizeof bind_to) != 0 ||
      ::getsockname(command_fd_, reinterpret_cast<sockaddr*>(&bind_to), &length) != 0 ||
      ::setsockopt(command_fd_, IPPROTO_IP, IP_MULTICAST_IF, &interface, sizeof interface) != 0 ||
      ::setsockopt(command_fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop) != 0) {
    const std::string error = std::strerror(errno);
    if (command_fd_ >= 0) ::close(command_fd_);
    throw std::runtime_error("NatNet test server: command socket: " + error);
  }
  command_port_ = ntohs(bind_to.sin_port);
  thread_ = std::thread([this] { serve(); });
}

NatNetTestServer::~NatNetTestServer() {
  stop_.store(true);
  thread_.join();
  ::close(command_fd_);
}

void NatNetTestServer::answer(const std::uint8_t* bytes, std::size_t size, const sockaddr_in& from) {
  if (size < 4) return;
  std::uint16_t id = 0;
  std::memcpy(&id, bytes, 2);
  const auto reply = [&](const std::vector<std::uint8_t>& packet) {
    ::sendto(command_fd_, packet.data(), packet.size(), 0, reinterpret_cast<const sockaddr*>(&from), sizeof from);
  };
  switch (id) {
    case 0: {  // NAT_CONNECT: the unicast client is whoever connected last
      ++connects_;
      {
        const std::lock_guard lock(client_mutex_);
        client_ = from;
        have_client_ = true;
      }
      reply(server_info_);
      break;
    }
    case 4:  // NAT_REQUEST_MODELDEF
      ++model_requests_;
      reply(model_definitions_);
      break;
    case 10: ++keepalives_; break;  // NAT_KEEPALIVE
    case 12: {                      // NAT_ECHOREQUEST: the stamp back, with this server's ticks
      if (size < 12) return;
      ++echoes_;
      std::vector<std::uint8_t> response = echo_response_;
      std::memcpy(response.data() + 4, bytes + 4, 8);
      const auto ticks =
          static_cast<std::uint64_t>(static_cast<double>(now_ns()) * 1e-9 * static_cast<double>(clock_frequency_hz_));
      put(response, 12, ticks);
      reply(response);
      break;
    }
    default: break;
  }
}

void NatNetTestServer::send_frame(std::uint64_t index) {
  std::vector<std::uint8_t> frame = frame_;
  put(frame, 4, static_cast<std::int32_t>(first_frame_number_ + static_cast<std::int64_t>(index)));
  put(frame, frame.size() - kTimestampFromEnd, first_timestamp_s_ + static_cast<double>(index) / options_.rate_hz);
  // The exposure on this server's clock, 4.6 ms before now, as in the capture; the
  // other two stamps keep their distance from it.
  const auto exposure = static_cast<std::uint64_t>((static_cast<double>(now_ns()) * 1e-9 - 0.0046) *
                                                   static_cast<double>(clock_frequency_hz_));
  for (int i = 0; i < 3; ++i) {
    put(frame, frame.size() - kTicksFromEnd[i], exposure + (first_ticks_[i] - first_ticks_[0]));
  }
  if (models_changed_.exchange(false)) put<std::uint16_t>(frame, frame.size() - kParamsFromEnd, 0x02);
  sockaddr_in to = multicast_;
  if (options_.unicast) {
    const std::lock_guard lock(client_mutex_);
    if (!have_client_) return;
    to = client_;
  }
  const auto send = [&](const std::vector<std::uint8_t>& bytes) {
    ::sendto(command_fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  };
  if (damaged_.exchange(false)) {
    std::vector<std::uint8_t> cut(frame.begin(), frame.begin() + 100);
    put<std::uint16_t>(cut, 2, 96);  // a consistent header over a frame cut short
    send(cut);
    send(std::vector<std::uint8_t>{0xde, 0xad});
  }
  send(frame);
  ++frames_sent_;
}

void NatNetTestServer::serve() {
  const auto period = static_cast<std::int64_t>(1e9 / options_.rate_hz);
  std::int64_t next = now_ns();
  std::uint64_t index = 0;
  std::uint8_t buffer[2048];
  while (!stop_.load()) {
    const std::int64_t now = now_ns();
    const int wait_ms = static_cast<int>(std::max<std::int64_t>(0, (next - now) / 1'000'000));
    pollfd p{command_fd_, POLLIN, 0};
    if (::poll(&p, 1, wait_ms) > 0) {
      sockaddr_in from{};
      socklen_t length = sizeof from;
      const ssize_t got =
          ::recvfrom(command_fd_, buffer, sizeof buffer, 0, reinterpret_cast<sockaddr*>(&from), &length);
      if (got > 0 && !paused_.load()) answer(buffer, static_cast<std::size_t>(got), from);
      continue;
    }
    if (now_ns() < next) continue;
    next += period;
    if (!paused_.load()) send_frame(index);
    ++index;  // a paused server's frame numbers go on, as Motive's do
  }
}

}  // namespace kata::test
