// The NatNet codec (hal/natnet): the real Motive 2.1 packets decode to the facts their
// README lists; generated 4.1 packets (section byte counts) decode too; damaged packets
// of every kind are refused with the reason, never read past their end; decoding
// allocates nothing after construction.
#include "hal/natnet/natnet_codec.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/allocation_self_check.hpp"
#include "tests/support/mocap_data.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata::natnet {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes read_packet(const std::string& name) {
  const std::string path = test::natnet_file(name);
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

constexpr Version k30{3, 0, 0, 0};
constexpr Version k41{4, 1, 0, 0};

// A packet written field by field, for generated cases.
class Writer {
 public:
  explicit Writer(MessageId id) { put<std::uint16_t>(static_cast<std::uint16_t>(id)).put<std::uint16_t>(0); }
  template <class T>
  Writer& put(T v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof v);
    return *this;
  }
  Writer& str(const std::string& s) {
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
    return *this;
  }
  Writer& xyz(float x, float y, float z) { return put(x).put(y).put(z); }
  // A 4.1 byte count, filled in by end_size() once the section is written.
  Writer& begin_size() {
    sizes_.push_back(bytes_.size());
    return put<std::int32_t>(0);
  }
  Writer& end_size() {
    const std::size_t at = sizes_.back();
    sizes_.pop_back();
    const auto size = static_cast<std::int32_t>(bytes_.size() - at - 4);
    std::memcpy(bytes_.data() + at, &size, 4);
    return *this;
  }
  Bytes done() {
    const auto size = static_cast<std::uint16_t>(bytes_.size() - kHeaderBytes);
    std::memcpy(bytes_.data() + 2, &size, 2);
    return bytes_;
  }

 private:
  Bytes bytes_;
  std::vector<std::size_t> sizes_;
};

Writer& labelled_marker(Writer& w, std::int32_t id, float x, std::uint16_t params) {
  return w.put(id).xyz(x, 1.0f, 2.0f).put(0.02f).put(params).put(0.0005f);
}

// A 4.1 frame: one marker set of two markers, one rigid body, one skeleton of one bone,
// no asset, three labelled markers (the second occluded), one force plate.
Bytes frame_41() {
  Writer w(MessageId::kFrameOfData);
  w.put<std::int32_t>(77);
  w.put<std::int32_t>(1).begin_size().str("Body").put<std::int32_t>(2).xyz(1, 2, 3).xyz(4, 5, 6).end_size();
  w.put<std::int32_t>(0).begin_size().end_size();  // other markers
  w.put<std::int32_t>(1).begin_size().put<std::int32_t>(9).xyz(1, 2, 3).xyz(0, 0, 0).put(1.0f).put(0.001f);
  w.put<std::uint16_t>(kRigidBodyTracked).end_size();
  w.put<std::int32_t>(1).begin_size().put<std::int32_t>(5).put<std::int32_t>(1);
  w.put<std::int32_t>(1).xyz(0, 1, 0).xyz(0, 0, 0).put(1.0f).put(0.0f).put<std::uint16_t>(1).end_size();
  w.put<std::int32_t>(0).begin_size().end_size();  // assets
  w.put<std::int32_t>(3).begin_size();
  labelled_marker(w, (9 << 16) | 1, 0.5f, 10);
  labelled_marker(w, (9 << 16) | 2, 0.6f, kMarkerOccluded | kMarkerHasModel);
  labelled_marker(w, 50001, 0.7f, kMarkerUnlabelled);
  w.end_size();
  w.put<std::int32_t>(1).begin_size().put<std::int32_t>(3).put<std::int32_t>(1).put<std::int32_t>(2);
  w.put(0.5f).put(0.25f).end_size();
  w.put<std::int32_t>(0).begin_size().end_size();  // devices
  w.put<std::uint32_t>(0).put<std::uint32_t>(0).put(12.5).put<std::uint64_t>(100).put<std::uint64_t>(200);
  w.put<std::uint64_t>(300).put<std::uint32_t>(4).put<std::uint32_t>(5).put<std::uint16_t>(kFrameModelsChanged);
  w.put<std::int32_t>(0);
  return w.done();
}

// 4.1 model definitions: a marker set, a rigid body with named markers, a skeleton of
// one bone and an asset (type 6, skipped by its size).
Bytes model_definitions_41() {
  Writer w(MessageId::kModelDef);
  w.put<std::int32_t>(4);
  w.put<std::int32_t>(0).begin_size().str("Wand").put<std::int32_t>(2).str("Tip").str("Base").end_size();
  w.put<std::int32_t>(1).begin_size().str("Wand").put<std::int32_t>(9).put<std::int32_t>(-1).xyz(0, 0, 0);
  w.put<std::int32_t>(2).xyz(0.1f, 0, 0).xyz(-0.1f, 0, 0).put<std::int32_t>(0).put<std::int32_t>(0);
  w.str("Tip").str("Base").end_size();
  w.put<std::int32_t>(2).begin_size().str("Actor").put<std::int32_t>(5).put<std::int32_t>(1);
  w.str("Hips").put<std::int32_t>(1).put<std::int32_t>(-1).xyz(0, 1, 0).put<std::int32_t>(0).end_size();
  w.put<std::int32_t>(6).begin_size().str("Trained").put<std::int32_t>(1).put<std::int32_t>(3).end_size();
  return w.done();
}

TEST(NatNetRealPackets, ServerInfoIsMotive21WithMulticastData) {
  ServerInfo info;
  ASSERT_EQ(decode_server_info(read_packet("serverinfo_packet_v3.bin"), info), DecodeError::kNone);
  EXPECT_STREQ(info.application_name.data(), "Motive");
  EXPECT_EQ(info.application_version, (Version{2, 1, 0, 0}));
  EXPECT_EQ(info.natnet_version, (Version{3, 0, 0, 0}));
  EXPECT_TRUE(info.has_data_channel);
  EXPECT_EQ(info.clock_frequency_hz, 3312787u);
  EXPECT_EQ(info.data_port, 1511);
  EXPECT_TRUE(info.multicast);
  EXPECT_EQ(info.multicast_group, (std::array<std::uint8_t, 4>{239, 255, 42, 99}));
}

TEST(NatNetRealPackets, ModelDefinitionsNameTheRigidBodyAndItsMarkers) {
  ModelDefinitions models;
  ASSERT_EQ(decode_model_definitions(read_packet("modeldef_packet_v3.bin"), k30, models), DecodeError::kNone);
  ASSERT_EQ(models.rigid_bodies().size(), 1u);
  const RigidBodyDescription& body = models.rigid_bodies()[0];
  EXPECT_EQ(models.text(body.name), "RaceQuad");
  EXPECT_EQ(body.id, 2);
  EXPECT_EQ(body.parent_id, -1);
  EXPECT_EQ(body.offset.x, 0.0f);
  EXPECT_EQ(body.offset.y, 0.0f);
  EXPECT_EQ(body.offset.z, 0.0f);
  ASSERT_EQ(body.markers, 5u);
  EXPECT_FALSE(body.named_markers);  // 3.0: the names come from the marker set of the same name
  const Position& first = models.marker_position(body.first_marker);
  EXPECT_FLOAT_EQ(first.x, 0.16115899f);
  EXPECT_FLOAT_EQ(first.y, 0.0350516f);
  EXPECT_FLOAT_EQ(first.z, -0.0321813f);
  const Position& fifth = models.marker_position(body.first_marker + 4);
  EXPECT_FLOAT_EQ(fifth.x, -0.0580382f);
  EXPECT_FLOAT_EQ(fifth.y, -0.0319419f);
  EXPECT_FLOAT_EQ(fifth.z, -0.136807f);
  ASSERT_EQ(models.marker_sets().size(), 2u);
  const MarkerSetDescription& quad = models.marker_sets()[0];
  const MarkerSetDescription& all = models.marker_sets()[1];
  EXPECT_EQ(models.text(quad.name), "RaceQuad");
  EXPECT_EQ(models.text(all.name), "all");
  ASSERT_EQ(quad.markers, 5u);
  ASSERT_EQ(all.markers, 5u);
  for (std::uint32_t k = 0; k < 5; ++k) {
    EXPECT_EQ(models.marker_name(quad.first_marker_name + k), "Marker" + std::to_string(k + 1));
    EXPECT_EQ(models.marker_name(all.first_marker_name + k), "RaceQuad_" + std::to_string(k + 1));
  }
  EXPECT_TRUE(models.skeletons().empty());
  EXPECT_EQ(models.other_descriptions(), 0u);
}

TEST(NatNetRealPackets, FrameOfDataHoldsTheRigidBodyAndSixLabelledMarkers) {
  FrameOfData frame;
  ASSERT_EQ(decode_frame_of_data(read_packet("mocapframe_packet_v3.bin"), k30, frame), DecodeError::kNone);
  EXPECT_EQ(frame.frame_number, 162734);
  EXPECT_TRUE(frame.marker_sets.empty());
  ASSERT_EQ(frame.other_markers, 5u);
  const Position& other = frame.positions[frame.other_first];
  EXPECT_NEAR(other.x, 0.1272, 1e-4);
  EXPECT_NEAR(other.y, 1.5050, 1e-4);
  EXPECT_NEAR(other.z, -0.8858, 1e-4);

  ASSERT_EQ(frame.rigid_bodies.size(), 1u);
  const RigidBodyPose& body = frame.rigid_bodies[0];
  EXPECT_EQ(body.id, 2);
  // The README's figures are rounded to 7 decimals (the error to 8).
  EXPECT_NEAR(body.position.x, 0.1744466f, 1e-7);
  EXPECT_NEAR(body.position.y, 1.4471314f, 1e-7);
  EXPECT_NEAR(body.position.z, -0.7343040f, 1e-7);
  EXPECT_NEAR(body.qx, -0.0545942f, 1e-7);
  EXPECT_NEAR(body.qy, 0.5099482f, 1e-7);
  EXPECT_NEAR(body.qz, 0.0437036f, 1e-7);
  EXPECT_NEAR(body.qw, -0.8573577f, 1e-7);
  EXPECT_NEAR(body.mean_error, 0.00051522f, 5e-9);
  EXPECT_EQ(body.params, kRigidBodyTracked);
  EXPECT_EQ(frame.skeletons, 0u);

  struct Expected {
    int model, marker;
    float x, y, z, size;
    std::uint16_t params;
    float residual;
  };
  const Expected expected[] = {
      {2, 1, 0.1272162f, 1.5050275f, -0.8858284f, 0.02143982f, 10, 0.00020748f},
      {2, 2, 0.2089852f, 1.4832807f, -0.7121866f, 0.02088479f, 10, 0.00053907f},
      {2, 3, -0.0457416f, 1.4310429f, -0.8313022f, 0.02080907f, 10, 0.00068912f},
      {2, 4, 0.1813383f, 1.4358338f, -0.6535943f, 0.01926951f, 10, 0.00038373f},
      {2, 5, 0.3213989f, 1.4146513f, -0.7529538f, 0.02122474f, 10, 0.00063574f},
      {0, 50007, 0.1708117f, 1.5076591f, -0.8402346f, 0.02015734f, 18, 0.00055938f},
  };
  ASSERT_EQ(frame.labelled_markers.size(), std::size(expected));
  for (std::size_t i = 0; i < std::size(expected); ++i) {
    const LabelledMarker& m = frame.labelled_markers[i];
    const Expected& e = expected[i];
    EXPECT_EQ(m.model_id(), e.model) << i;
    EXPECT_EQ(m.member_id(), e.marker) << i;
    // The README's figures are rounded to 7 decimals.
    EXPECT_NEAR(m.position.x, e.x, 1e-7) << i;
    EXPECT_NEAR(m.position.y, e.y, 1e-7) << i;
    EXPECT_NEAR(m.position.z, e.z, 1e-7) << i;
    EXPECT_NEAR(m.size, e.size, 1e-8) << i;
    EXPECT_EQ(m.params, e.params) << i;
    EXPECT_NEAR(m.residual, e.residual, 1e-8) << i;
    EXPECT_FALSE(m.occluded()) << i;
  }
  EXPECT_EQ(frame.labelled_markers[5].params & kMarkerUnlabelled, kMarkerUnlabelled);
  EXPECT_EQ(frame.force_plates, 0u);
  EXPECT_EQ(frame.devices, 0u);
  EXPECT_EQ(frame.timecode, 0u);
  EXPECT_EQ(frame.timecode_subframe, 0u);
  EXPECT_DOUBLE_EQ(frame.timestamp_s, 1356.1166666666666);
  EXPECT_EQ(frame.mid_exposure_ticks, 1416497730518u);
  EXPECT_EQ(frame.data_received_ticks, 1416497745808u);
  EXPECT_EQ(frame.transmit_ticks, 1416497748722u);
  EXPECT_EQ(frame.params, 0u);
  // 4.6 ms from mid-exposure to data received at 3 312 787 ticks/s.
  EXPECT_NEAR((frame.data_received_ticks - frame.mid_exposure_ticks) / 3312787.0, 0.0046, 0.00005);
}

TEST(NatNetRealPackets, EchoResponseAndTheClientsRequests) {
  EchoResponse echo;
  ASSERT_EQ(decode_echo_response(read_packet("echoresponse_packet_v3.bin"), echo), DecodeError::kNone);
  const Bytes request = read_packet("echorequest_packet_v3.bin");
  ASSERT_EQ(request.size(), 12u);
  std::uint64_t stamp = 0;
  std::memcpy(&stamp, request.data() + 4, 8);
  EXPECT_EQ(echo.request_stamp, stamp);  // the response echoes the request's stamp
  std::array<std::uint8_t, 64> out{};
  ASSERT_EQ(encode_echo_request(out, stamp), request.size());
  EXPECT_TRUE(std::equal(request.begin(), request.end(), out.begin()));
  ASSERT_EQ(encode_empty(out, MessageId::kRequestModelDef), 4u);
  const Bytes modeldef_request = read_packet("requestmodeldef_packet_v3.bin");
  EXPECT_TRUE(std::equal(modeldef_request.begin(), modeldef_request.end(), out.begin()));
  // The real connect is NatNetLib's: 264 bytes of sender block, names it and 3.0.0.0.
  const Bytes connect = read_packet("connect_packet_v3.bin");
  PacketHeader header;
  ASSERT_EQ(decode_header(connect, header), DecodeError::kNone);
  EXPECT_EQ(header.id, MessageId::kConnect);
  std::array<std::uint8_t, 300> mine{};
  ASSERT_EQ(encode_connect(mine, "NatNetLib", Version{3, 0, 0, 0}), connect.size());
  EXPECT_TRUE(std::equal(connect.begin(), connect.begin() + 4 + 10, mine.begin()));           // header and name
  EXPECT_TRUE(std::equal(connect.begin() + 4 + 256, connect.end(), mine.begin() + 4 + 256));  // versions
}

TEST(NatNetRealPackets, EveryTruncationAndWrongMessageIsRefused) {
  const Bytes frame = read_packet("mocapframe_packet_v3.bin");
  FrameOfData out;
  for (std::size_t n = 0; n < frame.size(); ++n) {
    Bytes cut(frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_NE(decode_frame_of_data(cut, k30, out), DecodeError::kNone) << n;
    // The header resized to the cut: the error is the section that ran out.
    if (n >= kHeaderBytes) {
      const auto size = static_cast<std::uint16_t>(n - kHeaderBytes);
      std::memcpy(cut.data() + 2, &size, 2);
      EXPECT_EQ(decode_frame_of_data(cut, k30, out), DecodeError::kTruncated) << n;
    }
  }
  ModelDefinitions models;
  EXPECT_EQ(decode_model_definitions(frame, k30, models), DecodeError::kUnexpectedMessage);
  EXPECT_EQ(decode_frame_of_data(frame, Version{2, 9, 0, 0}, out), DecodeError::kUnsupportedVersion);
  // Read as 4.1 (byte counts after each count) the 3.0 frame does not add up.
  EXPECT_NE(decode_frame_of_data(frame, k41, out), DecodeError::kNone);
}

TEST(NatNetRealPackets, TheEncodersWriteTheRealFrameAndServerInfoByteForByte) {
  const Bytes real_frame = read_packet("mocapframe_packet_v3.bin");
  FrameOfData frame;
  ASSERT_EQ(decode_frame_of_data(real_frame, k30, frame), DecodeError::kNone);
  Bytes out(2048);
  const std::size_t size = encode_frame_of_data(out, k30, frame);
  ASSERT_EQ(size, real_frame.size());
  EXPECT_TRUE(std::equal(real_frame.begin(), real_frame.end(), out.begin()));
  const Bytes real_info = read_packet("serverinfo_packet_v3.bin");
  ServerInfo info;
  ASSERT_EQ(decode_server_info(real_info, info), DecodeError::kNone);
  ASSERT_EQ(encode_server_info(out, info), real_info.size());
  // Motive leaves stack bytes after the name's NUL; kata writes zeros there.
  EXPECT_TRUE(std::equal(real_info.begin(), real_info.begin() + 4 + 7, out.begin()));  // header, "Motive\0"
  EXPECT_TRUE(std::equal(real_info.begin() + 4 + 256, real_info.end(), out.begin() + 4 + 256));
}

TEST(NatNetCodec, FramesAndModelDefinitionsRoundTripInEveryVersion) {
  FrameOfData frame;
  const Bytes bytes_41 = frame_41();  // the marker sets' names point into it
  ASSERT_EQ(decode_frame_of_data(bytes_41, k41, frame), DecodeError::kNone);
  Bytes out(4096);
  out.resize(encode_frame_of_data(out, k41, frame));
  FrameOfData again;
  ASSERT_EQ(decode_frame_of_data(out, k41, again), DecodeError::kNone);
  EXPECT_EQ(again.frame_number, frame.frame_number);
  ASSERT_EQ(again.marker_sets.size(), 1u);
  EXPECT_EQ(again.marker_sets[0].name, "Body");
  EXPECT_EQ(again.positions[again.marker_sets[0].first_position + 1].z, 6.0f);
  ASSERT_EQ(again.rigid_bodies.size(), 2u);
  EXPECT_EQ(again.rigid_bodies[1].skeleton_id, 5);
  ASSERT_EQ(again.labelled_markers.size(), 3u);
  EXPECT_EQ(again.labelled_markers[1].params, frame.labelled_markers[1].params);
  EXPECT_EQ(again.force_plates, 0u);  // not written
  EXPECT_EQ(again.precision_fraction, 5u);
  EXPECT_EQ(again.params, kFrameModelsChanged);
  const std::string_view wand[] = {"Tip", "Base"};
  const std::string_view body[] = {"LFHD", "RFHD", "C7"};
  const AssetDescription assets[] = {{"Wand", 3, wand}, {"Bastian", 4, body}};
  for (const Version v : {k30, Version{4, 0, 0, 0}, k41, Version{4, 2, 0, 0}}) {
    Bytes bytes(4096);
    bytes.resize(encode_model_definitions(bytes, v, assets));
    ASSERT_FALSE(bytes.empty());
    ModelDefinitions models;
    ASSERT_EQ(decode_model_definitions(bytes, v, models), DecodeError::kNone) << int{v.major} << "." << int{v.minor};
    ASSERT_EQ(models.rigid_bodies().size(), 2u);
    const RigidBodyDescription& b = models.rigid_bodies()[1];
    EXPECT_EQ(models.text(b.name), "Bastian");
    EXPECT_EQ(b.id, 4);
    ASSERT_EQ(b.markers, 3u);
    if (v.major >= 4) {
      ASSERT_TRUE(b.named_markers);
      EXPECT_EQ(models.marker_name(b.first_marker_name + 2), "C7");
    } else {
      ASSERT_EQ(models.marker_sets().size(), 2u);
      EXPECT_EQ(models.text(models.marker_sets()[1].name), "Bastian");
      EXPECT_EQ(models.marker_name(models.marker_sets()[1].first_marker_name + 2), "C7");
    }
  }
  // Too small a buffer writes nothing.
  Bytes tiny(10);
  EXPECT_EQ(encode_frame_of_data(tiny, k41, frame), 0u);
  EXPECT_EQ(encode_model_definitions(tiny, k30, assets), 0u);
}

TEST(NatNetCodec, A41FrameWithSectionSizes) {
  FrameOfData frame;
  const Bytes bytes_41 = frame_41();  // the marker sets' names point into it
  ASSERT_EQ(decode_frame_of_data(bytes_41, k41, frame), DecodeError::kNone);
  EXPECT_EQ(frame.frame_number, 77);
  ASSERT_EQ(frame.marker_sets.size(), 1u);
  EXPECT_EQ(frame.marker_sets[0].name, "Body");
  EXPECT_EQ(frame.marker_sets[0].positions, 2u);
  EXPECT_EQ(frame.positions[frame.marker_sets[0].first_position + 1].z, 6.0f);
  ASSERT_EQ(frame.rigid_bodies.size(), 2u);  // the body and the skeleton's bone
  EXPECT_EQ(frame.rigid_bodies[0].id, 9);
  EXPECT_EQ(frame.rigid_bodies[1].skeleton_id, 5);
  ASSERT_EQ(frame.labelled_markers.size(), 3u);
  EXPECT_TRUE(frame.labelled_markers[1].occluded());
  EXPECT_EQ(frame.labelled_markers[2].member_id(), 50001 & 0xFFFF);
  EXPECT_EQ(frame.force_plates, 1u);
  EXPECT_DOUBLE_EQ(frame.timestamp_s, 12.5);
  EXPECT_EQ(frame.transmit_ticks, 300u);
  EXPECT_EQ(frame.precision_seconds, 4u);
  EXPECT_EQ(frame.precision_fraction, 5u);
  EXPECT_EQ(frame.params, kFrameModelsChanged);
}

TEST(NatNetCodec, A41ModelDefinitionNamesRigidBodyMarkersAndSkipsAssets) {
  ModelDefinitions models;
  ASSERT_EQ(decode_model_definitions(model_definitions_41(), k41, models), DecodeError::kNone);
  ASSERT_EQ(models.rigid_bodies().size(), 2u);  // the wand and the skeleton's bone
  const RigidBodyDescription& wand = models.rigid_bodies()[0];
  ASSERT_TRUE(wand.named_markers);
  EXPECT_EQ(models.marker_name(wand.first_marker_name), "Tip");
  EXPECT_EQ(models.marker_name(wand.first_marker_name + 1), "Base");
  EXPECT_FLOAT_EQ(models.marker_position(wand.first_marker + 1).x, -0.1f);
  ASSERT_EQ(models.skeletons().size(), 1u);
  EXPECT_EQ(models.text(models.skeletons()[0].name), "Actor");
  EXPECT_EQ(models.rigid_bodies()[1].skeleton_id, 5);
  EXPECT_EQ(models.text(models.rigid_bodies()[1].name), "Hips");
  EXPECT_EQ(models.other_descriptions(), 1u);  // the asset
}

TEST(NatNetCodec, DamagedCountsSizesAndTailsAreRefusedByKind) {
  FrameOfData frame;
  Bytes bytes = frame_41();
  // The marker set count (payload offset 4) negative, then huge.
  std::int32_t count = -1;
  std::memcpy(bytes.data() + 4 + 4, &count, 4);
  EXPECT_EQ(decode_frame_of_data(bytes, k41, frame), DecodeError::kBadCount);
  count = 0x7FFFFFFF;
  std::memcpy(bytes.data() + 4 + 4, &count, 4);
  EXPECT_EQ(decode_frame_of_data(bytes, k41, frame), DecodeError::kTruncated);
  // The marker set section's byte count one off.
  bytes = frame_41();
  std::int32_t size = 0;
  std::memcpy(&size, bytes.data() + 4 + 8, 4);
  ++size;
  std::memcpy(bytes.data() + 4 + 8, &size, 4);
  EXPECT_EQ(decode_frame_of_data(bytes, k41, frame), DecodeError::kSectionSize);
  // A byte after the end-of-data tag.
  bytes = frame_41();
  bytes.push_back(0);
  EXPECT_EQ(decode_frame_of_data(bytes, k41, frame), DecodeError::kLengthMismatch);
  const auto longer = static_cast<std::uint16_t>(bytes.size() - kHeaderBytes);
  std::memcpy(bytes.data() + 2, &longer, 2);
  EXPECT_EQ(decode_frame_of_data(bytes, k41, frame), DecodeError::kTrailingBytes);
  // More labelled markers than the frame holds: refused, not cut.
  FrameOfData small(FrameCapacity{.labelled_markers = 2});
  EXPECT_EQ(decode_frame_of_data(frame_41(), k41, small), DecodeError::kTooMany);
  // An unknown description type without a size (4.0) cannot be skipped.
  Writer w(MessageId::kModelDef);
  w.put<std::int32_t>(1).put<std::int32_t>(6).str("Asset");
  ModelDefinitions models;
  EXPECT_EQ(decode_model_definitions(w.done(), Version{4, 0, 0, 0}, models), DecodeError::kUnknownDescription);
  for (std::size_t k = 0; k < kDecodeErrorKinds; ++k) {
    EXPECT_STRNE(describe(static_cast<DecodeError>(k)), "unknown error") << k;
  }
}

TEST(NatNetCodec, RandomDamageNeverReadsPastTheEnd) {
  // Under the sanitizers a read past the copy's end is a report; here, every result is
  // one of the kinds.
  const Bytes good = frame_41();
  const Bytes models_good = model_definitions_41();
  std::mt19937 rng(7);
  FrameOfData frame;
  ModelDefinitions models;
  for (int i = 0; i < 20000; ++i) {
    Bytes bytes = (i % 2 == 0) ? good : models_good;
    const int flips = 1 + static_cast<int>(rng() % 6);
    for (int f = 0; f < flips; ++f) bytes[4 + rng() % (bytes.size() - 4)] = static_cast<std::uint8_t>(rng());
    const DecodeError e =
        i % 2 == 0 ? decode_frame_of_data(bytes, k41, frame) : decode_model_definitions(bytes, k41, models);
    EXPECT_LT(static_cast<std::size_t>(e), kDecodeErrorKinds);
  }
}

TEST(NatNetCodec, TheCounterSeesADeliberateNewAndMalloc) { test::expect_deliberate_allocations_counted(); }

TEST(NatNetCodec, DecodingAllocatesNothingAfterConstruction) {
  const Bytes frame_bytes = frame_41();
  const Bytes model_bytes = model_definitions_41();
  FrameOfData frame;
  ModelDefinitions models;
  std::uint64_t allocations = 0;
  int decoded = 0;
  {
    const AllocationCountScope counting;
    for (int i = 0; i < 1000; ++i) {
      decoded += decode_frame_of_data(frame_bytes, k41, frame) == DecodeError::kNone;
      decoded += decode_model_definitions(model_bytes, k41, models) == DecodeError::kNone;
    }
    allocations = counting.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(decoded, 2000);
}

}  // namespace
}  // namespace kata::natnet
