#include "tools/display/pose_frame.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace kata::display {

const char* describe(PacketVerdict verdict) noexcept {
  switch (verdict) {
    case PacketVerdict::kDraw: return "drawn";
    case PacketVerdict::kNoPose: return "no pose";
    case PacketVerdict::kUnknownMotion: return "unknown motion";
    case PacketVerdict::kUnknownPrimitive: return "unknown primitive";
    case PacketVerdict::kFrameOutOfRange: return "actor frame out of range";
  }
  return "?";
}

FrameLayout frame_layout(int width, int height) {
  if (width < 160 || height < 120 || width > 16384 || height > 16384)
    throw std::invalid_argument("display size " + std::to_string(width) + "x" + std::to_string(height) +
                                " is not within 160x120 .. 16384x16384");
  FrameLayout layout;
  // Five lines of text; about 1/40 of the height each, readable from 160x120 up.
  layout.text_px = std::clamp(height / 40, 8, 48);
  layout.line_px = layout.text_px * 4 / 3 + 1;
  const int band = 5 * layout.line_px + layout.text_px / 2;
  layout.overlay = {0, 0, width, band};
  layout.figure = {0, band, width, height - band};
  return layout;
}

PoseFrameRenderer::PoseFrameRenderer(const Tables& tables, const std::string& font_path)
    : tables_(tables), model_(picture::StickModel::for_actor(tables)), text_(font_path) {
  views_.reserve(tables.motions.size());
  for (std::size_t m = 0; m < tables.motions.size(); ++m) {
    std::vector<picture::StickBody> bodies;
    bodies.reserve(tables.motions[m].actor_frames);
    for (std::size_t f = 0; f < tables.motions[m].actor_frames; ++f)
      bodies.push_back(picture::actor_pose(tables, model_, m, f));
    views_.push_back(picture::fit_view(bodies, picture::widest_azimuth_deg(bodies)));
  }
  // One pose now, so that render() reuses its vectors.
  if (!tables.motions.empty() && tables.motions[0].actor_frames > 0) {
    model_.pose_into(tables.motions[0].actor_positions.data(), scratch_);
  }
}

PacketVerdict PoseFrameRenderer::check(const PosePacket& packet) const noexcept {
  if (packet.motion == kNoMotion) return PacketVerdict::kNoPose;
  if (packet.motion >= tables_.motions.size()) return PacketVerdict::kUnknownMotion;
  const MotionTable& motion = tables_.motions[packet.motion];
  if (packet.primitive != kNoMotion && packet.primitive >= motion.primitives.size())
    return PacketVerdict::kUnknownPrimitive;
  if (packet.actor_frame >= motion.actor_frames) return PacketVerdict::kFrameOutOfRange;
  return PacketVerdict::kDraw;
}

bool PoseFrameRenderer::render(const PosePacket& packet, const OverlayState* overlay, picture::Canvas& canvas) {
  const PacketVerdict verdict = check(packet);
  if (verdict != PacketVerdict::kDraw && verdict != PacketVerdict::kNoPose) return false;
  const FrameLayout layout = frame_layout(canvas.width(), canvas.height());
  canvas.fill(picture::colour::kBackground);
  if (verdict == PacketVerdict::kDraw) {
    const MotionTable& motion = tables_.motions[packet.motion];
    model_.pose_into(motion.actor_positions.data() + std::size_t{packet.actor_frame} * tables_.actor_markers.size() * 3,
                     scratch_);
    picture::draw_body(canvas, scratch_, views_[packet.motion], layout.figure, picture::colour::kActor);
  }
  if (overlay != nullptr) draw_overlay(packet, verdict, *overlay, layout, canvas);
  return true;
}

void PoseFrameRenderer::draw_overlay(const PosePacket& packet, PacketVerdict verdict, const OverlayState& o,
                                     const FrameLayout& layout, picture::Canvas& canvas) {
  const picture::Panel& band = layout.overlay;
  canvas.fill_rect(band.x, band.y + band.height - 1, band.width, 1, picture::colour::kGrid);
  canvas.clip(band.x, band.y, band.width, band.height - 1);
  const double x = layout.text_px * 0.6;
  double y = layout.line_px;
  char line[256];
  const auto put = [&](const char* text, picture::Rgb colour) {
    text_.draw(canvas, x, y, text, layout.text_px, colour);
    y += layout.line_px;
  };

  // 1: what is shown.
  if (verdict == PacketVerdict::kNoPose) {
    std::snprintf(line, sizeof line, "no pose (nothing recognised yet)   seq %u", packet.sequence);
  } else {
    const MotionTable& motion = tables_.motions[packet.motion];
    const char* primitive = packet.primitive == kNoMotion ? "-" : motion.primitives[packet.primitive].name.c_str();
    std::snprintf(line, sizeof line, "%s / %s   frame %u of %u   seq %u", motion.name.c_str(), primitive,
                  packet.actor_frame, motion.actor_frames, packet.sequence);
  }
  put(line, picture::colour::kInk);

  // 2: the flags, the warnings in red.
  const bool warn = (packet.flags & (kPoseNoInput | kPoseDemo)) != 0 || (packet.flags & kPoseValid) == 0;
  std::snprintf(
      line, sizeof line, "%s%s%s%s%s  estimate %.0f mm  score %.3g",
      (packet.flags & kPoseValid) != 0 ? "valid" : "NOT VALID", (packet.flags & kPoseSwitched) != 0 ? ", switched" : "",
      (packet.flags & kPoseDegraded) != 0 ? ", degraded" : "",
      (packet.flags & kPoseNoInput) != 0 ? ", NO INPUT (holding)" : "", (packet.flags & kPoseDemo) != 0 ? ", DEMO" : "",
      static_cast<double>(packet.estimate), static_cast<double>(packet.score));
  put(line, warn ? picture::colour::kWarning : picture::colour::kInk);

  // 3: the link.
  char rate[32] = "-", latency[32] = "-";
  if (o.packet_rate_hz >= 0) std::snprintf(rate, sizeof rate, "%.1f", o.packet_rate_hz);
  if (o.latency_known) std::snprintf(latency, sizeof latency, "%.2f ms", o.latency_ms);
  std::snprintf(line, sizeof line, "%s packets/s   latency %s", rate, latency);
  put(line, picture::colour::kInk);

  // 4: the faults.
  std::snprintf(line, sizeof line, "gaps %llu   out of order %llu   bad %llu   rejected %llu",
                static_cast<unsigned long long>(o.gaps), static_cast<unsigned long long>(o.out_of_order),
                static_cast<unsigned long long>(o.bad), static_cast<unsigned long long>(o.rejected));
  put(line, o.bad + o.rejected + o.gaps > 0 ? picture::colour::kWarning : picture::colour::kInk);

  // 5: the last move event received.
  std::snprintf(line, sizeof line, "last move: %s", o.last_move[0] != '\0' ? o.last_move : "-");
  put(line, picture::colour::kInk);
  canvas.unclip();
}

void format_last_move(const Tables& tables, const MoveEventPacket& event, char* out, std::size_t size) noexcept {
  const MotionTable& motion = tables.motions[event.motion];
  const double peak_m_s = static_cast<double>(event.peak_speed_mm_s) / 1000.0;
  const double quality = static_cast<double>(event.quality);
  if (event.primitive == kWholeMotion) {
    std::snprintf(out, size, "%s (whole motion) quality %.2f peak %.1f m/s", motion.name.c_str(), quality, peak_m_s);
  } else {
    std::snprintf(out, size, "%s/%s quality %.2f peak %.1f m/s", motion.name.c_str(),
                  motion.primitives[event.primitive].name.c_str(), quality, peak_m_s);
  }
}

picture::Canvas render_pose_frame(PoseFrameRenderer& renderer, const PosePacket& packet, const OverlayState* overlay,
                                  int width, int height) {
  picture::Canvas canvas(width, height);
  renderer.render(packet, overlay, canvas);
  return canvas;
}

}  // namespace kata::display
