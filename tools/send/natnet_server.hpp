#pragma once
// A NatNet 3.0 server for `kata send --format natnet` (docs/sources.md): a recording
// streamed as Motive would stream it, so that integrators can try kata's NatNet source
// (and anything else that speaks NatNet) without a capture system.
//  - the command port (the address it binds) answers NAT_CONNECT with the server info
//    (NatNet 3.0, clock in ns, the data port and the multicast group), model-definition
//    requests with the recording's assets, echo requests with its clock;
//  - frames go to the multicast group (joined by clients on their interface), sent from
//    `interface_address`, or, unicast, to every client that connected (at most 8);
//  - assets: a label's prefix ("Bastian:LFHD") names its asset, labels without one are
//    markers of the asset `default_asset`; each asset is a rigid body with a marker set
//    of the same name, and its markers are labelled markers (model id << 16 | index).
// Positions go out in metres, Y up (kata's mm, Z up converted back); an invalid sample
// is an occluded marker.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/frame.hpp"
#include "engine/ports/clock.hpp"
#include "hal/natnet/natnet_codec.hpp"
#include "hal/net/endpoint.hpp"

namespace kata::cli {

struct NatNetServerOptions {
  net::HostPort command;  // where the command port binds (port 0: the system's choice)
  std::string multicast_group = "239.255.42.99";
  std::uint16_t data_port = 1511;
  bool unicast = false;
  std::string interface_address;  // multicast is sent from this interface ("" = the system's choice)
  std::string default_asset = "kata";
};

class NatNetServer {
 public:
  // Binds and prepares the definitions; throws std::runtime_error / std::invalid_argument.
  // `clock` (monotonic, ns) is the server's clock: echo replies and frame stamps; it
  // must outlive the server.
  NatNetServer(const NatNetServerOptions& options, const MarkerLayout& layout, Clock& clock);
  ~NatNetServer();
  NatNetServer(const NatNetServer&) = delete;
  NatNetServer& operator=(const NatNetServer&) = delete;

  std::uint16_t command_port() const noexcept { return command_.port; }
  // Answers what arrived on the command port until deadline_ns (on the clock).
  void serve_commands_until(std::int64_t deadline_ns) noexcept;
  // Sends one frame (positions in mm, Z up; `index` numbers it).
  void send_frame(const Frame& frame, std::int32_t index, double timestamp_s, std::int64_t now_ns) noexcept;
  std::size_t clients() const noexcept { return client_count_; }
  std::uint64_t frames_sent() const noexcept { return frames_sent_; }
  std::uint64_t send_failures() const noexcept { return send_failures_; }  // datagrams that did not go

 private:
  void answer(std::span<const std::uint8_t> request, const sockaddr_storage& from, socklen_t length) noexcept;

  NatNetServerOptions options_;
  Clock& clock_;
  net::BoundUdp command_;
  sockaddr_storage multicast_{};
  natnet::ServerInfo info_;
  std::vector<std::uint8_t> model_definitions_;  // the encoded NAT_MODELDEF
  // Per layout marker: its asset's id and its index in the asset (1-based).
  std::vector<std::int32_t> marker_ids_;
  std::vector<std::string> asset_names_;
  std::vector<std::uint32_t> asset_first_, asset_count_;  // the asset's markers: layout indices
  std::vector<std::uint32_t> asset_markers_;
  natnet::FrameOfData frame_;
  std::vector<std::uint8_t> packet_;
  std::array<sockaddr_storage, 8> client_{};
  std::array<socklen_t, 8> client_length_{};
  std::size_t client_count_ = 0;
  std::uint64_t frames_sent_ = 0;
  std::uint64_t send_failures_ = 0;
};

}  // namespace kata::cli
