#include "hal/osc/osc_sink.hpp"

#include <lo/lo.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "engine/protocol/move_event_packet.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "engine/runtime/pose_output.hpp"

namespace kata::osc {

struct OscSink::Message {
  lo_message message = nullptr;
  lo_arg** argv = nullptr;  // into the message's own data: numbers are written here
};

namespace {

constexpr std::size_t kMaxPrefixBytes = 64;

// A message with the types `types` whose strings are `motion` and `primitive` and
// whose numbers are 0 (written per send).
lo_message make_message(const char* types, const std::string& motion, const std::string& primitive) {
  lo_message m = lo_message_new();
  if (m == nullptr) throw std::bad_alloc();
  int strings = 0;
  for (const char* t = types; *t != '\0'; ++t) {
    int result = 0;
    switch (*t) {
      case 'i': result = lo_message_add_int32(m, 0); break;
      case 'f': result = lo_message_add_float(m, 0.0f); break;
      case 's': result = lo_message_add_string(m, strings++ == 0 ? motion.c_str() : primitive.c_str()); break;
      default: break;
    }
    if (result != 0) {
      lo_message_free(m);
      throw std::bad_alloc();
    }
  }
  return m;
}

// An argument's value written in place. OSC packs arguments at 4-byte alignment while
// liblo's lo_arg union is 8-byte aligned: write the 4 bytes, never through the union.
void set_int(lo_arg* arg, std::int32_t value) noexcept { std::memcpy(static_cast<void*>(arg), &value, sizeof value); }
void set_float(lo_arg* arg, float value) noexcept { std::memcpy(static_cast<void*>(arg), &value, sizeof value); }

std::int32_t id_or_minus_one(std::uint16_t id) noexcept { return id == kNoMotion ? -1 : static_cast<std::int32_t>(id); }

}  // namespace

std::string address_prefix_problem(const std::string& prefix) {
  if (prefix.empty()) return {};
  if (prefix.size() > kMaxPrefixBytes) return "longer than 64 bytes";
  if (prefix.front() != '/') return "must start with '/'";
  if (prefix.back() == '/') return "must not end with '/'";
  for (const char c : prefix) {
    if (c <= ' ' || c > '~') return "only printable ASCII without spaces";
    if (std::strchr("#*,?[]{}", c) != nullptr) return std::string("'") + c + "' is reserved by OSC for patterns";
  }
  return {};
}

OscSink::OscSink(const net::HostPort& destination, const Tables& tables, const std::string& prefix, LinkLogFn log)
    : pose_path_(prefix + "/pose"),
      move_path_(prefix + "/move"),
      // A patch that is closed shows as failures (about every other message) rather than not at all.
      datagrams_(destination, log, net::UdpPoseSink::Refusals::kCounted, "osc sink") {
  const std::string problem = address_prefix_problem(prefix);
  if (!problem.empty()) throw std::invalid_argument("--osc-prefix '" + prefix + "': " + problem);
  auto add = [](std::vector<Message>& to, const char* types, const std::string& motion, const std::string& primitive) {
    to.push_back(Message{make_message(types, motion, primitive), nullptr});
    to.back().argv = lo_message_get_argv(to.back().message);  // built once, then kept by the message
    if (to.back().argv == nullptr) throw std::bad_alloc();
  };
  try {
    add(pose_messages_, kPoseTypes, "", "");
    add(move_messages_, kMoveTypes, "", "");
    for (const MotionTable& motion : tables.motions) {
      pose_first_.push_back(pose_messages_.size());
      add(pose_messages_, kPoseTypes, motion.name, "");
      move_first_.push_back(move_messages_.size());
      add(move_messages_, kMoveTypes, motion.name, "");  // the whole motion
      for (const PrimitiveTable& primitive : motion.primitives) {
        add(pose_messages_, kPoseTypes, motion.name, primitive.name);
        add(move_messages_, kMoveTypes, motion.name, primitive.name);
      }
      primitive_counts_.push_back(motion.primitives.size());
    }
  } catch (...) {
    free_messages();  // the destructor does not run for a constructor that throws
    throw;
  }
  std::size_t largest = 0;
  for (const Message& m : pose_messages_) largest = std::max(largest, lo_message_length(m.message, pose_path_.c_str()));
  for (const Message& m : move_messages_) largest = std::max(largest, lo_message_length(m.message, move_path_.c_str()));
  buffer_.assign(largest, 0);
}

OscSink::~OscSink() { free_messages(); }

void OscSink::free_messages() noexcept {
  for (Message& m : pose_messages_) lo_message_free(m.message);
  for (Message& m : move_messages_) lo_message_free(m.message);
}

std::size_t OscSink::pose_index(std::uint16_t motion, std::uint16_t primitive) const noexcept {
  if (motion >= pose_first_.size()) return 0;
  const std::size_t first = pose_first_[motion];
  return primitive < primitive_counts_[motion] ? first + 1 + primitive : first;
}

std::size_t OscSink::move_index(std::uint16_t motion, std::uint16_t primitive) const noexcept {
  if (motion >= move_first_.size()) return 0;
  const std::size_t first = move_first_[motion];
  return primitive < primitive_counts_[motion] ? first + 1 + primitive : first;
}

bool OscSink::send_message(const Message& message, const std::string& path) noexcept {
  std::size_t size = 0;
  lo_message_serialise(message.message, path.c_str(), buffer_.data(), &size);
  last_size_ = size;
  return datagrams_.send(std::span<const std::uint8_t>(buffer_.data(), size));
}

bool OscSink::send(std::span<const std::uint8_t> packet) noexcept {
  if (packet.size() == kPosePacketBytes) {
    PosePacket pose;
    if (decode_pose_packet(packet, pose) == PoseDecodeError::kNone) {
      const Message& m = pose_messages_[pose_index(pose.motion, pose.primitive)];
      set_int(m.argv[0], static_cast<std::int32_t>(pose.sequence));
      set_int(m.argv[1], id_or_minus_one(pose.motion));
      set_int(m.argv[3], id_or_minus_one(pose.primitive));
      set_int(m.argv[5], static_cast<std::int32_t>(pose.actor_frame));
      set_float(m.argv[6], pose.estimate);
      set_float(m.argv[7], pose.score);
      set_int(m.argv[8], pose.flags);
      return send_message(m, pose_path_);
    }
  } else if (packet.size() == kMoveEventPacketBytes) {
    MoveEventPacket event;
    if (decode_move_event_packet(packet, event) == MoveEventDecodeError::kNone) {
      const Message& m = move_messages_[move_index(event.motion, event.primitive)];
      set_int(m.argv[0], static_cast<std::int32_t>(event.sequence));
      set_int(m.argv[1], id_or_minus_one(event.motion));
      set_int(m.argv[3], event.primitive == kWholeMotion ? -1 : id_or_minus_one(event.primitive));
      set_float(m.argv[5],
                static_cast<float>(static_cast<double>(event.end_capture_ns - event.start_capture_ns) * 1e-9));
      set_float(m.argv[6], event.peak_speed_mm_s);
      set_float(m.argv[7], event.quality);
      set_int(m.argv[8], static_cast<std::int32_t>(event.pose_sequence));
      return send_message(m, move_path_);
    }
  }
  rejected_.bump(&SinkCounters::failures);
  return false;
}

SinkCounters OscSink::counters() const noexcept {
  SinkCounters counts = datagrams_.counters();
  counts.failures += rejected_.load(&SinkCounters::failures);
  return counts;
}

}  // namespace kata::osc
