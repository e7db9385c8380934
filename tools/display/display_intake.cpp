#include "tools/display/display_intake.hpp"

#include <cstdarg>
#include <cstdio>
#include <numeric>

namespace kata::display {

std::uint64_t IntakeCounts::rejected_total() const {
  return std::accumulate(rejected.begin(), rejected.end(), std::uint64_t{0});
}

DisplayIntake::DisplayIntake(const PoseFrameRenderer& renderer, const char* where, LinkLogFn log)
    : renderer_(renderer), where_(where), log_(log) {}

void DisplayIntake::log_once(bool& logged, const char* sender, const char* format, ...) noexcept {
  if (logged || log_ == nullptr) return;
  logged = true;
  char line[320];
  const int prefix = std::snprintf(line, sizeof line, "kata display: %s%s%s: ", where_,
                                   sender != nullptr ? " from " : "", sender != nullptr ? sender : "");
  if (prefix > 0 && static_cast<std::size_t>(prefix) < sizeof line) {
    std::va_list arguments;
    va_start(arguments, format);
    std::vsnprintf(line + prefix, sizeof line - static_cast<std::size_t>(prefix), format, arguments);
    va_end(arguments);
  }
  log_(line);
}

std::uint64_t DisplayIntake::bad_total() const noexcept {
  const PoseStreamCounters& c = decoder_.counters();
  return c.rejected_total() + c.rejected_events_total() + c.framing_errors;
}

bool DisplayIntake::admit_event(const MoveEventPacket& event, std::uint64_t stale_before, const char* sender) noexcept {
  if (decoder_.counters().out_of_order_events != stale_before) {
    ++counts_.stale_moves;
    log_once(logged_stale_move_, sender,
             "move event %u is not after the newest one: stale, not shown (further ones counted)", event.sequence);
    return false;
  }
  const Tables& tables = renderer_.tables();
  const bool known_motion = event.motion < tables.motions.size();
  if (known_motion &&
      (event.primitive == kWholeMotion || event.primitive < tables.motions[event.motion].primitives.size())) {
    ++counts_.moves;
    return true;
  }
  ++counts_.rejected_moves;
  log_once(logged_rejected_move_, sender,
           "move event %u: motion %u primitive %u is not in the tables (%zu motions); rejected, not shown (further "
           "ones counted)",
           event.sequence, unsigned{event.motion}, unsigned{event.primitive}, tables.motions.size());
  return false;
}

void DisplayIntake::note_rejected(const PoseStreamCounters& before, std::size_t size, const char* sender) noexcept {
  const PoseStreamCounters& now = decoder_.counters();
  for (std::size_t kind = 1; kind < kPoseDecodeErrorKinds; ++kind) {
    if (now.rejected[kind] != before.rejected[kind]) note_bad(static_cast<PoseDecodeError>(kind), size, sender);
  }
  for (std::size_t kind = 1; kind < kMoveEventDecodeErrorKinds; ++kind) {
    if (now.rejected_events[kind] != before.rejected_events[kind]) {
      note_bad_event(static_cast<MoveEventDecodeError>(kind), size, sender);
    }
  }
}

void DisplayIntake::note_bad_event(MoveEventDecodeError error, std::size_t size, const char* sender) noexcept {
  log_once(logged_bad_event_[static_cast<std::size_t>(error)], sender,
           "%zu-byte move event: %s; dropped (further ones counted)", size, describe(error));
}

bool DisplayIntake::admit(const PosePacket& packet, std::uint64_t stale_before, const char* sender) noexcept {
  if (decoder_.counters().out_of_order != stale_before) {
    ++counts_.stale;
    log_once(logged_stale_, sender, "packet %u is not after the newest one: stale, not drawn (further ones counted)",
             packet.sequence);
    return false;
  }
  const PacketVerdict verdict = renderer_.check(packet);
  if (verdict == PacketVerdict::kDraw || verdict == PacketVerdict::kNoPose) {
    ++counts_.accepted;
    if (verdict == PacketVerdict::kNoPose) ++counts_.no_pose;
    return true;
  }
  const auto kind = static_cast<std::size_t>(verdict);
  ++counts_.rejected[kind];
  if (!logged_verdict_[kind] && log_ != nullptr) {  // the reason is formatted only to be logged
    const Tables& tables = renderer_.tables();
    char what[160];
    if (verdict == PacketVerdict::kUnknownMotion) {
      std::snprintf(what, sizeof what, "motion %u is not in the tables (%zu motions)", unsigned{packet.motion},
                    tables.motions.size());
    } else if (verdict == PacketVerdict::kUnknownPrimitive) {
      std::snprintf(what, sizeof what, "primitive %u is not one of motion '%s' (%zu primitives)",
                    unsigned{packet.primitive}, tables.motions[packet.motion].name.c_str(),
                    tables.motions[packet.motion].primitives.size());
    } else {
      std::snprintf(what, sizeof what, "actor frame %u is beyond motion '%s' (%u frames)", packet.actor_frame,
                    tables.motions[packet.motion].name.c_str(), tables.motions[packet.motion].actor_frames);
    }
    log_once(logged_verdict_[kind], sender, "packet %u: %s; rejected, not drawn (further ones counted)",
             packet.sequence, what);
  }
  return false;
}

void DisplayIntake::note_bad(PoseDecodeError error, std::size_t size, const char* sender) noexcept {
  log_once(logged_bad_[static_cast<std::size_t>(error)], sender, "%zu-byte packet: %s; dropped (further ones counted)",
           size, describe(error));
}

void DisplayIntake::note_stream_faults() noexcept {
  const PoseStreamCounters& c = decoder_.counters();
  for (std::size_t kind = 1; kind < kPoseDecodeErrorKinds; ++kind) {
    if (c.rejected[kind] > 0) {
      log_once(logged_bad_[kind], nullptr, "frame: %s; dropped (further ones counted)",
               describe(static_cast<PoseDecodeError>(kind)));
    }
  }
  for (std::size_t kind = 1; kind < kMoveEventDecodeErrorKinds; ++kind) {
    if (c.rejected_events[kind] > 0) {
      log_once(logged_bad_event_[kind], nullptr, "move event frame: %s; dropped (further ones counted)",
               describe(static_cast<MoveEventDecodeError>(kind)));
    }
  }
  if (c.framing_errors > 0) {
    log_once(logged_framing_, nullptr,
             "bytes that are not a COBS frame (noise or a torn frame); dropped up to the next 0x00 (further ones "
             "counted)");
  }
}

void DisplayIntake::format_counts(char* out, std::size_t size) const noexcept {
  const PoseStreamCounters& d = decoder_.counters();
  const auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  const auto bad = [&](PoseDecodeError e) { return u(d.rejected_of(e)); };
  std::snprintf(
      out, size,
      "accepted %llu no_pose %llu stale %llu unknown_motion %llu unknown_primitive %llu out_of_range %llu "
      "short %llu long %llu bad_magic %llu bad_version %llu bad_crc %llu reserved %llu framing %llu gaps %llu "
      "moves %llu stale_moves %llu rejected_moves %llu bad_moves %llu move_gaps %llu",
      u(counts_.accepted), u(counts_.no_pose), u(counts_.stale), u(counts_.rejected_of(PacketVerdict::kUnknownMotion)),
      u(counts_.rejected_of(PacketVerdict::kUnknownPrimitive)), u(counts_.rejected_of(PacketVerdict::kFrameOutOfRange)),
      bad(PoseDecodeError::kShort), bad(PoseDecodeError::kLong), bad(PoseDecodeError::kBadMagic),
      bad(PoseDecodeError::kBadVersion), bad(PoseDecodeError::kBadCrc), bad(PoseDecodeError::kReservedNotZero),
      u(d.framing_errors), u(d.missing), u(counts_.moves), u(counts_.stale_moves), u(counts_.rejected_moves),
      u(d.rejected_events_total()), u(d.missing_events));
}

}  // namespace kata::display
