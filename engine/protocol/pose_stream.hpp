#pragma once
// The receiving end of the pose link, used by the tests and by the display: takes what
// arrived (one UDP datagram, or any chunk of the serial byte stream) and yields the
// decoded pose packets, counting every packet it rejects by kind and every gap in the
// sequence numbers. Fixed capacity, no allocation, no exceptions; one thread.
#include <array>
#include <cstdint>
#include <span>

#include "engine/protocol/cobs.hpp"
#include "engine/protocol/pose_packet.hpp"

namespace kata {

struct PoseStreamCounters {
  std::uint64_t packets = 0;          // valid packets yielded
  // Rejected packets by PoseDecodeError (index 0, kNone, stays 0).
  std::array<std::uint64_t, kPoseDecodeErrorKinds> rejected{};
  std::uint64_t framing_errors = 0;   // serial: runs that were not valid COBS, or oversized
  std::uint64_t missing = 0;          // packets skipped by the sequence numbers (sum of gaps)
  std::uint64_t out_of_order = 0;     // packets whose sequence is not after the previous one

  std::uint64_t rejected_of(PoseDecodeError kind) const { return rejected[static_cast<std::size_t>(kind)]; }
  std::uint64_t rejected_total() const;
};

class PoseStreamDecoder {
 public:
  // One UDP datagram = one packet. Returns why it was rejected, or kNone with `out` set.
  PoseDecodeError decode_datagram(std::span<const std::uint8_t> datagram, PosePacket& out) noexcept;

  // A chunk of the serial stream (COBS frames ended by 0x00, any split across chunks):
  // calls on_packet(const PosePacket&) for every valid packet it completes.
  template <class OnPacket>
  void feed_stream(std::span<const std::uint8_t> bytes, OnPacket&& on_packet) {
    PosePacket packet;
    for (const std::uint8_t byte : bytes) {
      switch (framer_.push(byte)) {
        case CobsFrameReader::Event::kFrame:
          if (decode_datagram(framer_.frame(), packet) == PoseDecodeError::kNone) on_packet(packet);
          break;
        case CobsFrameReader::Event::kMalformed:
        case CobsFrameReader::Event::kOversized:
          ++counters_.framing_errors;
          break;
        case CobsFrameReader::Event::kNone:
          break;
      }
    }
  }

  const PoseStreamCounters& counters() const noexcept { return counters_; }

 private:
  void track_sequence(std::uint32_t sequence) noexcept;

  CobsFrameReader framer_;
  PoseStreamCounters counters_;
  bool seen_any_ = false;
  std::uint32_t last_sequence_ = 0;
};

}  // namespace kata
