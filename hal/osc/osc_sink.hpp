#pragma once
// PoseSink as OSC over UDP (docs/protocol.md, "OSC"), for TouchDesigner, Max/MSP, Unity,
// Unreal, Godot: each pose packet becomes one message PREFIX/pose and each move-event
// packet one message PREFIX/move, with the motion's and primitive's names as strings so
// that a patch needs no id table (-1 and "" when idle). Sent as one datagram each, non-
// blocking, from the thread that calls send() (the control thread): never_blocks().
//
// Encoded with liblo, without allocating after construction: liblo's messages are
// built once per (motion, primitive) at start, since their strings never change; a
// send writes the numbers into the message's own arguments (lo_message_get_argv) and
// serialises it (lo_message_serialise) into a buffer of ours.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/loop/counters.hpp"
#include "engine/ports/pose_sink.hpp"
#include "engine/protocol/link_log.hpp"
#include "engine/tables/tables.hpp"
#include "hal/net/endpoint.hpp"
#include "hal/net/udp_pose_sink.hpp"

namespace kata::osc {

// The argument lists (OSC type tags, after the comma) of the two messages.
inline constexpr const char* kPoseTypes = "iisisiffi";  // sequence motion_id motion_name primitive_id
                                                        // primitive_name actor_frame estimate_mm score flags
inline constexpr const char* kMoveTypes = "iisisfffi";  // sequence motion_id motion_name primitive_id
                                                        // primitive_name duration_s peak_speed_mm_s quality
                                                        // pose_sequence
inline constexpr const char* kDefaultPrefix = "/kata";

// "" or an OSC address of printable ASCII starting with '/', not ending with one, at
// most 64 bytes, without the characters OSC reserves for patterns (space # * , ? [ ] { }).
// Returns what is wrong, or "" when it is fine.
std::string address_prefix_problem(const std::string& prefix);

class OscSink final : public PoseSink {
 public:
  // Names from `tables` (copied); throws std::invalid_argument for a bad prefix and what
  // the UDP sink throws for the destination.
  OscSink(const net::HostPort& destination, const Tables& tables, const std::string& prefix = kDefaultPrefix,
          LinkLogFn log = log_link_to_stderr);
  ~OscSink() override;
  OscSink(const OscSink&) = delete;
  OscSink& operator=(const OscSink&) = delete;

  // A pose packet (48 bytes) or a move-event packet (docs/protocol.md); anything else
  // (which kata never sends) is counted as a failure.
  bool send(std::span<const std::uint8_t> packet) noexcept override;
  bool never_blocks() const noexcept override { return true; }
  SinkCounters counters() const noexcept override;

  // The bytes of the last datagram sent (a test decodes them).
  std::span<const std::uint8_t> last_datagram() const noexcept { return {buffer_.data(), last_size_}; }

 private:
  struct Message;  // a liblo message and its arguments
  std::size_t pose_index(std::uint16_t motion, std::uint16_t primitive) const noexcept;
  std::size_t move_index(std::uint16_t motion, std::uint16_t primitive) const noexcept;
  bool send_message(const Message& message, const std::string& path) noexcept;
  void free_messages() noexcept;

  std::string pose_path_;
  std::string move_path_;
  // [0]: idle or an unknown motion; then per motion: (motion, no primitive), then each primitive.
  std::vector<Message> pose_messages_;
  std::vector<std::size_t> pose_first_;  // per motion, its (motion, no primitive) index
  // [0]: an unknown motion; then per motion: the whole motion, then each primitive.
  std::vector<Message> move_messages_;
  std::vector<std::size_t> move_first_;
  std::vector<std::size_t> primitive_counts_;
  std::vector<std::uint8_t> buffer_;  // the largest message's size
  std::size_t last_size_ = 0;
  net::UdpPoseSink datagrams_;
  CountsOf<SinkCounters> rejected_;  // packets that were neither kind (failures only)
};

}  // namespace kata::osc
