#include "hal/reactor/reactor_codec.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace kata::reactor {

namespace {

std::uint32_t crc32_of(const std::uint8_t* data, std::size_t size) {
  return static_cast<std::uint32_t>(crc32_z(0UL, reinterpret_cast<const Bytef*>(data), size));
}

std::uint16_t load_u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }

std::uint32_t load_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

void store_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}

void store_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace

const std::vector<std::string>& reactor_marker_labels() {
  static const std::vector<std::string> labels = {"LFHD", "RFHD", "C7",   "CLAV", "LSHO", "LELB", "LFRM", "LWRA",
                                                  "LWRB", "LFIN", "RSHO", "RELB", "RFRM", "RWRA", "RWRB", "RFIN",
                                                  "LFWT", "RFWT", "LBWT", "RBWT", "LKNE", "LANK", "LHEE", "LTOE",
                                                  "LMT5", "RKNE", "RANK", "RHEE", "RTOE", "RMT5"};
  return labels;
}

MarkerLayout reactor_layout() { return MarkerLayout{reactor_marker_labels()}; }

std::size_t encode_packet(const Frame& frame, std::uint32_t sequence, std::uint32_t device_time_us, std::uint8_t* out,
                          std::size_t out_capacity) noexcept {
  const std::size_t markers = frame.marker_count;
  if (markers > kMaxMarkers || markers > std::numeric_limits<std::uint8_t>::max()) return 0;
  const std::size_t size = packet_bytes(markers);
  if (out == nullptr || out_capacity < size) return 0;
  std::memcpy(out, kSync.data(), kSync.size());
  store_u16(out + 4, static_cast<std::uint16_t>(size));
  out[6] = kVersion;
  out[7] = static_cast<std::uint8_t>(markers);
  store_u32(out + 8, sequence);
  store_u32(out + 12, device_time_us);
  std::uint8_t* p = out + kHeaderBytes;
  for (std::size_t i = 0; i < markers; ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      const float v = frame.valid[i] ? frame.position_mm[i][axis] : std::numeric_limits<float>::quiet_NaN();
      store_u32(p, std::bit_cast<std::uint32_t>(v));
      p += 4;
    }
  }
  store_u32(p, crc32_of(out, size - kCrcBytes));
  return size;
}

std::vector<std::uint8_t> encode_packet(const Frame& frame, std::uint32_t sequence, std::uint32_t device_time_us) {
  std::vector<std::uint8_t> bytes(packet_bytes(std::min<std::size_t>(frame.marker_count, kMaxMarkers)));
  bytes.resize(encode_packet(frame, sequence, device_time_us, bytes.data(), bytes.size()));
  return bytes;
}

ReactorDecoder::ReactorDecoder(std::size_t capacity_bytes) : buffer_(std::max(capacity_bytes, 2 * kMaxPacketBytes)) {}

void ReactorDecoder::compact() noexcept {
  if (begin_ == 0) return;
  std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
  end_ -= begin_;
  begin_ = 0;
}

std::size_t ReactorDecoder::push(const std::uint8_t* data, std::size_t size) noexcept {
  if (size == 0 || data == nullptr) return 0;
  if (buffer_.size() - end_ < size) compact();
  const std::size_t taken = std::min(size, buffer_.size() - end_);
  std::memcpy(buffer_.data() + end_, data, taken);
  end_ += taken;
  counters_.overflow_bytes += size - taken;
  return taken;
}

void ReactorDecoder::reset() noexcept {
  begin_ = end_ = 0;
  // The next packet starts a new run: its sequence is taken as +1, not as a gap.
  have_last_sequence_ = false;
}

void ReactorDecoder::track_sequence(std::uint32_t device_sequence, DecodedPacket& out) noexcept {
  if (!have_last_sequence_) {
    // First packet ever: the device's own number; after a reset: one past the last.
    extended_sequence_ = counters_.packets == 0 ? device_sequence : extended_sequence_ + 1;
  } else {
    const std::uint32_t step = device_sequence - last_device_sequence_;  // modulo 2^32
    if (step == 1) {
      extended_sequence_ += 1;
    } else if (step != 0 && step < (std::uint32_t{1} << 31)) {
      ++counters_.sequence_gaps;
      counters_.missing_packets += step - 1;
      extended_sequence_ += step;
    } else {
      // A repeat or a backwards jump (the device restarted its count): not a loss we
      // can size; count it and keep the extended sequence increasing.
      ++counters_.sequence_gaps;
      extended_sequence_ += 1;
    }
  }
  have_last_sequence_ = true;
  last_device_sequence_ = device_sequence;
  out.device_sequence = device_sequence;
  out.frame.sequence = extended_sequence_;
}

bool ReactorDecoder::next(DecodedPacket& out) noexcept {
  for (;;) {
    const std::uint8_t* const data = buffer_.data();
    const std::uint8_t* const found = std::search(data + begin_, data + end_, kSync.begin(), kSync.end());
    if (found == data + end_) {
      // No sync word: keep only a tail that may be the start of one.
      const std::size_t keep = std::min<std::size_t>(end_ - begin_, kSync.size() - 1);
      counters_.skipped_bytes += (end_ - begin_) - keep;
      begin_ = end_ - keep;
      if (begin_ == end_) begin_ = end_ = 0;
      return false;
    }
    const std::size_t start = static_cast<std::size_t>(found - data);
    counters_.skipped_bytes += start - begin_;
    begin_ = start;
    const std::size_t available = end_ - begin_;
    if (available < kHeaderBytes) return false;

    const std::uint8_t* const p = data + begin_;
    const std::size_t length = load_u16(p + 4);
    const std::uint8_t version = p[6];
    const std::size_t markers = p[7];
    if (version != kVersion || markers > kMaxMarkers || length != packet_bytes(markers)) {
      ++counters_.bad_header;
      begin_ += 1;  // not a packet start; look for the next sync after this byte
      continue;
    }
    if (available < length) return false;
    if (load_u32(p + length - kCrcBytes) != crc32_of(p, length - kCrcBytes)) {
      ++counters_.bad_crc;
      begin_ += 1;
      continue;
    }

    Frame& frame = out.frame;
    frame.valid.reset();
    frame.marker_count = static_cast<std::uint16_t>(markers);
    frame.capture_time_ns = 0;
    const std::uint8_t* q = p + kHeaderBytes;
    for (std::size_t i = 0; i < markers; ++i) {
      const Vec3f position(std::bit_cast<float>(load_u32(q)), std::bit_cast<float>(load_u32(q + 4)),
                           std::bit_cast<float>(load_u32(q + 8)));
      frame.set_marker(i, position);
      q += kBytesPerMarker;
    }
    for (std::size_t i = markers; i < kMaxMarkers; ++i) frame.position_mm[i] = Vec3f::Zero();
    out.device_time_us = load_u32(p + 12);
    track_sequence(load_u32(p + 8), out);
    ++counters_.packets;
    begin_ += length;
    if (begin_ == end_) begin_ = end_ = 0;
    return true;
  }
}

}  // namespace kata::reactor
