// libFuzzer target of kata display's intake and picture (tools/display): whatever
// arrives, as datagrams or as a serial byte stream, no input may crash, trip a sanitizer,
// hang, or draw outside what the tables hold. A mutated packet almost never keeps its
// CRC, so every 48-byte piece is also taken with its CRC made right: that reaches the
// checks against the tables (unknown motion or primitive, a frame beyond the motion) and
// the drawing of what passes. Every packet passed on must be one check() draws, and
// rendering it must succeed; the counters must add up. Move events likewise: every
// 56-byte piece is also taken as a sealed "KMOV" packet (magic, version and CRC made
// right), and every event passed on must be one of the tables' motions and primitives.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string_view>

#include "engine/protocol/crc32.hpp"
#include "engine/protocol/little_endian.hpp"
#include "tests/engine/runtime/step_tables.hpp"
#include "tests/fuzz/fuzz_target.hpp"
#include "tools/display/display_intake.hpp"
#include "tools/display/pose_frame.hpp"

namespace {

// Loaded once: the constructed tables (2 motions, 2 primitives, 80 frames each) and the
// renderer (the font is read once).
struct Fixture {
  kata::Tables tables = kata::test::step_tables(kata::test::StepTablesShape{});
  kata::display::PoseFrameRenderer renderer{tables};
  kata::picture::Canvas canvas{160, 120};
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return kata::fuzz::run_parser(data, size, [](std::string_view text) {
    Fixture& f = fixture();
    const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    kata::display::DisplayIntake intake(f.renderer, "fuzz", nullptr);
    std::uint64_t passed = 0;
    const auto draw = [&](const kata::PosePacket& packet) {
      const kata::display::PacketVerdict v = f.renderer.check(packet);
      if (v != kata::display::PacketVerdict::kDraw && v != kata::display::PacketVerdict::kNoPose) std::abort();
      kata::display::OverlayState overlay;
      if (!f.renderer.render(packet, &overlay, f.canvas)) std::abort();
      ++passed;
    };
    std::uint64_t moves = 0;
    const auto show = [&](const kata::MoveEventPacket& event) {
      if (event.motion >= f.tables.motions.size()) std::abort();
      if (event.primitive != kata::kWholeMotion &&
          event.primitive >= f.tables.motions[event.motion].primitives.size()) {
        std::abort();
      }
      char text[96];
      kata::display::format_last_move(f.tables, event, text, sizeof text);
      ++moves;
    };
    // As move-event datagrams: 56-byte pieces made "KMOV" of version 1 with a right CRC.
    for (std::size_t at = 0; at + kata::kMoveEventPacketBytes <= bytes.size(); at += kata::kMoveEventPacketBytes) {
      std::array<std::uint8_t, kata::kMoveEventPacketBytes> sealed{};
      std::copy(bytes.begin() + static_cast<std::ptrdiff_t>(at),
                bytes.begin() + static_cast<std::ptrdiff_t>(at + kata::kMoveEventPacketBytes), sealed.begin());
      std::copy(std::begin(kata::kMoveEventMagic), std::end(kata::kMoveEventMagic), sealed.begin());
      sealed[4] = kata::kMoveEventPacketVersion;
      kata::wire::put_u32(sealed.data() + kata::kMoveEventPacketCrcOffset,
                          kata::wire::crc32_of(sealed.data(), kata::kMoveEventPacketCrcOffset));
      intake.take_datagram(sealed, "fuzz", draw, show);
    }
    // As datagrams: 48-byte pieces (and the remainder), as sent and with the CRC made right.
    for (std::size_t at = 0; at < bytes.size(); at += kata::kPosePacketBytes) {
      const std::span<const std::uint8_t> piece =
          bytes.subspan(at, std::min(kata::kPosePacketBytes, bytes.size() - at));
      intake.take_datagram(piece, "fuzz", draw, show);
      if (piece.size() == kata::kPosePacketBytes) {
        std::array<std::uint8_t, kata::kPosePacketBytes> sealed{};
        std::copy(piece.begin(), piece.end(), sealed.begin());
        kata::wire::put_u32(sealed.data() + kata::kPosePacketCrcOffset,
                            kata::wire::crc32_of(sealed.data(), kata::kPosePacketCrcOffset));
        intake.take_datagram(sealed, nullptr, draw, show);
      }
    }
    // As a serial stream, in chunks of a size taken from the input.
    const std::size_t chunk = bytes.empty() ? 1 : 1 + bytes[0] % 53;
    for (std::size_t at = 0; at < bytes.size(); at += chunk) {
      intake.take_stream(bytes.subspan(at, std::min(chunk, bytes.size() - at)), draw, show);
    }
    const kata::display::IntakeCounts& c = intake.counts();
    if (passed != c.accepted) std::abort();
    if (intake.decoder_counters().packets != c.accepted + c.stale + c.rejected_total()) std::abort();
    if (moves != c.moves) std::abort();
    if (intake.decoder_counters().events != c.moves + c.stale_moves + c.rejected_moves) std::abort();
  });
}
