// libFuzzer target: the NatNet decoder (hal/natnet/natnet_codec). The input is one
// datagram, decoded as every message a client reads and under every bitstream version
// the decoder knows. It never throws; the target checks what it promises instead: the
// error is one of the kinds, and on success every index the result holds points inside
// it (names into the text, markers into the positions, counts within the capacities).
#include <cstdlib>

#include "hal/natnet/natnet_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace kata::natnet;
  static FrameOfData frame(
      FrameCapacity{.labelled_markers = 64, .positions = 256, .marker_sets = 16, .rigid_bodies = 32});
  static ModelDefinitions models(ModelCapacity{.descriptions = 32, .names = 256, .positions = 256, .text_bytes = 4096});
  const std::span<const std::uint8_t> datagram(data, size);
  const auto known = [](DecodeError e) { return static_cast<std::size_t>(e) < kDecodeErrorKinds; };
  for (const Version version : {Version{3, 0, 0, 0}, Version{4, 0, 0, 0}, Version{4, 1, 0, 0}, Version{4, 2, 0, 0}}) {
    const DecodeError frame_error = decode_frame_of_data(datagram, version, frame);
    if (!known(frame_error)) std::abort();
    if (frame_error == DecodeError::kNone) {
      if (frame.labelled_markers.size() > 64 || frame.positions.size() > 256 || frame.rigid_bodies.size() > 32) {
        std::abort();
      }
      for (const MarkerSetData& set : frame.marker_sets) {
        if (std::size_t{set.first_position} + set.positions > frame.other_first) std::abort();
        if (set.name.data() < reinterpret_cast<const char*>(data) ||
            set.name.data() + set.name.size() > reinterpret_cast<const char*>(data) + size) {
          std::abort();
        }
      }
      if (std::size_t{frame.other_first} + frame.other_markers != frame.positions.size()) std::abort();
    }
    const DecodeError model_error = decode_model_definitions(datagram, version, models);
    if (!known(model_error)) std::abort();
    if (model_error == DecodeError::kNone) {
      const auto inside = [&](TextRef ref) { return std::size_t{ref.offset} + ref.size <= models.text_bytes(); };
      for (const MarkerSetDescription& set : models.marker_sets()) {
        if (!inside(set.name) || std::size_t{set.first_marker_name} + set.markers > models.marker_names()) std::abort();
      }
      for (const RigidBodyDescription& body : models.rigid_bodies()) {
        if (!inside(body.name) || std::size_t{body.first_marker} + body.markers > models.marker_positions()) {
          std::abort();
        }
        if (body.named_markers && std::size_t{body.first_marker_name} + body.markers > models.marker_names()) {
          std::abort();
        }
      }
      for (const SkeletonDescription& skeleton : models.skeletons()) {
        if (!inside(skeleton.name) ||
            std::size_t{skeleton.first_bone} + skeleton.bones > models.rigid_bodies().size()) {
          std::abort();
        }
      }
    }
  }
  ServerInfo info;
  if (!known(decode_server_info(datagram, info))) std::abort();
  if (info.application_name.back() != '\0') std::abort();
  EchoResponse echo;
  if (!known(decode_echo_response(datagram, echo))) std::abort();
  return 0;
}
