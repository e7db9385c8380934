#include "tools/send/natnet_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace kata::cli {
namespace {

constexpr natnet::Version kServerVersion{3, 0, 0, 0};
constexpr std::uint64_t kClockHz = 1'000'000'000;  // the server's clock ticks are the Clock's ns
constexpr std::size_t kPacketBytes = 64 * 1024;
constexpr float kMarkerSizeM = 0.014f;  // a 14 mm marker, as Motive reports a size

// kata's mm, Z up -> NatNet's metres, Y up (the inverse of to_internal_axes for Y up).
natnet::Position to_natnet(const Vec3f& mm) noexcept {
  return natnet::Position{mm.x() / 1000.0f, mm.z() / 1000.0f, -mm.y() / 1000.0f};
}

}  // namespace

NatNetServer::NatNetServer(const NatNetServerOptions& options, const MarkerLayout& layout, Clock& clock)
    : options_(options),
      clock_(clock),
      frame_(natnet::FrameCapacity{
          .labelled_markers = kMaxMarkers, .positions = kMaxMarkers, .marker_sets = kMaxMarkers, .rigid_bodies = 1}) {
  if (layout.count() == 0 || layout.count() > kMaxMarkers) {
    throw std::invalid_argument("kata send: " + std::to_string(layout.count()) + " markers (1.." +
                                std::to_string(kMaxMarkers) + ")");
  }
  // Assets by prefix, in the order they first appear; markers of each in the file's order.
  std::vector<std::string> marker_names(layout.count());
  std::vector<std::uint32_t> asset_of(layout.count());
  for (std::size_t m = 0; m < layout.count(); ++m) {
    const std::string& label = layout.labels[m];
    const std::string_view name = without_prefix(label);
    const std::string asset =
        name.size() == label.size() ? options_.default_asset : label.substr(0, label.size() - name.size() - 1);
    const auto found = std::find(asset_names_.begin(), asset_names_.end(), asset);
    asset_of[m] = static_cast<std::uint32_t>(found - asset_names_.begin());
    if (found == asset_names_.end()) asset_names_.push_back(asset);
    marker_names[m] = std::string(name);
  }
  marker_ids_.resize(layout.count());
  for (std::uint32_t a = 0; a < asset_names_.size(); ++a) {
    asset_first_.push_back(static_cast<std::uint32_t>(asset_markers_.size()));
    for (std::uint32_t m = 0; m < layout.count(); ++m) {
      if (asset_of[m] != a) continue;
      const auto index = static_cast<std::int32_t>(asset_markers_.size() - asset_first_.back() + 1);
      marker_ids_[m] = static_cast<std::int32_t>((a + 1) << 16) | index;  // asset ids from 1
      asset_markers_.push_back(m);
    }
    asset_count_.push_back(static_cast<std::uint32_t>(asset_markers_.size()) - asset_first_.back());
  }
  std::vector<std::vector<std::string_view>> names(asset_names_.size());
  for (std::uint32_t a = 0; a < asset_names_.size(); ++a) {
    for (std::uint32_t k = 0; k < asset_count_[a]; ++k)
      names[a].push_back(marker_names[asset_markers_[asset_first_[a] + k]]);
  }
  std::vector<natnet::AssetDescription> assets;
  for (std::uint32_t a = 0; a < asset_names_.size(); ++a) {
    assets.push_back({asset_names_[a], static_cast<std::int32_t>(a + 1), names[a]});
  }
  model_definitions_.resize(kPacketBytes);
  model_definitions_.resize(natnet::encode_model_definitions(model_definitions_, kServerVersion, assets));
  if (model_definitions_.empty())
    throw std::invalid_argument("kata send: the marker names do not fit one NAT_MODELDEF");

  const std::string app = "kata";
  std::copy(app.begin(), app.end(), info_.application_name.begin());
  info_.application_version = natnet::Version{1, 0, 0, 0};
  info_.natnet_version = kServerVersion;
  info_.has_data_channel = true;
  info_.clock_frequency_hz = kClockHz;
  info_.data_port = options_.data_port;
  info_.multicast = !options_.unicast;
  in_addr group{};
  if (::inet_pton(AF_INET, options_.multicast_group.c_str(), &group) != 1 || !IN_MULTICAST(ntohl(group.s_addr))) {
    throw std::invalid_argument("kata send: '" + options_.multicast_group + "' is not an IPv4 multicast group");
  }
  std::memcpy(info_.multicast_group.data(), &group, 4);
  auto* to = reinterpret_cast<sockaddr_in*>(&multicast_);
  to->sin_family = AF_INET;
  to->sin_port = htons(options_.data_port);
  to->sin_addr = group;

  command_ = net::bind_udp(net::resolve_udp(options_.command, true), "kata send: command port", {.nonblocking = true});
  const unsigned char loop = 1;  // so that clients on this host receive the group too
  in_addr interface {};
  interface.s_addr = htonl(INADDR_ANY);
  if (!options_.interface_address.empty() &&
      ::inet_pton(AF_INET, options_.interface_address.c_str(), &interface) != 1) {
    ::close(command_.fd);
    throw std::invalid_argument("kata send: '" + options_.interface_address + "' is not a local IPv4 address");
  }
  if (::setsockopt(command_.fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop) != 0 ||
      ::setsockopt(command_.fd, IPPROTO_IP, IP_MULTICAST_IF, &interface, sizeof interface) != 0) {
    const std::string error = net::error_text(errno);
    ::close(command_.fd);
    throw std::runtime_error("kata send: multicast from " + options_.interface_address + ": " + error);
  }
  packet_.resize(kPacketBytes);
}

NatNetServer::~NatNetServer() { ::close(command_.fd); }

void NatNetServer::answer(std::span<const std::uint8_t> request, const sockaddr_storage& from,
                          socklen_t length) noexcept {
  natnet::PacketHeader header;
  if (natnet::decode_header(request, header) != natnet::DecodeError::kNone) return;
  const auto reply = [&](std::span<const std::uint8_t> bytes) {
    (void)::sendto(command_.fd, bytes.data(), bytes.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&from),
                   length);
  };
  std::array<std::uint8_t, 512> small{};
  switch (header.id) {
    case natnet::MessageId::kConnect: {
      bool known = false;
      for (std::size_t c = 0; c < client_count_; ++c) {
        known = known || (client_length_[c] == length && std::memcmp(&client_[c], &from, length) == 0);
      }
      if (!known && client_count_ < client_.size()) {
        client_[client_count_] = from;
        client_length_[client_count_++] = length;
      }
      reply({small.data(), natnet::encode_server_info(small, info_)});
      break;
    }
    case natnet::MessageId::kRequestModelDef: reply(model_definitions_); break;
    case natnet::MessageId::kEchoRequest: {
      if (request.size() < natnet::kHeaderBytes + 8) return;
      natnet::EchoResponse echo;
      std::memcpy(&echo.request_stamp, request.data() + natnet::kHeaderBytes, 8);
      echo.server_ticks = static_cast<std::uint64_t>(clock_.now_ns());
      reply({small.data(), natnet::encode_echo_response(small, echo)});
      break;
    }
    default: break;  // keep-alives and the rest need no answer
  }
}

void NatNetServer::serve_commands_until(std::int64_t deadline_ns) noexcept {
  std::array<std::uint8_t, 2048> buffer{};
  for (;;) {
    const std::int64_t left = deadline_ns - clock_.now_ns();
    if (left <= 0) return;
    pollfd p{command_.fd, POLLIN, 0};
    const timespec wait = net::wait_timespec(left);
    if (::ppoll(&p, 1, &wait, nullptr) <= 0) continue;
    sockaddr_storage from{};
    socklen_t length = sizeof from;
    const ssize_t got =
        ::recvfrom(command_.fd, buffer.data(), buffer.size(), 0, reinterpret_cast<sockaddr*>(&from), &length);
    if (got > 0) answer({buffer.data(), static_cast<std::size_t>(got)}, from, length);
  }
}

void NatNetServer::send_frame(const Frame& frame, std::int32_t index, double timestamp_s,
                              std::int64_t now_ns) noexcept {
  frame_.frame_number = index;
  frame_.marker_sets.clear();
  frame_.positions.clear();
  frame_.labelled_markers.clear();
  for (std::uint32_t a = 0; a < asset_names_.size(); ++a) {
    frame_.marker_sets.push_back(
        {asset_names_[a], static_cast<std::uint32_t>(frame_.positions.size()), asset_count_[a]});
    for (std::uint32_t k = 0; k < asset_count_[a]; ++k) {
      const std::uint32_t m = asset_markers_[asset_first_[a] + k];
      const bool valid = m < frame.marker_count && frame.valid[m];
      frame_.positions.push_back(valid ? to_natnet(frame.position_mm[m]) : natnet::Position{});
    }
  }
  frame_.other_first = static_cast<std::uint32_t>(frame_.positions.size());
  frame_.other_markers = 0;
  for (std::uint32_t m = 0; m < marker_ids_.size(); ++m) {
    const bool valid = m < frame.marker_count && frame.valid[m];
    natnet::LabelledMarker marker;
    marker.id = marker_ids_[m];
    marker.position = valid ? to_natnet(frame.position_mm[m]) : natnet::Position{};
    marker.size = kMarkerSizeM;
    marker.params = static_cast<std::uint16_t>(natnet::kMarkerHasModel | (valid ? 0 : natnet::kMarkerOccluded));
    frame_.labelled_markers.push_back(marker);
  }
  frame_.timestamp_s = timestamp_s;
  const auto ticks = static_cast<std::uint64_t>(now_ns);
  frame_.mid_exposure_ticks = frame_.data_received_ticks = frame_.transmit_ticks = ticks;
  const std::size_t size = natnet::encode_frame_of_data(packet_, kServerVersion, frame_);
  if (size == 0) {
    ++send_failures_;  // cannot happen for 64 markers in 64 KiB; counted all the same
    return;
  }
  const auto send_to = [&](const sockaddr_storage& to, socklen_t length) {
    if (::sendto(command_.fd, packet_.data(), size, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&to), length) !=
        static_cast<ssize_t>(size)) {
      ++send_failures_;
    }
  };
  if (options_.unicast) {
    for (std::size_t c = 0; c < client_count_; ++c) send_to(client_[c], client_length_[c]);
  } else {
    send_to(multicast_, sizeof(sockaddr_in));
  }
  ++frames_sent_;
}

}  // namespace kata::cli
