#include "hal/natnet/natnet_source.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace kata::natnet {
namespace {

constexpr Version kClientVersion{3, 0, 0, 0};
constexpr std::size_t kRateFrames = 9;  // frames read while opening to measure the rate

// label == asset + ':' + marker, without building the string.
bool is_label_of(std::string_view label, std::string_view asset, std::string_view marker) noexcept {
  return label.size() == asset.size() + 1 + marker.size() && label.substr(0, asset.size()) == asset &&
         label[asset.size()] == ':' && label.substr(asset.size() + 1) == marker;
}

// Calls visit(model id, asset name, member id, marker name) for every named member of a
// rigid body or skeleton: rigid bodies that name their markers (NatNet 4.0 and later)
// by those names; the others, and skeletons, by the marker set of the same name.
template <class Visit>
void for_each_named_member(const ModelDefinitions& models, Visit&& visit) {
  const auto by_marker_set = [&](std::int32_t model_id, std::string_view asset) {
    for (const MarkerSetDescription& set : models.marker_sets()) {
      if (models.text(set.name) != asset) continue;
      for (std::uint32_t k = 0; k < set.markers; ++k) {
        visit(model_id, asset, static_cast<std::int32_t>(k + 1), models.marker_name(set.first_marker_name + k));
      }
      return;
    }
  };
  for (const RigidBodyDescription& body : models.rigid_bodies()) {
    if (body.skeleton_id >= 0) continue;  // a skeleton's bone: the skeleton names its markers
    const std::string_view asset = models.text(body.name);
    if (body.named_markers) {
      for (std::uint32_t k = 0; k < body.markers; ++k) {
        visit(body.id, asset, static_cast<std::int32_t>(k + 1), models.marker_name(body.first_marker_name + k));
      }
    } else {
      by_marker_set(body.id, asset);
    }
  }
  for (const SkeletonDescription& skeleton : models.skeletons()) by_marker_set(skeleton.id, models.text(skeleton.name));
}

std::int32_t member_key(std::int32_t model_id, std::int32_t member_id) noexcept {
  return static_cast<std::int32_t>((static_cast<std::uint32_t>(model_id) << 16) |
                                   (static_cast<std::uint32_t>(member_id) & 0xFFFF));
}

}  // namespace

NatNetSource::NatNetSource(const NatNetSourceOptions& options, Clock& clock, LinkLogFn log)
    : options_(options), clock_(clock), log_(log) {
  if (options_.server.port == 0) options_.server.port = kDefaultCommandPort;
  const std::string who = "natnet:" + options_.server.host + ":" + std::to_string(options_.server.port);
  server_address_ = net::resolve_udp(options_.server, false);
  if (server_address_.family != AF_INET) throw std::invalid_argument(who + ": NatNet servers are IPv4");
  net::format_address(server_address_.address, server_text_, sizeof server_text_);
  command_ =
      net::UdpSocket(net::bind_udp(net::resolve_udp(net::HostPort{options_.local_address, 0}, true),
                                   who + " command socket", {.nonblocking = true, .receive_buffer_bytes = 1 << 20}));
  std::size_t size = 0;
  for (int attempt = 0; attempt < std::max(options_.attempts, 1) && size == 0; ++attempt) {
    send_connect();
    size = await_answer(MessageId::kServerInfo, nullptr);
  }
  if (size == 0) {
    throw NatNetServerAbsent(who + ": no NAT_SERVERINFO answer to " + std::to_string(options_.attempts) +
                             " NAT_CONNECT (is Motive streaming, and the command port right?)");
  }
  if (const DecodeError e = decode_server_info({buffer_.data(), size}, server_); e != DecodeError::kNone) {
    throw std::runtime_error(who + ": bad NAT_SERVERINFO: " + describe(e));
  }
  if (!is_supported(server_.natnet_version)) {
    const Version v = server_.natnet_version;
    throw std::runtime_error(who + ": the server speaks NatNet " + std::to_string(v.major) + "." +
                             std::to_string(v.minor) + "; this client reads 3.0 to 4.2");
  }
  unicast_ = options_.force_unicast || !server_.has_data_channel || !server_.multicast;
  open_data_channel();
  send_request(MessageId::kRequestModelDef);
  size = await_answer(MessageId::kModelDef, "NAT_MODELDEF");
  if (const DecodeError e = decode_model_definitions({buffer_.data(), size}, server_.natnet_version, models_);
      e != DecodeError::kNone) {
    throw std::runtime_error(who + ": bad NAT_MODELDEF: " + describe(e));
  }
  build_layout();
  map_members();
  estimate_rate();
  const std::int64_t now = clock_.now_ns();
  last_frame_ns_ = now;
  next_keepalive_ns_ = now;
  next_echo_ns_ = now;
}

void NatNetSource::send_to_server(std::span<const std::uint8_t> bytes) noexcept {
  // Best effort: a lost request is sent again by the housekeeping.
  (void)::sendto(command_.fd(), bytes.data(), bytes.size(), MSG_DONTWAIT,
                 reinterpret_cast<const sockaddr*>(&server_address_.address), server_address_.length);
}

void NatNetSource::send_request(MessageId id) noexcept {
  std::array<std::uint8_t, kHeaderBytes> bytes{};
  send_to_server({bytes.data(), encode_empty(bytes, id)});
}

void NatNetSource::send_connect() noexcept {
  std::array<std::uint8_t, 300> bytes{};
  send_to_server({bytes.data(), encode_connect(bytes, "kata", kClientVersion)});
}

std::size_t NatNetSource::receive_before(int fd, std::int64_t deadline) {
  for (;;) {
    const std::int64_t left = deadline - clock_.now_ns();
    if (left <= 0) return 0;
    pollfd p{fd, POLLIN, 0};
    const timespec wait = net::wait_timespec(left);
    if (::ppoll(&p, 1, &wait, nullptr) <= 0) continue;
    const ssize_t got = ::recv(fd, buffer_.data(), buffer_.size(), 0);
    if (got > 0) return static_cast<std::size_t>(got);
  }
}

std::size_t NatNetSource::await_answer(MessageId id, const char* what) {
  const std::int64_t deadline = clock_.now_ns() + options_.answer_timeout_ns;
  while (const std::size_t size = receive_before(command_.fd(), deadline)) {
    PacketHeader header;
    if (decode_header({buffer_.data(), size}, header) == DecodeError::kNone && header.id == id) return size;
    // Anything else (a unicast frame, a message string) is not the answer: read on.
  }
  if (what != nullptr) {
    throw std::runtime_error(std::string("natnet:") + server_text_ + ": no " + what + " within " +
                             std::to_string(options_.answer_timeout_ns / 1'000'000) + " ms");
  }
  return 0;
}

void NatNetSource::open_data_channel() {
  if (unicast_) return;
  char group[INET_ADDRSTRLEN] = {};
  std::snprintf(group, sizeof group, "%u.%u.%u.%u", server_.multicast_group[0], server_.multicast_group[1],
                server_.multicast_group[2], server_.multicast_group[3]);
  const std::string who = std::string("natnet:") + server_text_ + " data port";
  data_ = net::UdpSocket(net::bind_udp(net::resolve_udp(net::HostPort{"", server_.data_port}, true), who,
                                       {.nonblocking = true, .receive_buffer_bytes = 1 << 20, .reuse_address = true}));
  net::join_multicast(data_.fd(), group, options_.local_address, who);
  // Only the group joined here: a socket bound to any address would otherwise also get
  // the datagrams of groups other sockets of this host joined on the same port.
  const int only_joined = 0;
  (void)::setsockopt(data_.fd(), IPPROTO_IP, IP_MULTICAST_ALL, &only_joined, sizeof only_joined);
}

void NatNetSource::build_layout() {
  std::vector<std::string> labels;
  for_each_named_member(models_, [&](std::int32_t, std::string_view asset, std::int32_t, std::string_view marker) {
    labels.push_back(std::string(asset) + ":" + std::string(marker));
  });
  if (labels.empty()) {
    throw std::invalid_argument(std::string("natnet:") + server_text_ +
                                ": the server's model definitions name no marker of a rigid body or skeleton (in "
                                "Motive: stream rigid bodies or skeletons, with their markers)");
  }
  if (labels.size() > kMaxMarkers) {
    throw std::invalid_argument(std::string("natnet:") + server_text_ + ": " + std::to_string(labels.size()) +
                                " named markers; a frame holds at most " + std::to_string(kMaxMarkers) +
                                " (stream fewer assets)");
  }
  layout_.labels = std::move(labels);
}

void NatNetSource::map_members() noexcept {
  member_count_ = 0;
  for_each_named_member(
      models_, [&](std::int32_t model, std::string_view asset, std::int32_t member, std::string_view marker) {
        for (std::size_t slot = 0; slot < layout_.labels.size() && member_count_ < members_.size(); ++slot) {
          if (is_label_of(layout_.labels[slot], asset, marker)) {
            members_[member_count_++] = Member{member_key(model, member), static_cast<std::uint16_t>(slot)};
            break;
          }
        }
      });
}

void NatNetSource::estimate_rate() {
  // The frames' own timestamps (seconds of the server's clock) over a few frames.
  std::vector<double> stamps;
  const int fd = unicast_ ? command_.fd() : data_.fd();
  const std::int64_t deadline = clock_.now_ns() + options_.answer_timeout_ns;
  while (stamps.size() < kRateFrames) {
    const std::size_t size = receive_before(fd, deadline);
    if (size == 0) break;
    if (decode_frame_of_data({buffer_.data(), size}, server_.natnet_version, frame_) == DecodeError::kNone) {
      stamps.push_back(frame_.timestamp_s);
    }
  }
  std::vector<double> steps;
  for (std::size_t i = 1; i < stamps.size(); ++i) {
    if (stamps[i] > stamps[i - 1]) steps.push_back(stamps[i] - stamps[i - 1]);
  }
  if (steps.empty()) return;  // rate unknown (0): the server sent too few frames
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  rate_hz_ = 1.0 / steps[steps.size() / 2];
}

SourceCounters NatNetSource::counters() const noexcept {
  const NatNetCounts c = counts_.snapshot();
  return SourceCounters{c.frames, c.bad_packets, c.lost};
}

std::uint64_t NatNetSource::refused(DecodeError kind) const noexcept {
  const auto index = static_cast<std::size_t>(kind);
  return index < kDecodeErrorKinds ? refused_[index].load(std::memory_order_relaxed) : 0;
}

void NatNetSource::refuse(DecodeError error, const char* what) noexcept {
  const auto index = static_cast<std::size_t>(error);
  counts_.bump(&NatNetCounts::bad_packets);
  bump_relaxed(refused_[index]);
  if (!logged_[index]) {
    logged_[index] = true;
    char line[192];
    std::snprintf(line, sizeof line, "natnet:%s: %s refused: %s (counted; logged once)", server_text_, what,
                  describe(error));
    log_(line);
  }
}

void NatNetSource::housekeeping(std::int64_t now) noexcept {
  if (!lost_ && now - last_frame_ns_ > options_.lost_after_ns) {
    lost_ = true;
    counts_.bump(&NatNetCounts::lost);
    next_retry_ns_ = now;
    char line[160];
    std::snprintf(line, sizeof line, "natnet:%s: no frame for %lld ms: server lost, reconnecting", server_text_,
                  static_cast<long long>(options_.lost_after_ns / 1'000'000));
    log_(line);
  }
  if (lost_ && now >= next_retry_ns_) {
    send_connect();
    next_retry_ns_ = now + options_.retry_every_ns;
  }
  if (unicast_ && now >= next_keepalive_ns_) {
    send_request(MessageId::kKeepAlive);
    next_keepalive_ns_ = now + options_.keepalive_every_ns;
  }
  if (now >= next_echo_ns_) {
    std::array<std::uint8_t, kHeaderBytes + 8> bytes{};
    send_to_server({bytes.data(), encode_echo_request(bytes, static_cast<std::uint64_t>(now))});
    next_echo_ns_ = now + options_.echo_every_ns;
  }
}

void NatNetSource::found_again(const char* how) noexcept {
  // Back: the definitions may have changed while it was away.
  lost_ = false;
  counts_.bump(&NatNetCounts::reconnects);
  send_request(MessageId::kRequestModelDef);
  models_requested_ = true;
  char line[128];
  std::snprintf(line, sizeof line, "natnet:%s: server %s", server_text_, how);
  log_(line);
}

void NatNetSource::take_command(std::span<const std::uint8_t> bytes) noexcept {
  PacketHeader header;
  if (decode_header(bytes, header) != DecodeError::kNone) return;  // counted by the caller
  switch (header.id) {
    case MessageId::kServerInfo: {
      ServerInfo info;
      if (const DecodeError e = decode_server_info(bytes, info); e != DecodeError::kNone) {
        refuse(e, "NAT_SERVERINFO");
        return;
      }
      if (lost_) {
        last_frame_ns_ = clock_.now_ns();
        found_again("answered again");
      }
      return;
    }
    case MessageId::kModelDef: {
      if (const DecodeError e = decode_model_definitions(bytes, server_.natnet_version, models_);
          e != DecodeError::kNone) {
        refuse(e, "NAT_MODELDEF");
        return;
      }
      models_requested_ = false;
      counts_.bump(&NatNetCounts::model_changes);
      map_members();
      return;
    }
    case MessageId::kEchoResponse: {
      EchoResponse echo;
      if (const DecodeError e = decode_echo_response(bytes, echo); e != DecodeError::kNone) {
        refuse(e, "NAT_ECHORESPONSE");
        return;
      }
      if (server_.clock_frequency_hz == 0) return;
      const auto sent = static_cast<double>(echo.request_stamp);
      const auto now = static_cast<double>(clock_.now_ns());
      const double server_ns =
          static_cast<double>(echo.server_ticks) * 1e9 / static_cast<double>(server_.clock_frequency_hz);
      // The server read its clock about half way through the round trip.
      clock_offset_ns_ = (sent + now) / 2.0 - server_ns;
      have_offset_ = true;
      counts_.bump(&NatNetCounts::echo_replies);
      return;
    }
    default: return;  // message strings, responses: nothing to do
  }
}

bool NatNetSource::take_frame(std::span<const std::uint8_t> bytes, Frame& out) noexcept {
  const std::int64_t arrival = clock_.now_ns();
  if (const DecodeError e = decode_frame_of_data(bytes, server_.natnet_version, frame_); e != DecodeError::kNone) {
    refuse(e, "frame of data");
    return false;
  }
  last_frame_ns_ = arrival;
  if (lost_) {
    // Frames again before the server answered a connect (a multicast stream resumed):
    // connect again all the same, so that the server knows this client.
    send_connect();
    found_again("streams again");
  }
  if (have_frame_number_ && std::int64_t{frame_.frame_number} > std::int64_t{last_frame_number_} + 1) {
    counts_.bump(&NatNetCounts::frame_gaps,
                 static_cast<std::uint64_t>(frame_.frame_number) - static_cast<std::uint64_t>(last_frame_number_) - 1);
  }
  have_frame_number_ = true;
  last_frame_number_ = frame_.frame_number;
  if ((frame_.params & kFrameModelsChanged) != 0 && !models_requested_) {
    send_request(MessageId::kRequestModelDef);
    models_requested_ = true;
  }
  const std::size_t n = layout_.count();
  out.valid.reset();
  out.marker_count = static_cast<std::uint16_t>(n);
  std::uint64_t unknown = 0;
  for (const LabelledMarker& marker : frame_.labelled_markers) {
    if (marker.model_id() == 0) continue;  // unlabelled, of no model
    const Member* found = nullptr;
    for (std::size_t i = 0; i < member_count_; ++i) {
      if (members_[i].id == marker.id) {
        found = &members_[i];
        break;
      }
    }
    if (found == nullptr) {
      ++unknown;
      continue;
    }
    if (marker.occluded()) continue;
    const Vec3f metres(marker.position.x, marker.position.y, marker.position.z);
    out.set_marker(found->slot, to_internal_axes(metres * 1000.0f, options_.server_up));
  }
  if (unknown > 0) counts_.bump(&NatNetCounts::unknown_markers, unknown);
  if (have_offset_ && server_.clock_frequency_hz > 0 && frame_.mid_exposure_ticks > 0) {
    const double exposure_ns =
        static_cast<double>(frame_.mid_exposure_ticks) * 1e9 / static_cast<double>(server_.clock_frequency_hz) +
        clock_offset_ns_;
    const double latency = static_cast<double>(arrival) - exposure_ns;
    if (latency >= 0.0 && latency < 1e10) counts_.store(&NatNetCounts::latency_ns, static_cast<std::uint64_t>(latency));
  }
  out.capture_time_ns = arrival;
  out.sequence = sequence_++;
  counts_.bump(&NatNetCounts::frames);
  return true;
}

bool NatNetSource::take_datagram(std::size_t size, Frame& out) noexcept {
  const std::span<const std::uint8_t> bytes(buffer_.data(), size);
  PacketHeader header;
  if (const DecodeError e = decode_header(bytes, header); e != DecodeError::kNone) {
    refuse(e, "datagram");
    return false;
  }
  if (header.id == MessageId::kFrameOfData) return take_frame(bytes, out);
  take_command(bytes);
  return false;
}

SourceStatus NatNetSource::next_frame(Frame& out, std::int64_t timeout_ns) noexcept {
  const std::int64_t deadline = clock_.now_ns() + std::max<std::int64_t>(timeout_ns, 0);
  for (;;) {
    const std::int64_t now = clock_.now_ns();
    housekeeping(now);
    // Wake for the next housekeeping too (a retry, a keep-alive, an echo).
    std::int64_t wake = std::min(deadline, next_echo_ns_);
    if (lost_) wake = std::min(wake, next_retry_ns_);
    if (unicast_) wake = std::min(wake, next_keepalive_ns_);
    if (!lost_) wake = std::min(wake, last_frame_ns_ + options_.lost_after_ns + 1);
    pollfd fds[2] = {{command_.fd(), POLLIN, 0}, {data_.fd(), POLLIN, 0}};
    const timespec wait = net::wait_timespec(wake - now);
    const int ready = ::ppoll(fds, data_.fd() >= 0 ? 2 : 1, &wait, nullptr);
    if (ready < 0 && errno != EINTR) return SourceStatus::kTimeout;
    // The kernel waited out the rest of the timeout: done, whatever the clock (a
    // simulated one may not have moved), as the UDP marker source does.
    if (ready == 0 && wake == deadline) return SourceStatus::kTimeout;
    for (int i = 0; i < 2 && ready > 0; ++i) {
      if (fds[i].fd < 0 || (fds[i].revents & POLLIN) == 0) continue;
      // Drain what is there; deliver the first frame, leave the rest for the next call.
      for (;;) {
        const ssize_t got = ::recv(fds[i].fd, buffer_.data(), buffer_.size(), MSG_DONTWAIT);
        if (got < 0) break;
        if (static_cast<std::size_t>(got) <= kMaxPacketBytes) {
          if (take_datagram(static_cast<std::size_t>(got), out)) return SourceStatus::kFrame;
        } else {
          refuse(DecodeError::kTooMany, "datagram over 100000 bytes");
        }
        // Not a frame (refused, or a command's answer): read on, but a flood of them
        // must not hold the caller past its timeout.
        if (clock_.now_ns() >= deadline) return SourceStatus::kTimeout;
      }
    }
    if (clock_.now_ns() >= deadline) return SourceStatus::kTimeout;
  }
}

}  // namespace kata::natnet
