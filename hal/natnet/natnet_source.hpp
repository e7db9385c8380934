#pragma once
// MocapSource over OptiTrack NatNet (docs/sources.md): a client of a Motive server.
//
// Opening (the constructor, before the loop starts; it may allocate and throw):
//  - a command socket on an ephemeral port sends NAT_CONNECT to the server's command
//    port and reads NAT_SERVERINFO: the NatNet version, the data port and, for
//    multicast, the group;
//  - the data channel: multicast (a socket on the data port that joins the group on the
//    local interface) or unicast (frames come to the command socket, which then sends
//    keep-alives), as the server says or as `force_unicast` overrides;
//  - NAT_REQUEST_MODELDEF, then the layout from the definitions: one marker per named
//    member of a rigid body or skeleton, labelled "Asset:Marker" (the asset's name, its
//    marker set's or, from NatNet 4.0, its own marker names). Markers of no model
//    (unlabelled, point cloud) and marker sets of no asset ("all") are not in it.
// Reading (next_frame, the acquisition thread; nothing allocates, throws or locks):
//  - frames of data: the labelled markers of the layout's models, metres to mm and the
//    server's up axis to kata's Z up; an occluded marker is invalid. A frame that says
//    the tracked models changed gets the definitions requested again; they are mapped
//    onto the layout by name (the layout itself is fixed once open: a marker that
//    appears later is counted, not added).
//  - a malformed or truncated packet is counted by kind, logged once per kind, dropped;
//  - no frame for `lost_after_ns`: the server is lost (counted); the source says
//    NAT_CONNECT again every `retry_every_ns` until the server answers (counted as a
//    reconnect), requests the definitions again and goes on, without a restart.
//  - echo requests every `echo_every_ns` estimate the server's clock against ours, and
//    so the latency from the camera's mid-exposure to the frame's arrival.
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "engine/core/frame.hpp"
#include "engine/core/recording.hpp"
#include "engine/loop/counters.hpp"
#include "engine/ports/clock.hpp"
#include "engine/ports/mocap_source.hpp"
#include "engine/protocol/link_log.hpp"
#include "hal/natnet/natnet_codec.hpp"
#include "hal/net/endpoint.hpp"

namespace kata::natnet {

struct NatNetSourceOptions {
  net::HostPort server;                            // the command port (kDefaultCommandPort when 0)
  std::string local_address;                       // the interface that joins the multicast group; "" = any
  bool force_unicast = false;                      // read frames as unicast whatever the server says
  UpAxis server_up = UpAxis::Y;                    // Motive streams Y up unless told otherwise
  std::int64_t answer_timeout_ns = 1'000'000'000;  // per request while opening
  int attempts = 3;                                // NAT_CONNECT tries while opening
  std::int64_t lost_after_ns = 1'000'000'000;
  std::int64_t retry_every_ns = 500'000'000;
  std::int64_t keepalive_every_ns = 1'000'000'000;  // unicast only
  std::int64_t echo_every_ns = 1'000'000'000;
};

// Counts the acquisition thread writes; any thread reads them.
struct NatNetCounts {
  std::uint64_t frames = 0;           // frames delivered
  std::uint64_t bad_packets = 0;      // datagrams refused by the decoder
  std::uint64_t frame_gaps = 0;       // frames missing by the server's frame numbers
  std::uint64_t model_changes = 0;    // definitions received again after a change
  std::uint64_t unknown_markers = 0;  // labelled markers of a model with no layout marker
  std::uint64_t lost = 0;             // server lost (no frame for lost_after_ns)
  std::uint64_t reconnects = 0;       // server answered again after being lost
  std::uint64_t echo_replies = 0;
  std::uint64_t latency_ns = 0;  // last estimate: mid-exposure to arrival (0 until known)
};

// Thrown by the constructor when the server does not answer at all (not running, not
// streaming, a wrong command port): a caller may wait for it (kata run does).
struct NatNetServerAbsent : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class NatNetSource final : public MocapSource {
 public:
  // Throws std::runtime_error naming the server and what did not answer, or
  // std::invalid_argument for a layout kata cannot hold (no named marker, or more than
  // kMaxMarkers). `clock` must outlive the source.
  // Not copyable (it owns its sockets).
  NatNetSource(const NatNetSourceOptions& options, Clock& clock, LinkLogFn log = log_link_to_stderr);

  const MarkerLayout& layout() const noexcept override { return layout_; }
  SourceStatus next_frame(Frame& out, std::int64_t timeout_ns) noexcept override;
  SourceCounters counters() const noexcept override;
  NatNetCounts counts() const noexcept { return counts_.snapshot(); }
  std::uint64_t refused(DecodeError kind) const noexcept;

  const ServerInfo& server_info() const noexcept { return server_; }
  bool unicast() const noexcept { return unicast_; }
  // The server's frame rate, from the timestamps of the frames read while opening.
  double rate_hz() const noexcept override { return rate_hz_; }
  std::uint16_t command_port() const noexcept { return command_.port(); }

 private:
  struct Member {
    std::int32_t id = 0;  // model id << 16 | member id, as frames carry it
    std::uint16_t slot = 0;
  };

  void send_to_server(std::span<const std::uint8_t> bytes) noexcept;
  void send_request(MessageId id) noexcept;
  void send_connect() noexcept;
  // The next datagram on `fd` into buffer_ before `deadline` (the clock's ns), its size,
  // or 0 at the deadline (opening only).
  std::size_t receive_before(int fd, std::int64_t deadline);
  // Waits for `id` on the command socket (opening only).
  std::size_t await_answer(MessageId id, const char* what);
  void open_data_channel();
  void build_layout();
  void map_members() noexcept;
  void estimate_rate();
  // One datagram in buffer_ from `fd`: true when it became a frame in `out`.
  bool take_datagram(std::size_t size, Frame& out) noexcept;
  bool take_frame(std::span<const std::uint8_t> bytes, Frame& out) noexcept;
  void take_command(std::span<const std::uint8_t> bytes) noexcept;
  void refuse(DecodeError error, const char* what) noexcept;
  void housekeeping(std::int64_t now) noexcept;
  void found_again(const char* how) noexcept;

  NatNetSourceOptions options_;
  Clock& clock_;
  LinkLogFn log_;
  net::ResolvedAddress server_address_;
  char server_text_[64] = {};
  net::UdpSocket command_;
  net::UdpSocket data_;  // fd -1 in unicast
  ServerInfo server_;
  bool unicast_ = false;
  MarkerLayout layout_;
  std::array<Member, kMaxMarkers> members_{};
  std::size_t member_count_ = 0;
  ModelDefinitions models_;
  FrameOfData frame_;
  std::array<std::uint8_t, kMaxPacketBytes + 1> buffer_{};
  double rate_hz_ = 0.0;

  // Acquisition thread only.
  std::int64_t last_frame_ns_ = 0;
  std::int64_t next_keepalive_ns_ = 0;
  std::int64_t next_echo_ns_ = 0;
  std::int64_t next_retry_ns_ = 0;
  bool lost_ = false;
  bool models_requested_ = false;
  bool have_frame_number_ = false;
  std::int32_t last_frame_number_ = 0;
  std::uint64_t sequence_ = 0;
  bool have_offset_ = false;
  double clock_offset_ns_ = 0.0;  // our monotonic ns minus the server's clock in ns
  std::array<bool, kDecodeErrorKinds> logged_{};

  CountsOf<NatNetCounts> counts_;
  std::array<std::atomic<std::uint64_t>, kDecodeErrorKinds> refused_{};
};

}  // namespace kata::natnet
