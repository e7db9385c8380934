#pragma once
// The receiving end of the pose link, used by the tests and by the display: takes what
// arrived (one UDP datagram, or any chunk of the serial byte stream) and yields the
// decoded packets of both kinds the engine sends on it, the pose packet ("KATA", one
// per period) and the move-event packet ("KMOV", after the pose of a period in which a
// move completed), counting every packet it rejects by kind and every gap in each
// kind's own sequence numbers. Fixed capacity, no allocation, no exceptions; one thread.
//
// Dispatch: a datagram or frame that begins with "KMOV" is decoded as a move event,
// anything else as a pose packet (so garbage is counted among the rejected pose
// packets, as before move events existed).
#include <array>
#include <cstdint>
#include <span>

#include "engine/protocol/cobs.hpp"
#include "engine/protocol/move_event_packet.hpp"
#include "engine/protocol/pose_packet.hpp"

namespace kata {

struct PoseStreamCounters {
  std::uint64_t packets = 0;  // valid pose packets yielded
  // Rejected pose packets by PoseDecodeError (index 0, kNone, stays 0).
  std::array<std::uint64_t, kPoseDecodeErrorKinds> rejected{};
  std::uint64_t framing_errors = 0;  // serial: runs that were not valid COBS, or oversized (either kind)
  std::uint64_t missing = 0;         // pose packets skipped by the pose sequence numbers (sum of gaps)
  std::uint64_t out_of_order = 0;    // pose packets whose sequence is not after the previous one
  // Move events (their own sequence numbers; a lost pose packet is no event gap).
  std::uint64_t events = 0;                                                 // valid move-event packets
  std::array<std::uint64_t, kMoveEventDecodeErrorKinds> rejected_events{};  // by MoveEventDecodeError
  std::uint64_t missing_events = 0;
  std::uint64_t out_of_order_events = 0;

  std::uint64_t rejected_of(PoseDecodeError kind) const { return rejected[static_cast<std::size_t>(kind)]; }
  std::uint64_t rejected_total() const;
  std::uint64_t rejected_event_of(MoveEventDecodeError kind) const {
    return rejected_events[static_cast<std::size_t>(kind)];
  }
  std::uint64_t rejected_events_total() const;
};

// What one datagram or frame turned out to be.
enum class StreamPacketKind : std::uint8_t {
  kRejected = 0,  // neither kind decoded (counted by its error)
  kPose,
  kMoveEvent,
};

class PoseStreamDecoder {
 public:
  // One UDP datagram = one packet, of either kind. Sets `pose` or `event` (only the one
  // the result names) and counts the packet.
  StreamPacketKind decode_datagram(std::span<const std::uint8_t> datagram, PosePacket& pose,
                                   MoveEventPacket& event) noexcept;

  // The pose-only form (receivers that ignore events): returns why the datagram is not a
  // pose packet, or kNone with `out` set. A move-event datagram is decoded and counted
  // (events or rejected_events, never `rejected`) and returns kBadMagic: it is not a
  // pose packet; `out` is untouched.
  PoseDecodeError decode_datagram(std::span<const std::uint8_t> datagram, PosePacket& out) noexcept;

  // A chunk of the serial stream (COBS frames ended by 0x00, any split across chunks):
  // calls on_pose(const PosePacket&) for every valid pose packet and
  // on_event(const MoveEventPacket&) for every valid move event it completes.
  template <class OnPose, class OnEvent>
  void feed_stream(std::span<const std::uint8_t> bytes, OnPose&& on_pose, OnEvent&& on_event) {
    PosePacket pose;
    MoveEventPacket event;
    for (const std::uint8_t byte : bytes) {
      switch (framer_.push(byte)) {
        case CobsFrameReader::Event::kFrame:
          switch (decode_datagram(framer_.frame(), pose, event)) {
            case StreamPacketKind::kPose: on_pose(pose); break;
            case StreamPacketKind::kMoveEvent: on_event(event); break;
            case StreamPacketKind::kRejected: break;
          }
          break;
        case CobsFrameReader::Event::kMalformed:
        case CobsFrameReader::Event::kOversized: ++counters_.framing_errors; break;
        case CobsFrameReader::Event::kNone: break;
      }
    }
  }

  // The pose-only form: move events are decoded and counted, not yielded.
  template <class OnPacket>
  void feed_stream(std::span<const std::uint8_t> bytes, OnPacket&& on_packet) {
    feed_stream(bytes, on_packet, [](const MoveEventPacket&) {});
  }

  const PoseStreamCounters& counters() const noexcept { return counters_; }

 private:
  // Decodes either kind and counts it; pose_error says why it is not a pose packet
  // (kBadMagic for anything beginning "KMOV"). `pose` is written only for a valid pose
  // packet, `event` only for a valid event.
  StreamPacketKind decode_one(std::span<const std::uint8_t> datagram, PosePacket& pose, MoveEventPacket& event,
                              PoseDecodeError& pose_error) noexcept;

  // One kind's sequence numbers.
  struct SequenceTracker {
    bool seen_any = false;
    std::uint32_t last = 0;
    void track(std::uint32_t sequence, std::uint64_t& missing, std::uint64_t& out_of_order) noexcept;
  };

  CobsFrameReader framer_;
  PoseStreamCounters counters_;
  SequenceTracker poses_;
  SequenceTracker events_;
};

}  // namespace kata
