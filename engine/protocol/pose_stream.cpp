#include "engine/protocol/pose_stream.hpp"

#include <numeric>

namespace kata {

std::uint64_t PoseStreamCounters::rejected_total() const {
  return std::accumulate(rejected.begin(), rejected.end(), std::uint64_t{0});
}

std::uint64_t PoseStreamCounters::rejected_events_total() const {
  return std::accumulate(rejected_events.begin(), rejected_events.end(), std::uint64_t{0});
}

StreamPacketKind PoseStreamDecoder::decode_one(std::span<const std::uint8_t> datagram, PosePacket& pose,
                                               MoveEventPacket& event, PoseDecodeError& pose_error) noexcept {
  if (has_move_event_magic(datagram)) {
    pose_error = PoseDecodeError::kBadMagic;  // whatever it is, it is not a pose packet
    const MoveEventDecodeError error = decode_move_event_packet(datagram, event);
    if (error != MoveEventDecodeError::kNone) {
      ++counters_.rejected_events[static_cast<std::size_t>(error)];
      return StreamPacketKind::kRejected;
    }
    ++counters_.events;
    events_.track(event.sequence, counters_.missing_events, counters_.out_of_order_events);
    return StreamPacketKind::kMoveEvent;
  }
  pose_error = decode_pose_packet(datagram, pose);
  if (pose_error != PoseDecodeError::kNone) {
    ++counters_.rejected[static_cast<std::size_t>(pose_error)];
    return StreamPacketKind::kRejected;
  }
  ++counters_.packets;
  poses_.track(pose.sequence, counters_.missing, counters_.out_of_order);
  return StreamPacketKind::kPose;
}

StreamPacketKind PoseStreamDecoder::decode_datagram(std::span<const std::uint8_t> datagram, PosePacket& pose,
                                                    MoveEventPacket& event) noexcept {
  PoseDecodeError ignored = PoseDecodeError::kNone;
  return decode_one(datagram, pose, event, ignored);
}

PoseDecodeError PoseStreamDecoder::decode_datagram(std::span<const std::uint8_t> datagram, PosePacket& out) noexcept {
  MoveEventPacket event;
  PoseDecodeError error = PoseDecodeError::kNone;
  decode_one(datagram, out, event, error);
  return error;
}

void PoseStreamDecoder::SequenceTracker::track(std::uint32_t sequence, std::uint64_t& missing,
                                               std::uint64_t& out_of_order) noexcept {
  if (seen_any) {
    // Modular difference, so the wrap from 2^32 - 1 to 0 is no gap.
    const std::uint32_t step = sequence - last;
    if (step == 0 || step > 0x80000000u) {
      ++out_of_order;
      return;  // keep the newest sequence seen as the reference
    }
    missing += step - 1;
  }
  seen_any = true;
  last = sequence;
}

}  // namespace kata
