#pragma once
// What `kata display` does with the bytes that arrive, before anything is drawn: the
// project's decoder (engine/protocol/pose_stream: CRC checked, rejected packets counted
// by kind, sequence gaps counted), then the display's own rules:
//  - a packet whose sequence is not after the newest one seen (reordered or repeated:
//    the decoder's out_of_order) is stale and not drawn: a display never steps back;
//  - a packet is checked against the tables (PoseFrameRenderer::check): an unknown
//    motion or primitive, or an actor frame beyond the motion, is rejected, not drawn.
// Move-event packets ("KMOV", docs/protocol.md) go through the same decoder: a valid
// one whose event sequence is after the newest event seen and whose motion and
// primitive (or kWholeMotion) the tables have is passed on (the overlay's last move);
// it is never drawn by itself. Stale, unknown and corrupted events are counted.
// Every fault is counted; the first of each kind is logged with what and where.
// Fixed state, no allocation, no exceptions; one thread.
#include <array>
#include <cstdint>
#include <span>

#include "engine/protocol/link_log.hpp"
#include "engine/protocol/pose_stream.hpp"
#include "tools/display/pose_frame.hpp"

namespace kata::display {

struct IntakeCounts {
  std::uint64_t accepted = 0;  // packets passed on to be drawn (kDraw and kNoPose)
  std::uint64_t no_pose = 0;   // of those, packets without a motion
  std::uint64_t stale = 0;     // valid packets not after the newest (= the decoder's out_of_order)
  // Rejected against the tables, by PacketVerdict (kDraw, kNoPose stay 0).
  std::array<std::uint64_t, kPacketVerdictKinds> rejected{};
  std::uint64_t rejected_of(PacketVerdict v) const { return rejected[static_cast<std::size_t>(v)]; }
  std::uint64_t rejected_total() const;
  // Move events.
  std::uint64_t moves = 0;           // valid events passed on
  std::uint64_t stale_moves = 0;     // valid events not after the newest one (the decoder's out_of_order_events)
  std::uint64_t rejected_moves = 0;  // valid events whose motion or primitive the tables do not have
};

class DisplayIntake {
 public:
  // `where` names the link in log lines ("udp 127.0.0.1:9000", "serial /dev/ttyUSB0");
  // it must outlive the intake.
  DisplayIntake(const PoseFrameRenderer& renderer, const char* where, LinkLogFn log = log_link_to_stderr);

  // One UDP datagram from `sender` (for the log; may be null). Calls on_packet(const
  // PosePacket&) when it is to be drawn, on_event(const MoveEventPacket&) for a move
  // event to be shown.
  template <class OnPacket, class OnEvent>
  void take_datagram(std::span<const std::uint8_t> datagram, const char* sender, OnPacket&& on_packet,
                     OnEvent&& on_event) {
    PosePacket packet;
    MoveEventPacket event;
    const PoseStreamCounters before = decoder_.counters();
    switch (decoder_.decode_datagram(datagram, packet, event)) {
      case StreamPacketKind::kPose:
        if (admit(packet, before.out_of_order, sender)) on_packet(packet);
        break;
      case StreamPacketKind::kMoveEvent:
        if (admit_event(event, before.out_of_order_events, sender)) on_event(event);
        break;
      case StreamPacketKind::kRejected: note_rejected(before, datagram.size(), sender); break;
    }
  }
  // The pose-only form: move events are counted, not passed on.
  template <class OnPacket>
  void take_datagram(std::span<const std::uint8_t> datagram, const char* sender, OnPacket&& on_packet) {
    take_datagram(datagram, sender, on_packet, [](const MoveEventPacket&) {});
  }

  // A chunk of the serial byte stream (COBS frames ended by 0x00, any split).
  template <class OnPacket, class OnEvent>
  void take_stream(std::span<const std::uint8_t> bytes, OnPacket&& on_packet, OnEvent&& on_event) {
    std::uint64_t stale_before = decoder_.counters().out_of_order;
    std::uint64_t stale_events_before = decoder_.counters().out_of_order_events;
    decoder_.feed_stream(
        bytes,
        [&](const PosePacket& packet) {
          if (admit(packet, stale_before, nullptr)) on_packet(packet);
          stale_before = decoder_.counters().out_of_order;
          stale_events_before = decoder_.counters().out_of_order_events;
        },
        [&](const MoveEventPacket& event) {
          if (admit_event(event, stale_events_before, nullptr)) on_event(event);
          stale_before = decoder_.counters().out_of_order;
          stale_events_before = decoder_.counters().out_of_order_events;
        });
    note_stream_faults();
  }
  template <class OnPacket>
  void take_stream(std::span<const std::uint8_t> bytes, OnPacket&& on_packet) {
    take_stream(bytes, on_packet, [](const MoveEventPacket&) {});
  }

  const PoseStreamCounters& decoder_counters() const noexcept { return decoder_.counters(); }
  const IntakeCounts& counts() const noexcept { return counts_; }
  // Bad packets (decoder rejections of either kind and serial framing errors), for the
  // overlay.
  std::uint64_t bad_total() const noexcept;

  // The summary line's figures, "name value" pairs separated by spaces (docs/display.md):
  // accepted no_pose stale unknown_motion unknown_primitive out_of_range short long
  // bad_magic bad_version bad_crc reserved framing gaps, then the move events: moves
  // stale_moves rejected_moves bad_moves (every decoder rejection of a "KMOV" packet)
  // move_gaps. Into a caller buffer.
  void format_counts(char* out, std::size_t size) const noexcept;

 private:
  bool admit(const PosePacket& packet, std::uint64_t stale_before, const char* sender) noexcept;
  bool admit_event(const MoveEventPacket& event, std::uint64_t stale_before, const char* sender) noexcept;
  void note_rejected(const PoseStreamCounters& before, std::size_t size, const char* sender) noexcept;
  void note_bad(PoseDecodeError error, std::size_t size, const char* sender) noexcept;
  void note_bad_event(MoveEventDecodeError error, std::size_t size, const char* sender) noexcept;
  void note_stream_faults() noexcept;
  // Logs "kata display: WHERE[ from SENDER]: " + the formatted message, unless `logged`
  // (the fault's kind was logged already) or there is no log; then sets `logged`.
  [[gnu::format(printf, 4, 5)]] void log_once(bool& logged, const char* sender, const char* format, ...) noexcept;

  const PoseFrameRenderer& renderer_;
  const char* where_;
  LinkLogFn log_;
  PoseStreamDecoder decoder_;
  IntakeCounts counts_;
  std::array<bool, kPoseDecodeErrorKinds> logged_bad_{};
  std::array<bool, kPacketVerdictKinds> logged_verdict_{};
  std::array<bool, kMoveEventDecodeErrorKinds> logged_bad_event_{};
  bool logged_stale_move_ = false;
  bool logged_rejected_move_ = false;
  bool logged_stale_ = false;
  bool logged_framing_ = false;
};

}  // namespace kata::display
