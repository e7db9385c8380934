#pragma once
// One picture of `kata display`: the actor's pose for a received pose packet (motion,
// actor frame) as a stick figure (tools/picture), with an overlay band at the top. The
// window and the headless PNG frames show the same pixels; a test renders the same
// index directly and compares the figure panel exactly (the overlay band carries
// timing and counters, so it is kept out of the figure panel).
//
// Layout of a W x H picture (frame_layout): the overlay band across the top, the figure
// panel below it; the figure is drawn only in the panel, the text only in the band.
// Each motion's view is fitted once, over all its actor frames, so the figure does not
// jump between packets.
//
// Threads: one (the display's). After construction, check() and render() allocate
// nothing once the scratch pose has held one pose and the text renderer has rendered
// the overlay's glyphs once (on the first packet).
#include <cstdint>
#include <vector>

#include "engine/protocol/move_event_packet.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "engine/tables/tables.hpp"
#include "tools/picture/canvas.hpp"
#include "tools/picture/stick_figure.hpp"
#include "tools/picture/text.hpp"

namespace kata::display {

// What a decoded packet is to the display.
enum class PacketVerdict : std::uint8_t {
  kDraw = 0,          // a pose of the tables: drawn
  kNoPose,            // motion 0xFFFF (nothing recognised yet): drawn as an empty panel
  kUnknownMotion,     // motion id not in the tables: rejected, not drawn
  kUnknownPrimitive,  // primitive id neither 0xFFFF nor one of the motion's: rejected
  kFrameOutOfRange,   // actor frame index beyond the motion's frames: rejected
};
inline constexpr std::size_t kPacketVerdictKinds = 5;
const char* describe(PacketVerdict verdict) noexcept;

// Where things go in a picture of width x height pixels (160..16384 x 120..16384).
struct FrameLayout {
  picture::Panel overlay;  // the text band, full width at the top
  picture::Panel figure;   // the stick figure, below the band
  int text_px = 0;         // text em size
  int line_px = 0;         // distance between baselines
};
FrameLayout frame_layout(int width, int height);

// The overlay's lines, formatted once per packet into fixed buffers.
struct OverlayState {
  double packet_rate_hz = -1.0;  // packets per second over the last ones received; < 0 unknown
  double latency_ms = 0.0;       // receive time - the packet's send time (CLOCK_MONOTONIC of both ends)
  bool latency_known = false;
  std::uint64_t gaps = 0;          // packets skipped by the sequence numbers
  std::uint64_t out_of_order = 0;  // stale or repeated sequence numbers (not drawn)
  std::uint64_t bad = 0;  // packets the decoder rejected (size, magic, version, CRC, reserved) + framing errors
  std::uint64_t rejected =
      0;  // decoded packets rejected against the tables (unknown motion/primitive, frame out of range)
  // The last move event received (format_last_move); empty shows "last move: -".
  char last_move[96] = "";
};

// The tables' actor poses and one fitted view per motion.
class PoseFrameRenderer {
 public:
  // Fits each motion's view (widest azimuth, all frames); throws std::runtime_error
  // naming the font when it cannot be loaded. Keeps a reference to `tables`.
  explicit PoseFrameRenderer(const Tables& tables, const std::string& font_path = picture::default_font_path());

  PacketVerdict check(const PosePacket& packet) const noexcept;
  // Draws `packet` into `canvas` (its size chooses the layout): background, then the
  // figure for kDraw (nothing for kNoPose), then the overlay unless `overlay` is null
  // (the band is left blank). Returns false and draws nothing for a rejected packet.
  bool render(const PosePacket& packet, const OverlayState* overlay, picture::Canvas& canvas);

  const picture::View& view(std::size_t motion) const { return views_.at(motion); }
  const Tables& tables() const { return tables_; }

 private:
  void draw_overlay(const PosePacket& packet, PacketVerdict verdict, const OverlayState& overlay,
                    const FrameLayout& layout, picture::Canvas& canvas);

  const Tables& tables_;
  picture::StickModel model_;
  std::vector<picture::View> views_;
  picture::StickBody scratch_;
  picture::TextRenderer text_;
};

// The overlay's text for a move event whose motion and primitive the tables have (the
// intake checked them): "MOTION/PRIMITIVE quality 0.87 peak 2.3 m/s", "MOTION (whole
// motion) quality ..." for kWholeMotion; the peak speed in m/s. Truncated to fit `out`
// (size >= 1); no allocation.
void format_last_move(const Tables& tables, const MoveEventPacket& event, char* out, std::size_t size) noexcept;

// The same picture into a new canvas: what the display shows for `packet` (tests).
picture::Canvas render_pose_frame(PoseFrameRenderer& renderer, const PosePacket& packet, const OverlayState* overlay,
                                  int width, int height);

}  // namespace kata::display
