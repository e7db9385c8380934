#pragma once
// The ReActor wire format as this project models it (docs/reactor.md): the vendor's
// protocol is not public, so this is the one place that knows the byte layout. A real
// unit needs a new codec with the same interface, nothing else.
//
// Packet, little-endian, 20 + 12 M bytes:
//   0  sync        4 bytes ASCII "RACT"
//   4  length      u16, whole packet in bytes (20 + 12 M)
//   6  version     u8 = 1
//   7  markers     u8 = M (30 for the ReActor, at most kMaxMarkers)
//   8  sequence    u32, +1 per frame, wraps
//   12 device time u32, microseconds on the device's clock, wraps
//   16 M x (x, y, z) f32 in mm, NaN = occluded
//   16 + 12 M      CRC-32 (zlib/IEEE) of every byte before it
//
// Pure: no libusb, no threads. Decoding is noexcept and allocation-free after
// construction, so it can run on the acquisition thread.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/frame.hpp"

namespace kata::reactor {

inline constexpr std::array<std::uint8_t, 4> kSync = {'R', 'A', 'C', 'T'};
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kHeaderBytes = 16;
inline constexpr std::size_t kCrcBytes = 4;
inline constexpr std::size_t kBytesPerMarker = 12;
inline constexpr std::size_t kReactorMarkers = 30;

constexpr std::size_t packet_bytes(std::size_t markers) { return kHeaderBytes + kBytesPerMarker * markers + kCrcBytes; }
inline constexpr std::size_t kMaxPacketBytes = packet_bytes(kMaxMarkers);
inline constexpr std::size_t kReactorPacketBytes = packet_bytes(kReactorMarkers);

// The 30 marker labels of the ReActor, in packet order: the CMU/HDM05 41-marker
// protocol without its redundant markers (the set the paper's setting uses).
const std::vector<std::string>& reactor_marker_labels();
MarkerLayout reactor_layout();

// Encodes one packet (the device model's side: tests and simulators). Positions of
// markers not valid in `frame` are sent as NaN. `out` must hold
// packet_bytes(frame.marker_count) bytes; returns the bytes written, or 0 when the
// frame has more than 255 or kMaxMarkers markers or `out` is too small.
std::size_t encode_packet(const Frame& frame, std::uint32_t sequence, std::uint32_t device_time_us, std::uint8_t* out,
                          std::size_t out_capacity) noexcept;
// Convenience for tests: a fresh vector holding one packet.
std::vector<std::uint8_t> encode_packet(const Frame& frame, std::uint32_t sequence, std::uint32_t device_time_us);

// Monotonic counters of everything the decoder rejected or inferred.
struct DecoderCounters {
  std::uint64_t packets = 0;          // valid packets decoded
  std::uint64_t skipped_bytes = 0;    // bytes discarded while looking for a sync word
  std::uint64_t bad_header = 0;       // sync found, but version/length/marker count impossible
  std::uint64_t bad_crc = 0;          // complete candidate packet whose CRC-32 did not match
  std::uint64_t sequence_gaps = 0;    // times the sequence did not advance by exactly 1
  std::uint64_t missing_packets = 0;  // packets the sequence numbers say never arrived
  std::uint64_t overflow_bytes = 0;   // bytes refused by push() because the buffer was full

  std::uint64_t rejected() const { return bad_header + bad_crc; }
};

// One decoded packet.
struct DecodedPacket {
  Frame frame;  // positions, validity, marker_count; sequence below;
                // capture_time_ns is left 0 (the source stamps it)
  std::uint32_t device_sequence = 0;
  std::uint32_t device_time_us = 0;
};

// Bytes in, packets out. A bounded buffer (capacity fixed at construction, at least two
// maximal packets) holds bytes not yet decoded. After a bad candidate the decoder moves
// one byte on and looks for the next sync word, so garbage costs only the packets it
// overlaps: it never skips past the start of a valid packet.
class ReactorDecoder {
 public:
  static constexpr std::size_t kDefaultCapacity = 8 * kMaxPacketBytes;
  explicit ReactorDecoder(std::size_t capacity_bytes = kDefaultCapacity);

  // Appends up to `size` bytes; returns how many were taken (the rest count as
  // overflow_bytes). Call next() until it returns false before pushing more: then
  // at least capacity - kMaxPacketBytes bytes are always free.
  std::size_t push(const std::uint8_t* data, std::size_t size) noexcept;

  // Decodes the next valid packet into `out`; false when the buffered bytes do not yet
  // hold one. `out.frame.sequence` is the device sequence extended to 64 bits: it
  // advances by the device's step (1, or more over a gap) and by 1 after a backwards
  // jump or a reset(), so it strictly increases.
  bool next(DecodedPacket& out) noexcept;

  // Forgets buffered bytes (e.g. after the device was lost); counters and the
  // extended sequence continue.
  void reset() noexcept;

  std::size_t buffered() const noexcept { return end_ - begin_; }
  std::size_t capacity() const noexcept { return buffer_.size(); }
  const DecoderCounters& counters() const noexcept { return counters_; }

 private:
  void compact() noexcept;
  void track_sequence(std::uint32_t device_sequence, DecodedPacket& out) noexcept;

  std::vector<std::uint8_t> buffer_;
  std::size_t begin_ = 0;  // first byte not yet consumed
  std::size_t end_ = 0;    // one past the last byte pushed
  DecoderCounters counters_;
  bool have_last_sequence_ = false;
  std::uint32_t last_device_sequence_ = 0;
  std::uint64_t extended_sequence_ = 0;
};

}  // namespace kata::reactor
