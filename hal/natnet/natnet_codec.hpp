#pragma once
// OptiTrack NatNet (Motive's streaming protocol), as the vendor's PacketClient sample
// documents it: the messages a client reads (server info, model definitions, frames of
// data for bitstream 3.0 to 4.1) and the ones it sends (connect, model-definition
// request, keep-alive, echo). Layouts and version differences in docs/sources.md.
//
// Every datagram opens with u16 message id, u16 payload bytes (little-endian); one
// message per datagram. Decoding checks every count and every byte against the
// datagram's end and never allocates, throws or locks: it runs on the acquisition
// thread. What it decodes lives in fixed-capacity structures sized at construction; a
// packet that does not fit is refused (kTooMany), never cut short silently.
//
// Units and axes are NatNet's (metres, right-handed, Y up, the server's choice of up
// axis aside); the source converts to kata's millimetres, Z up.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace kata::natnet {

inline constexpr std::uint16_t kDefaultCommandPort = 1510;
inline constexpr std::size_t kHeaderBytes = 4;
// The largest datagram the vendor's client accepts (MAX_PACKETSIZE).
inline constexpr std::size_t kMaxPacketBytes = 100000;

enum class MessageId : std::uint16_t {
  kConnect = 0,
  kServerInfo = 1,
  kRequest = 2,
  kResponse = 3,
  kRequestModelDef = 4,
  kModelDef = 5,
  kRequestFrameOfData = 6,
  kFrameOfData = 7,
  kMessageString = 8,
  kDisconnect = 9,
  kKeepAlive = 10,
  kEchoRequest = 12,
  kEchoResponse = 13,
  kDiscovery = 14,
  kUnrecognizedRequest = 100,
};

// What is wrong with a datagram; checked in this order.
enum class DecodeError : std::uint8_t {
  kNone = 0,
  kShort,               // fewer than 4 bytes
  kLengthMismatch,      // the header's payload size is not the datagram's length - 4
  kUnexpectedMessage,   // another message than the one asked to decode
  kUnsupportedVersion,  // a bitstream version other than 3.x or 4.x
  kTruncated,           // a count, string or field runs past the end of the payload
  kBadCount,            // a negative count
  kTooMany,             // more than the structure's capacity holds
  kUnknownDescription,  // a model description type this version does not define
  kSectionSize,         // a 4.1 byte count disagrees with what its section or description holds
  kTrailingBytes,       // bytes left after the frame's end-of-data tag or the last description
};
inline constexpr std::size_t kDecodeErrorKinds = 11;
const char* describe(DecodeError error) noexcept;

struct Version {
  std::uint8_t major = 0, minor = 0, build = 0, revision = 0;
  friend bool operator==(const Version&, const Version&) = default;
};
// 3.0 to 4.2: the bitstreams whose layouts this decoder knows (4.2 frames as 4.1's).
bool is_supported(Version version) noexcept;

struct PacketHeader {
  MessageId id{};
  std::uint16_t payload_bytes = 0;
};
// Checks the 4-byte header against the datagram's length.
DecodeError decode_header(std::span<const std::uint8_t> datagram, PacketHeader& out) noexcept;

// NAT_SERVERINFO: the application and NatNet versions, and (servers of 3.0 and later)
// the clock and the data channel.
struct ServerInfo {
  std::array<char, 257> application_name{};  // NUL-terminated
  Version application_version;
  Version natnet_version;
  bool has_data_channel = false;  // the 3.0 tail below was present
  std::uint64_t clock_frequency_hz = 0;
  std::uint16_t data_port = 0;
  bool multicast = false;
  std::array<std::uint8_t, 4> multicast_group{};  // a.b.c.d
};
DecodeError decode_server_info(std::span<const std::uint8_t> datagram, ServerInfo& out) noexcept;

struct Position {
  float x = 0.0f, y = 0.0f, z = 0.0f;
};

// NAT_MODELDEF, the descriptions that name what frames carry. Strings are views into
// one text arena, valid until the next decode into the same object.
struct TextRef {
  std::uint32_t offset = 0, size = 0;
};
// Strings of fixed total capacity: one arena of characters, and a list of the names
// kept (a name is a TextRef into the arena). Adding past the capacity fails; nothing
// allocates after construction.
class TextArena {
 public:
  TextArena(std::size_t bytes, std::size_t names);
  // The text kept, or nullopt when the arena is full.
  std::optional<TextRef> keep(std::string_view s) noexcept;
  // keep(s), listed as the next name; false when either is full.
  bool add_name(std::string_view s) noexcept;
  std::string_view text(TextRef ref) const noexcept { return {chars_.data() + ref.offset, ref.size}; }
  std::string_view name(std::uint32_t index) const noexcept { return text(names_[index]); }
  std::size_t names() const noexcept { return names_.size(); }
  std::size_t bytes() const noexcept { return chars_.size(); }
  void clear() noexcept;

 private:
  std::vector<char> chars_;
  std::vector<TextRef> names_;
};

struct MarkerSetDescription {
  TextRef name;
  std::uint32_t first_marker_name = 0, markers = 0;  // into marker_names
};
struct RigidBodyDescription {
  TextRef name;
  std::int32_t id = 0;
  std::int32_t parent_id = -1;
  std::int32_t skeleton_id = -1;  // a skeleton's bone: the skeleton's id
  Position offset;
  std::uint32_t first_marker = 0, markers = 0;  // into marker_position()
  bool named_markers = false;                   // 4.0 and later name the markers:
  std::uint32_t first_marker_name = 0;          // into marker_name(), when named
};
struct SkeletonDescription {
  TextRef name;
  std::int32_t id = 0;
  std::uint32_t first_bone = 0, bones = 0;  // into rigid_bodies
};
struct ModelCapacity {
  std::size_t descriptions = 1024;
  std::size_t names = 8192;      // marker names and rigid body marker names, together
  std::size_t positions = 8192;  // rigid bodies' marker positions
  std::size_t text_bytes = 256 * 1024;
};
class ModelDefinitions {
 public:
  explicit ModelDefinitions(ModelCapacity capacity = {});

  std::span<const MarkerSetDescription> marker_sets() const noexcept { return marker_sets_; }
  std::span<const RigidBodyDescription> rigid_bodies() const noexcept { return rigid_bodies_; }
  std::span<const SkeletonDescription> skeletons() const noexcept { return skeletons_; }
  std::size_t other_descriptions() const noexcept { return other_descriptions_; }  // force plates, devices, ...
  std::size_t marker_names() const noexcept { return text_.names(); }
  std::size_t marker_positions() const noexcept { return positions_.size(); }
  std::size_t text_bytes() const noexcept { return text_.bytes(); }
  std::string_view text(TextRef ref) const noexcept { return text_.text(ref); }
  void clear() noexcept;  // keeps the capacity
  std::string_view marker_name(std::uint32_t index) const noexcept { return text_.name(index); }
  const Position& marker_position(std::uint32_t index) const noexcept { return positions_[index]; }

 private:
  friend class ModelDecoder;
  std::size_t description_capacity_;
  TextArena text_;  // description names, and marker names (the listed ones)
  std::vector<Position> positions_;
  std::vector<MarkerSetDescription> marker_sets_;
  std::vector<RigidBodyDescription> rigid_bodies_;
  std::vector<SkeletonDescription> skeletons_;
  std::size_t other_descriptions_ = 0;
};
// `out` is cleared first, and holds a partial decode after an error.
DecodeError decode_model_definitions(std::span<const std::uint8_t> datagram, Version version,
                                     ModelDefinitions& out) noexcept;

// NAT_FRAMEOFDATA.
inline constexpr std::uint16_t kMarkerOccluded = 0x01;
inline constexpr std::uint16_t kMarkerHasModel = 0x08;
inline constexpr std::uint16_t kMarkerUnlabelled = 0x10;
inline constexpr std::uint16_t kRigidBodyTracked = 0x01;
inline constexpr std::uint16_t kFrameRecording = 0x01;
inline constexpr std::uint16_t kFrameModelsChanged = 0x02;

struct LabelledMarker {
  std::int32_t id = 0;  // model id << 16 | member id (for markers of a model)
  Position position;
  float size = 0.0f;
  std::uint16_t params = 0;
  float residual = 0.0f;
  std::uint16_t model_id() const noexcept { return static_cast<std::uint16_t>(static_cast<std::uint32_t>(id) >> 16); }
  std::uint16_t member_id() const noexcept { return static_cast<std::uint16_t>(id & 0xFFFF); }
  bool occluded() const noexcept { return (params & kMarkerOccluded) != 0; }
};
struct RigidBodyPose {
  std::int32_t id = 0;
  std::int32_t skeleton_id = -1;  // a skeleton's bone: the skeleton's id
  Position position;
  float qx = 0.0f, qy = 0.0f, qz = 0.0f, qw = 1.0f;
  float mean_error = 0.0f;
  std::uint16_t params = 0;
};
struct MarkerSetData {
  std::string_view name;  // into the decoded datagram
  std::uint32_t first_position = 0, positions = 0;
};
struct FrameCapacity {
  std::size_t labelled_markers = 1024;
  std::size_t positions = 4096;  // marker sets' and "other" markers' positions together
  std::size_t marker_sets = 256;
  std::size_t rigid_bodies = 512;  // skeletons' bones included
};
struct FrameOfData {
  explicit FrameOfData(FrameCapacity capacity = {});
  std::int32_t frame_number = 0;
  std::vector<MarkerSetData> marker_sets;
  std::vector<Position> positions;  // marker sets', then from other_first the "other" markers
  std::uint32_t other_first = 0, other_markers = 0;
  std::vector<RigidBodyPose> rigid_bodies;
  std::uint32_t skeletons = 0, assets = 0, force_plates = 0, devices = 0;
  std::vector<LabelledMarker> labelled_markers;
  std::uint32_t timecode = 0, timecode_subframe = 0;
  double timestamp_s = 0.0;
  std::uint64_t mid_exposure_ticks = 0, data_received_ticks = 0, transmit_ticks = 0;
  std::uint32_t precision_seconds = 0, precision_fraction = 0;  // 4.1 and later
  std::uint16_t params = 0;
};
// `out` holds a partial decode after an error; capacities are those it was built with.
DecodeError decode_frame_of_data(std::span<const std::uint8_t> datagram, Version version, FrameOfData& out) noexcept;

// NAT_ECHORESPONSE: the request's stamp echoed, and the server's clock at receipt.
struct EchoResponse {
  std::uint64_t request_stamp = 0;
  std::uint64_t server_ticks = 0;
};
DecodeError decode_echo_response(std::span<const std::uint8_t> datagram, EchoResponse& out) noexcept;

// What a server sends (kata send --format natnet), each written into `out` (returns
// the bytes written, 0 when `out` is too small or a count does not fit the format).
// The server info of a 3.0 server (the 279-byte payload).
std::size_t encode_server_info(std::span<std::uint8_t> out, const ServerInfo& info) noexcept;
// Model definitions naming assets' markers as NatNetSource reads them: per asset a
// rigid body (id, name, its markers' count; from 4.0 with the markers' names) and, for
// 3.x, the marker set of the same name listing them.
struct AssetDescription {
  std::string_view name;
  std::int32_t id = 0;
  std::span<const std::string_view> markers;
};
std::size_t encode_model_definitions(std::span<std::uint8_t> out, Version version,
                                     std::span<const AssetDescription> assets) noexcept;
// A frame of data in the layout of `version`: marker sets, "other" markers, rigid
// bodies (a skeleton's bones, consecutive with one skeleton_id, as a skeleton),
// labelled markers and the suffix; no assets, force plates or devices. The inverse of
// decode_frame_of_data.
std::size_t encode_frame_of_data(std::span<std::uint8_t> out, Version version, const FrameOfData& frame) noexcept;
std::size_t encode_echo_response(std::span<std::uint8_t> out, const EchoResponse& echo) noexcept;

// The messages a client sends (and a test server answers), each written into `out`
// (returns the bytes written, 0 when `out` is too small).
std::size_t encode_connect(std::span<std::uint8_t> out, std::string_view client_name, Version natnet) noexcept;
std::size_t encode_empty(std::span<std::uint8_t> out, MessageId id) noexcept;  // model-def request, keep-alive
std::size_t encode_echo_request(std::span<std::uint8_t> out, std::uint64_t stamp) noexcept;

}  // namespace kata::natnet
