#include "hal/natnet/natnet_codec.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

namespace kata::natnet {
namespace {

constexpr std::array<const char*, kDecodeErrorKinds> kErrorTexts = {
    "valid packet",
    "short packet (fewer than 4 bytes)",
    "payload size in the header is not the datagram's",
    "another message than expected",
    "unsupported NatNet version (this client reads 3.0 to 4.2)",
    "truncated (a count, string or field runs past the end)",
    "negative count",
    "more than the decoder's capacity",
    "unknown model description type",
    "a 4.1 section's byte count disagrees with its contents",
    "bytes after the end of the message",
};

constexpr std::size_t kSenderNameBytes = 256;
constexpr std::size_t kSenderBytes = kSenderNameBytes + 8;   // name, application and NatNet versions
constexpr std::size_t kServerInfoBytes = kSenderBytes + 15;  // + clock, data port, multicast, group

// Bitstream conditions, as the vendor's sample tests them.
bool has_section_sizes(Version v) noexcept { return v.major > 4 || (v.major == 4 && v.minor >= 1); }
bool has_named_rigid_body_markers(Version v) noexcept { return v.major >= 4; }
bool has_rigid_body_orientation_offset(Version v) noexcept { return v.major > 4 || (v.major == 4 && v.minor >= 2); }
bool has_cameras(Version v) noexcept { return v.major >= 4; }

// A bounds-checked, non-throwing reader over one payload: the first error sticks, and
// every read after it returns zero, so a decoder checks once per element.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> bytes) noexcept : bytes_(bytes) {}

  DecodeError error() const noexcept { return error_; }
  bool ok() const noexcept { return error_ == DecodeError::kNone; }
  std::size_t offset() const noexcept { return at_; }
  std::size_t remaining() const noexcept { return bytes_.size() - at_; }
  void fail(DecodeError error) noexcept {
    if (error_ == DecodeError::kNone) error_ = error;
  }

  template <class T>
  T read() noexcept {
    T value{};
    if (!ok() || remaining() < sizeof(T)) {
      fail(DecodeError::kTruncated);
      return value;
    }
    // The wire is little-endian; so is every host kata supports (static_assert below).
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  std::int32_t i32() noexcept { return read<std::int32_t>(); }
  std::uint16_t u16() noexcept { return read<std::uint16_t>(); }
  float f32() noexcept { return read<float>(); }
  Position position() noexcept {
    Position p;
    p.x = f32();
    p.y = f32();
    p.z = f32();
    return p;
  }
  template <class T>
  void field(T& value) noexcept {
    value = read<T>();
  }
  void field(Position& p) noexcept { p = position(); }
  // A count: an i32 that must not be negative.
  std::uint32_t count() noexcept {
    const std::int32_t n = i32();
    if (n < 0) fail(DecodeError::kBadCount);
    return ok() ? static_cast<std::uint32_t>(n) : 0;
  }
  // A count that is followed by `elements` of at least `min_bytes` each: refused at
  // once when the payload cannot hold them (so that a huge count costs nothing).
  std::uint32_t count_of(std::size_t min_bytes) noexcept {
    const std::uint32_t n = count();
    if (ok() && min_bytes > 0 && n > remaining() / min_bytes) fail(DecodeError::kTruncated);
    return ok() ? n : 0;
  }
  // A NUL-terminated string (the NUL is consumed, not returned).
  std::string_view cstring() noexcept {
    if (!ok()) return {};
    const auto* begin = bytes_.data() + at_;
    const auto* nul = static_cast<const std::uint8_t*>(std::memchr(begin, 0, remaining()));
    if (nul == nullptr) {
      fail(DecodeError::kTruncated);
      return {};
    }
    at_ += static_cast<std::size_t>(nul - begin) + 1;
    return {reinterpret_cast<const char*>(begin), static_cast<std::size_t>(nul - begin)};
  }
  void skip(std::size_t n) noexcept {
    if (!ok() || remaining() < n) {
      fail(DecodeError::kTruncated);
      return;
    }
    at_ += n;
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t at_ = 0;
  DecodeError error_ = DecodeError::kNone;
};
static_assert(std::endian::native == std::endian::little, "NatNet decoding assumes a little-endian host");

// A 4.1 section's byte count, read after its element count, and its check once the
// section is read: the bytes read must be the bytes announced.
class SectionSize {
 public:
  SectionSize(Reader& in, Version version) noexcept : in_(in), present_(has_section_sizes(version)) {
    if (present_) {
      const std::int32_t size = in.i32();
      if (size < 0) in.fail(DecodeError::kBadCount);
      announced_ = static_cast<std::size_t>(std::max(size, 0));
    }
    begin_ = in.offset();
  }
  void check() noexcept {
    if (present_ && in_.ok() && in_.offset() - begin_ != announced_) in_.fail(DecodeError::kSectionSize);
  }

 private:
  Reader& in_;
  bool present_;
  std::size_t announced_ = 0;
  std::size_t begin_ = 0;
};

template <class T>
bool push_within(std::vector<T>& into, const T& value, Reader& in) noexcept {
  if (into.size() == into.capacity()) {
    in.fail(DecodeError::kTooMany);
    return false;
  }
  into.push_back(value);  // within the reserved capacity: no allocation
  return true;
}

// The payload of a datagram that must carry message `id`.
DecodeError payload_of(std::span<const std::uint8_t> datagram, MessageId id, std::span<const std::uint8_t>& out) {
  PacketHeader header;
  const DecodeError error = decode_header(datagram, header);
  if (error != DecodeError::kNone) return error;
  if (header.id != id) return DecodeError::kUnexpectedMessage;
  out = datagram.subspan(kHeaderBytes);
  return DecodeError::kNone;
}

Version read_version(const std::uint8_t* at) noexcept { return Version{at[0], at[1], at[2], at[3]}; }

void put_header(std::uint8_t* at, MessageId id, std::size_t payload_bytes) noexcept {
  const auto id_value = static_cast<std::uint16_t>(id);
  const auto size = static_cast<std::uint16_t>(payload_bytes);
  std::memcpy(at, &id_value, 2);
  std::memcpy(at + 2, &size, 2);
}

// The fixed fields of a frame's rigid body (38 bytes in 3.0 and later) and labelled
// marker (26 bytes), in wire order: the one list the decoder reads (Reader::field) and
// the encoder writes (Writer::field).
template <class Io, class... Fields>
void fields(Io& io, Fields&... each) noexcept {
  (io.field(each), ...);
}
template <class Io, class Body>
void rigid_body_fields(Io& io, Body& b) noexcept {
  fields(io, b.id, b.position, b.qx, b.qy, b.qz, b.qw, b.mean_error, b.params);
}
template <class Io, class Marker>
void labelled_marker_fields(Io& io, Marker& m) noexcept {
  fields(io, m.id, m.position, m.size, m.params, m.residual);
}
// A frame's suffix before its end-of-data tag; the precision timestamps from 4.1.
template <class Io, class Data>
void suffix_fields(Io& io, Data& f, bool precision) noexcept {
  fields(io, f.timecode, f.timecode_subframe, f.timestamp_s, f.mid_exposure_ticks, f.data_received_ticks,
         f.transmit_ticks);
  if (precision) fields(io, f.precision_seconds, f.precision_fraction);
  io.field(f.params);
}
constexpr std::size_t kRigidBodyBytes = 38;
constexpr std::size_t kLabelledMarkerBytes = 26;
constexpr std::size_t kPositionBytes = 12;

RigidBodyPose read_rigid_body(Reader& in, std::int32_t skeleton_id) noexcept {
  RigidBodyPose body;
  rigid_body_fields(in, body);
  body.skeleton_id = skeleton_id;
  return body;
}

// Force plates and devices: per element an id and channels of float samples.
std::uint32_t skip_analog_section(Reader& in, Version version) noexcept {
  const std::uint32_t n = in.count_of(8);
  SectionSize size(in, version);
  for (std::uint32_t i = 0; i < n && in.ok(); ++i) {
    in.i32();  // id
    const std::uint32_t channels = in.count_of(4);
    for (std::uint32_t c = 0; c < channels && in.ok(); ++c) in.skip(std::size_t{in.count_of(4)} * 4);
  }
  size.check();
  return n;
}

// The encoders' bounded writer: every write checks the room left; the first that does
// not fit fails the whole message (size() is then 0).
class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) noexcept : out_(out) {}
  template <class T>
  void put(T value) noexcept {
    bytes(&value, sizeof value);
  }
  void bytes(const void* data, std::size_t n) noexcept {
    if (failed_ || out_.size() - at_ < n) {
      failed_ = true;
      return;
    }
    std::memcpy(out_.data() + at_, data, n);
    at_ += n;
  }
  template <class T>
  void field(const T& value) noexcept {
    put(value);
  }
  void field(const Position& p) noexcept { position(p); }
  void cstring(std::string_view s) noexcept {
    bytes(s.data(), s.size());
    put<std::uint8_t>(0);
  }
  void position(const Position& p) noexcept {
    put(p.x);
    put(p.y);
    put(p.z);
  }
  void count(std::size_t n) noexcept {
    if (n > 0x7FFFFFFF) failed_ = true;
    put(static_cast<std::int32_t>(n));
  }
  // A 4.1 section's byte count: a place now, the size once the section is written.
  std::size_t begin_size(bool present) noexcept {
    const std::size_t at = at_;
    if (present) put<std::int32_t>(0);
    return at;
  }
  void end_size(bool present, std::size_t at) noexcept {
    if (!present || failed_) return;
    const auto size = static_cast<std::int32_t>(at_ - at - 4);
    std::memcpy(out_.data() + at, &size, 4);
  }
  // The header, once the payload is written; the message's size or 0.
  std::size_t finish(MessageId id) noexcept {
    if (failed_ || at_ - kHeaderBytes > 0xFFFF) return 0;
    put_header(out_.data(), id, at_ - kHeaderBytes);
    return at_;
  }
  void skip_header() noexcept {
    if (out_.size() < kHeaderBytes) {
      failed_ = true;
      return;
    }
    at_ = kHeaderBytes;
  }

 private:
  std::span<std::uint8_t> out_;
  std::size_t at_ = 0;
  bool failed_ = false;
};

// The sender block of a connect and of the server info: a NUL-padded 256-byte name
// (cut to 255 bytes), the application's version, the NatNet version.
void write_sender(Writer& w, std::string_view name, Version application, Version natnet) noexcept {
  std::array<char, kSenderNameBytes> field{};
  std::copy_n(name.begin(), std::min(name.size(), kSenderNameBytes - 1), field.begin());
  w.bytes(field.data(), field.size());
  for (const Version& v : {application, natnet}) {
    for (const std::uint8_t b : {v.major, v.minor, v.build, v.revision}) w.put(b);
  }
}

}  // namespace

const char* describe(DecodeError error) noexcept {
  const auto index = static_cast<std::size_t>(error);
  return index < kDecodeErrorKinds ? kErrorTexts[index] : "unknown error";
}

bool is_supported(Version version) noexcept { return version.major == 3 || (version.major == 4 && version.minor <= 2); }

DecodeError decode_header(std::span<const std::uint8_t> datagram, PacketHeader& out) noexcept {
  if (datagram.size() < kHeaderBytes) return DecodeError::kShort;
  std::uint16_t id = 0, size = 0;
  std::memcpy(&id, datagram.data(), 2);
  std::memcpy(&size, datagram.data() + 2, 2);
  if (std::size_t{size} != datagram.size() - kHeaderBytes) return DecodeError::kLengthMismatch;
  out.id = static_cast<MessageId>(id);
  out.payload_bytes = size;
  return DecodeError::kNone;
}

DecodeError decode_server_info(std::span<const std::uint8_t> datagram, ServerInfo& out) noexcept {
  std::span<const std::uint8_t> payload;
  if (const DecodeError e = payload_of(datagram, MessageId::kServerInfo, payload); e != DecodeError::kNone) return e;
  // Before 3.0 the server sends the sender block alone; 3.0 adds the data channel.
  // Longer payloads (later servers) carry more that this client does not need.
  if (payload.size() < kSenderBytes || (payload.size() > kSenderBytes && payload.size() < kServerInfoBytes)) {
    return DecodeError::kTruncated;
  }
  ServerInfo info;
  const auto* name = reinterpret_cast<const char*>(payload.data());
  const std::size_t name_size = strnlen(name, kSenderNameBytes);  // the field need not hold a NUL
  std::copy_n(name, name_size, info.application_name.begin());
  info.application_version = read_version(payload.data() + kSenderNameBytes);
  info.natnet_version = read_version(payload.data() + kSenderNameBytes + 4);
  if (payload.size() >= kServerInfoBytes) {
    Reader in(payload.subspan(kSenderBytes));
    info.has_data_channel = true;
    info.clock_frequency_hz = in.read<std::uint64_t>();
    info.data_port = in.u16();
    info.multicast = in.read<std::uint8_t>() != 0;
    for (auto& b : info.multicast_group) b = in.read<std::uint8_t>();
  }
  out = info;
  return DecodeError::kNone;
}

TextArena::TextArena(std::size_t bytes, std::size_t names) {
  chars_.reserve(bytes);
  names_.reserve(names);
}

std::optional<TextRef> TextArena::keep(std::string_view s) noexcept {
  if (chars_.capacity() - chars_.size() < s.size()) return std::nullopt;
  const TextRef ref{static_cast<std::uint32_t>(chars_.size()), static_cast<std::uint32_t>(s.size())};
  chars_.insert(chars_.end(), s.begin(), s.end());  // within the reserved capacity
  return ref;
}

bool TextArena::add_name(std::string_view s) noexcept {
  if (names_.size() == names_.capacity()) return false;
  const std::optional<TextRef> ref = keep(s);
  if (!ref) return false;
  names_.push_back(*ref);
  return true;
}

void TextArena::clear() noexcept {
  chars_.clear();
  names_.clear();
}

ModelDefinitions::ModelDefinitions(ModelCapacity capacity)
    : description_capacity_(capacity.descriptions), text_(capacity.text_bytes, capacity.names) {
  positions_.reserve(capacity.positions);
  marker_sets_.reserve(capacity.descriptions);
  rigid_bodies_.reserve(capacity.descriptions);
  skeletons_.reserve(capacity.descriptions);
}

void ModelDefinitions::clear() noexcept {
  text_.clear();
  positions_.clear();
  marker_sets_.clear();
  rigid_bodies_.clear();
  skeletons_.clear();
  other_descriptions_ = 0;
}

// The decoder of one NAT_MODELDEF into a ModelDefinitions (a friend, so that the
// definitions' storage stays read-only to everybody else).
class ModelDecoder {
 public:
  ModelDecoder(Reader& in, Version version, ModelDefinitions& out) noexcept : in_(in), v_(version), out_(out) {}

  void run() noexcept {
    const std::uint32_t n = in_.count_of(4);
    if (in_.ok() && n > out_.description_capacity_) in_.fail(DecodeError::kTooMany);
    for (std::uint32_t i = 0; i < n && in_.ok(); ++i) description();
    if (in_.ok() && in_.remaining() != 0) in_.fail(DecodeError::kTrailingBytes);
  }

 private:
  enum Type : std::int32_t { kMarkerSet = 0, kRigidBody = 1, kSkeleton = 2, kForcePlate = 3, kDevice = 4, kCamera = 5 };

  void description() noexcept {
    const std::int32_t type = in_.i32();
    const bool sized = has_section_sizes(v_);
    std::size_t announced = 0;
    if (sized) {
      const std::int32_t size = in_.i32();
      if (size < 0) in_.fail(DecodeError::kBadCount);
      announced = static_cast<std::size_t>(std::max(size, 0));
    }
    const std::size_t begin = in_.offset();
    switch (type) {
      case kMarkerSet: marker_set(); break;
      case kRigidBody: rigid_body(-1); break;
      case kSkeleton: skeleton(); break;
      case kForcePlate: force_plate(); break;
      case kDevice: device(); break;
      case kCamera:
        if (!has_cameras(v_)) {
          in_.fail(DecodeError::kUnknownDescription);
          return;
        }
        in_.cstring();
        in_.skip(7 * 4);  // position, orientation
        ++out_.other_descriptions_;
        break;
      default:
        // A later type (4.1's assets and after): skippable only where its size is given.
        if (!sized) {
          in_.fail(DecodeError::kUnknownDescription);
          return;
        }
        in_.skip(announced);
        ++out_.other_descriptions_;
        return;
    }
    if (sized && in_.ok() && in_.offset() - begin != announced) in_.fail(DecodeError::kSectionSize);
  }

  TextRef text(std::string_view s) noexcept {
    const std::optional<TextRef> ref = out_.text_.keep(s);
    if (!ref) in_.fail(DecodeError::kTooMany);
    return ref.value_or(TextRef{});
  }
  void name(std::string_view s) noexcept {
    if (in_.ok() && !out_.text_.add_name(s)) in_.fail(DecodeError::kTooMany);
  }

  void marker_set() noexcept {
    MarkerSetDescription set;
    set.name = text(in_.cstring());
    set.markers = in_.count_of(1);
    set.first_marker_name = static_cast<std::uint32_t>(out_.text_.names());
    for (std::uint32_t k = 0; k < set.markers && in_.ok(); ++k) name(in_.cstring());
    if (in_.ok()) push_within(out_.marker_sets_, set, in_);
  }

  void rigid_body(std::int32_t skeleton_id) noexcept {
    RigidBodyDescription body;
    body.name = text(in_.cstring());
    body.id = in_.i32();
    body.parent_id = in_.i32();
    body.skeleton_id = skeleton_id;
    body.offset = in_.position();
    if (has_rigid_body_orientation_offset(v_)) in_.skip(4 * 4);
    body.markers = in_.count_of(kPositionBytes + 4);
    body.first_marker = static_cast<std::uint32_t>(out_.positions_.size());
    for (std::uint32_t k = 0; k < body.markers && in_.ok(); ++k) {
      const Position p = in_.position();
      if (in_.ok()) push_within(out_.positions_, p, in_);
    }
    in_.skip(std::size_t{body.markers} * 4);  // required active labels
    body.named_markers = has_named_rigid_body_markers(v_);
    if (body.named_markers) {
      body.first_marker_name = static_cast<std::uint32_t>(out_.text_.names());
      for (std::uint32_t k = 0; k < body.markers && in_.ok(); ++k) name(in_.cstring());
    }
    if (in_.ok()) push_within(out_.rigid_bodies_, body, in_);
  }

  void skeleton() noexcept {
    SkeletonDescription skeleton;
    skeleton.name = text(in_.cstring());
    skeleton.id = in_.i32();
    skeleton.bones = in_.count_of(1);
    skeleton.first_bone = static_cast<std::uint32_t>(out_.rigid_bodies_.size());
    for (std::uint32_t b = 0; b < skeleton.bones && in_.ok(); ++b) rigid_body(skeleton.id);
    if (in_.ok()) push_within(out_.skeletons_, skeleton, in_);
  }

  void channel_names() noexcept {
    const std::uint32_t channels = in_.count_of(1);
    for (std::uint32_t c = 0; c < channels && in_.ok(); ++c) in_.cstring();
  }
  void force_plate() noexcept {
    in_.i32();                         // id
    in_.cstring();                     // serial number
    in_.skip((2 + 3 + 144 + 12) * 4);  // width, length, origin, calibration matrix, corners
    in_.skip(2 * 4);                   // plate type, channel data type
    channel_names();
    ++out_.other_descriptions_;
  }
  void device() noexcept {
    in_.i32();      // id
    in_.cstring();  // name
    in_.cstring();  // serial number
    in_.skip(2 * 4);
    channel_names();
    ++out_.other_descriptions_;
  }

  Reader& in_;
  Version v_;
  ModelDefinitions& out_;
};

DecodeError decode_model_definitions(std::span<const std::uint8_t> datagram, Version version,
                                     ModelDefinitions& out) noexcept {
  out.clear();
  std::span<const std::uint8_t> payload;
  if (const DecodeError e = payload_of(datagram, MessageId::kModelDef, payload); e != DecodeError::kNone) return e;
  if (!is_supported(version)) return DecodeError::kUnsupportedVersion;
  Reader in(payload);
  ModelDecoder(in, version, out).run();
  return in.error();
}

FrameOfData::FrameOfData(FrameCapacity capacity) {
  marker_sets.reserve(capacity.marker_sets);
  positions.reserve(capacity.positions);
  rigid_bodies.reserve(capacity.rigid_bodies);
  labelled_markers.reserve(capacity.labelled_markers);
}

DecodeError decode_frame_of_data(std::span<const std::uint8_t> datagram, Version version, FrameOfData& out) noexcept {
  out.marker_sets.clear();
  out.positions.clear();
  out.rigid_bodies.clear();
  out.labelled_markers.clear();
  std::span<const std::uint8_t> payload;
  if (const DecodeError e = payload_of(datagram, MessageId::kFrameOfData, payload); e != DecodeError::kNone) return e;
  if (!is_supported(version)) return DecodeError::kUnsupportedVersion;
  Reader in(payload);
  out.frame_number = in.i32();

  {  // Marker sets: a name and its markers' positions each.
    const std::uint32_t n = in.count_of(5);
    SectionSize size(in, version);
    for (std::uint32_t i = 0; i < n && in.ok(); ++i) {
      MarkerSetData set;
      set.name = in.cstring();
      set.positions = in.count_of(kPositionBytes);
      set.first_position = static_cast<std::uint32_t>(out.positions.size());
      for (std::uint32_t k = 0; k < set.positions && in.ok(); ++k) {
        const Position p = in.position();
        if (in.ok()) push_within(out.positions, p, in);
      }
      if (in.ok()) push_within(out.marker_sets, set, in);
    }
    size.check();
  }
  {  // "Other" (legacy unlabelled) markers.
    out.other_markers = in.count_of(kPositionBytes);
    SectionSize size(in, version);
    out.other_first = static_cast<std::uint32_t>(out.positions.size());
    for (std::uint32_t k = 0; k < out.other_markers && in.ok(); ++k) {
      const Position p = in.position();
      if (in.ok()) push_within(out.positions, p, in);
    }
    size.check();
  }
  {  // Rigid bodies.
    const std::uint32_t n = in.count_of(kRigidBodyBytes);
    SectionSize size(in, version);
    for (std::uint32_t i = 0; i < n && in.ok(); ++i) {
      const RigidBodyPose body = read_rigid_body(in, -1);
      if (in.ok()) push_within(out.rigid_bodies, body, in);
    }
    size.check();
  }
  {  // Skeletons: their bones as rigid bodies.
    out.skeletons = in.count_of(8);
    SectionSize size(in, version);
    for (std::uint32_t s = 0; s < out.skeletons && in.ok(); ++s) {
      const std::int32_t id = in.i32();
      const std::uint32_t bones = in.count_of(kRigidBodyBytes);
      for (std::uint32_t b = 0; b < bones && in.ok(); ++b) {
        const RigidBodyPose bone = read_rigid_body(in, id);
        if (in.ok()) push_within(out.rigid_bodies, bone, in);
      }
    }
    size.check();
  }
  out.assets = 0;
  if (has_section_sizes(version)) {  // 4.1: assets (trained marker sets), skipped by their size
    out.assets = in.count_of(4);
    const std::int32_t bytes = in.i32();
    if (bytes < 0) in.fail(DecodeError::kBadCount);
    in.skip(static_cast<std::size_t>(std::max(bytes, 0)));
  }
  {  // Labelled markers.
    const std::uint32_t n = in.count_of(kLabelledMarkerBytes);
    SectionSize size(in, version);
    for (std::uint32_t i = 0; i < n && in.ok(); ++i) {
      LabelledMarker marker;
      labelled_marker_fields(in, marker);
      if (in.ok()) push_within(out.labelled_markers, marker, in);
    }
    size.check();
  }
  out.force_plates = skip_analog_section(in, version);
  out.devices = skip_analog_section(in, version);
  out.precision_seconds = out.precision_fraction = 0;
  suffix_fields(in, out, has_section_sizes(version));
  in.i32();  // end-of-data tag
  if (in.ok() && in.remaining() != 0) in.fail(DecodeError::kTrailingBytes);
  return in.error();
}

DecodeError decode_echo_response(std::span<const std::uint8_t> datagram, EchoResponse& out) noexcept {
  std::span<const std::uint8_t> payload;
  if (const DecodeError e = payload_of(datagram, MessageId::kEchoResponse, payload); e != DecodeError::kNone) return e;
  Reader in(payload);
  EchoResponse response;
  response.request_stamp = in.read<std::uint64_t>();
  response.server_ticks = in.read<std::uint64_t>();
  if (in.ok() && in.remaining() != 0) in.fail(DecodeError::kTrailingBytes);
  if (in.ok()) out = response;
  return in.error();
}

std::size_t encode_server_info(std::span<std::uint8_t> out, const ServerInfo& info) noexcept {
  Writer w(out);
  w.skip_header();
  write_sender(w, std::string_view(info.application_name.data()), info.application_version, info.natnet_version);
  w.put(info.clock_frequency_hz);
  w.put(info.data_port);
  w.put<std::uint8_t>(info.multicast ? 1 : 0);
  w.bytes(info.multicast_group.data(), info.multicast_group.size());
  return w.finish(MessageId::kServerInfo);
}

std::size_t encode_model_definitions(std::span<std::uint8_t> out, Version version,
                                     std::span<const AssetDescription> assets) noexcept {
  const bool sized = has_section_sizes(version);
  const bool named = has_named_rigid_body_markers(version);
  Writer w(out);
  w.skip_header();
  w.count(named ? assets.size() : 2 * assets.size());
  for (const AssetDescription& asset : assets) {
    w.put<std::int32_t>(1);  // rigid body
    const std::size_t size_at = w.begin_size(sized);
    w.cstring(asset.name);
    w.put(asset.id);
    w.put<std::int32_t>(-1);  // no parent
    w.position(Position{});
    if (has_rigid_body_orientation_offset(version)) {
      for (const float q : {0.0f, 0.0f, 0.0f, 1.0f}) w.put(q);
    }
    w.count(asset.markers.size());
    for (std::size_t k = 0; k < asset.markers.size(); ++k) w.position(Position{});
    for (std::size_t k = 0; k < asset.markers.size(); ++k) w.put<std::int32_t>(0);  // no active labels
    if (named) {
      for (const std::string_view marker : asset.markers) w.cstring(marker);
    }
    w.end_size(sized, size_at);
    if (!named) {
      w.put<std::int32_t>(0);  // marker set
      w.cstring(asset.name);
      w.count(asset.markers.size());
      for (const std::string_view marker : asset.markers) w.cstring(marker);
    }
  }
  return w.finish(MessageId::kModelDef);
}

std::size_t encode_frame_of_data(std::span<std::uint8_t> out, Version version, const FrameOfData& frame) noexcept {
  if (!is_supported(version)) return 0;
  const bool sized = has_section_sizes(version);
  Writer w(out);
  w.skip_header();
  w.put(frame.frame_number);
  w.count(frame.marker_sets.size());
  std::size_t size_at = w.begin_size(sized);
  for (const MarkerSetData& set : frame.marker_sets) {
    w.cstring(set.name);
    w.count(set.positions);
    for (std::uint32_t k = 0; k < set.positions; ++k) w.position(frame.positions[set.first_position + k]);
  }
  w.end_size(sized, size_at);
  w.count(frame.other_markers);
  size_at = w.begin_size(sized);
  for (std::uint32_t k = 0; k < frame.other_markers; ++k) w.position(frame.positions[frame.other_first + k]);
  w.end_size(sized, size_at);
  std::size_t bodies = 0;
  for (const RigidBodyPose& body : frame.rigid_bodies) bodies += body.skeleton_id < 0;
  w.count(bodies);
  size_at = w.begin_size(sized);
  for (const RigidBodyPose& body : frame.rigid_bodies) {
    if (body.skeleton_id < 0) rigid_body_fields(w, body);
  }
  w.end_size(sized, size_at);
  // Skeletons: runs of bones that share a skeleton id.
  std::size_t skeletons = 0;
  for (std::size_t i = 0; i < frame.rigid_bodies.size(); ++i) {
    const std::int32_t id = frame.rigid_bodies[i].skeleton_id;
    skeletons += id >= 0 && (i == 0 || frame.rigid_bodies[i - 1].skeleton_id != id);
  }
  w.count(skeletons);
  size_at = w.begin_size(sized);
  for (std::size_t i = 0; i < frame.rigid_bodies.size();) {
    const std::int32_t id = frame.rigid_bodies[i].skeleton_id;
    std::size_t end = i + 1;
    while (end < frame.rigid_bodies.size() && frame.rigid_bodies[end].skeleton_id == id) ++end;
    if (id >= 0) {
      w.put(id);
      w.count(end - i);
      for (std::size_t b = i; b < end; ++b) rigid_body_fields(w, frame.rigid_bodies[b]);
    }
    i = end;
  }
  w.end_size(sized, size_at);
  if (sized) {  // no assets
    w.put<std::int32_t>(0);
    w.put<std::int32_t>(0);
  }
  w.count(frame.labelled_markers.size());
  size_at = w.begin_size(sized);
  for (const LabelledMarker& marker : frame.labelled_markers) {
    labelled_marker_fields(w, marker);
  }
  w.end_size(sized, size_at);
  for (int analog = 0; analog < 2; ++analog) {  // no force plates, no devices
    w.put<std::int32_t>(0);
    if (sized) w.put<std::int32_t>(0);
  }
  suffix_fields(w, frame, sized);
  w.put<std::int32_t>(0);  // end of data
  return w.finish(MessageId::kFrameOfData);
}

std::size_t encode_echo_response(std::span<std::uint8_t> out, const EchoResponse& echo) noexcept {
  Writer w(out);
  w.skip_header();
  w.put(echo.request_stamp);
  w.put(echo.server_ticks);
  return w.finish(MessageId::kEchoResponse);
}

std::size_t encode_connect(std::span<std::uint8_t> out, std::string_view client_name, Version natnet) noexcept {
  Writer w(out);
  w.skip_header();
  write_sender(w, client_name, natnet, natnet);  // the client's own version, and the NatNet it speaks
  return w.finish(MessageId::kConnect);
}

std::size_t encode_empty(std::span<std::uint8_t> out, MessageId id) noexcept {
  Writer w(out);
  w.skip_header();
  return w.finish(id);
}

std::size_t encode_echo_request(std::span<std::uint8_t> out, std::uint64_t stamp) noexcept {
  Writer w(out);
  w.skip_header();
  w.put(stamp);
  return w.finish(MessageId::kEchoRequest);
}

}  // namespace kata::natnet
