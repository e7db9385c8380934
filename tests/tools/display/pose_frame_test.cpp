// The pictures and the packet rules of `kata display`, in-process on constructed tables:
// the verdict of every kind of packet, a rejected packet leaves the picture untouched,
// the overlay stays in its band (the figure panel is the same with or without it), the
// figure is the direct rendering of the index (actor_pose + the fitted view + draw_body),
// and the intake counts what the decoder and the tables refuse.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/protocol/move_event_packet.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "tests/engine/runtime/step_tables.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tools/display/display_intake.hpp"
#include "tools/display/pose_frame.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata::display {
namespace {

PosePacket pose(std::uint16_t motion, std::uint16_t primitive, std::uint32_t frame, std::uint32_t sequence = 0) {
  PosePacket p;
  p.flags = kPoseValid;
  p.motion = motion;
  p.primitive = primitive;
  p.actor_frame = frame;
  p.sequence = sequence;
  return p;
}

std::array<std::uint8_t, kPosePacketBytes> bytes_of(const PosePacket& p) {
  std::array<std::uint8_t, kPosePacketBytes> b{};
  encode_pose_packet(p, b);
  return b;
}

std::array<std::uint8_t, kMoveEventPacketBytes> event_bytes(std::uint16_t motion, std::uint16_t primitive,
                                                            std::uint32_t sequence, float quality = 0.87f,
                                                            float peak_mm_s = 2345.0f) {
  MoveEvent e;
  e.motion = motion;
  e.primitive = primitive;
  e.start_capture_ns = 1000;
  e.end_capture_ns = 2000;
  e.quality = quality;
  e.peak_speed_mm_s = peak_mm_s;
  std::array<std::uint8_t, kMoveEventPacketBytes> b{};
  encode_move_event_packet(make_move_event_packet(e, sequence, 40 + sequence, 3000), b);
  return b;
}

// Pixels of the panel that differ between a and b.
std::size_t differing(const picture::Canvas& a, const picture::Canvas& b, const picture::Panel& panel) {
  std::size_t n = 0;
  for (int y = panel.y; y < panel.y + panel.height; ++y)
    for (int x = panel.x; x < panel.x + panel.width; ++x) n += a.at(x, y) == b.at(x, y) ? 0 : 1;
  return n;
}

std::size_t ink(const picture::Canvas& c, const picture::Panel& panel) {
  std::size_t n = 0;
  for (int y = panel.y; y < panel.y + panel.height; ++y)
    for (int x = panel.x; x < panel.x + panel.width; ++x) n += c.at(x, y) == picture::colour::kBackground ? 0 : 1;
  return n;
}

class PoseFrame : public ::testing::Test {
 protected:
  test::StepTablesShape shape_;
  Tables tables_ = test::step_tables(shape_);
  PoseFrameRenderer renderer_{tables_};
};

TEST_F(PoseFrame, EveryKindOfPacketGetsItsVerdict) {
  const std::uint32_t frames = tables_.motions[1].actor_frames;
  EXPECT_EQ(renderer_.check(pose(1, 1, frames - 1)), PacketVerdict::kDraw);
  EXPECT_EQ(renderer_.check(pose(1, kNoMotion, 0)), PacketVerdict::kDraw);  // between primitives
  EXPECT_EQ(renderer_.check(pose(kNoMotion, kNoMotion, 0)), PacketVerdict::kNoPose);
  EXPECT_EQ(renderer_.check(pose(2, 0, 0)), PacketVerdict::kUnknownMotion);
  EXPECT_EQ(renderer_.check(pose(1, 2, 0)), PacketVerdict::kUnknownPrimitive);
  EXPECT_EQ(renderer_.check(pose(1, 0, frames)), PacketVerdict::kFrameOutOfRange);
  EXPECT_EQ(renderer_.check(pose(1, 0, 0xFFFFFFFFu)), PacketVerdict::kFrameOutOfRange);
}

TEST_F(PoseFrame, ARejectedPacketLeavesThePictureUntouched) {
  picture::Canvas canvas(320, 240, picture::colour::kUser);
  const picture::Canvas before = canvas;
  OverlayState overlay;
  EXPECT_FALSE(renderer_.render(pose(1, 0, tables_.motions[1].actor_frames), &overlay, canvas));
  EXPECT_FALSE(renderer_.render(pose(7, 0, 0), &overlay, canvas));
  EXPECT_EQ(canvas, before);
}

TEST_F(PoseFrame, TheFigureIsTheDirectRenderingOfTheIndexAndTheOverlayStaysInItsBand) {
  const FrameLayout layout = frame_layout(320, 240);
  EXPECT_EQ(layout.overlay.height + layout.figure.height, 240);
  EXPECT_EQ(layout.figure.y, layout.overlay.height);
  OverlayState overlay;
  overlay.packet_rate_hz = 30.0;
  overlay.latency_known = true;
  overlay.latency_ms = 0.25;
  overlay.gaps = 3;
  std::snprintf(overlay.last_move, sizeof overlay.last_move, "front kick, score 0.8");

  // The view fitted over all of motion 1's frames, independently of the display.
  const picture::StickModel model = picture::StickModel::for_actor(tables_);
  std::vector<picture::StickBody> bodies;
  for (std::size_t f = 0; f < tables_.motions[1].actor_frames; ++f)
    bodies.push_back(picture::actor_pose(tables_, model, 1, f));
  const picture::View view = picture::fit_view(bodies, picture::widest_azimuth_deg(bodies));

  for (const std::uint32_t frame : {0u, 17u, 79u}) {
    const picture::Canvas with = render_pose_frame(renderer_, pose(1, 1, frame), &overlay, 320, 240);
    const picture::Canvas without = render_pose_frame(renderer_, pose(1, 1, frame), nullptr, 320, 240);
    picture::Canvas direct(320, 240);
    picture::draw_body(direct, bodies[frame], view, layout.figure, picture::colour::kActor);
    EXPECT_EQ(without, direct) << "frame " << frame;  // without the overlay: the whole picture
    EXPECT_EQ(differing(with, direct, layout.figure), 0u) << "frame " << frame;
    EXPECT_GT(ink(with, layout.figure), 200u);
    EXPECT_GT(ink(with, layout.overlay), 500u);  // five lines of text
    EXPECT_EQ(ink(without, layout.overlay), 0u);
  }
  // Different frames, different figures (the comparison is about the index).
  const picture::Canvas a = render_pose_frame(renderer_, pose(1, 1, 0), nullptr, 320, 240);
  const picture::Canvas b = render_pose_frame(renderer_, pose(1, 1, 79), nullptr, 320, 240);
  EXPECT_GT(differing(a, b, layout.figure), 100u);
  // The reserved last-move line and the flags change only the band.
  PosePacket demo = pose(1, 1, 17);
  demo.flags = kPoseDemo | kPoseNoInput;
  const picture::Canvas flagged = render_pose_frame(renderer_, demo, &overlay, 320, 240);
  const picture::Canvas plain = render_pose_frame(renderer_, pose(1, 1, 17), &overlay, 320, 240);
  EXPECT_EQ(differing(flagged, plain, layout.figure), 0u);
  EXPECT_GT(differing(flagged, plain, layout.overlay), 50u);
}

TEST_F(PoseFrame, ANoPosePacketIsAnEmptyPanel) {
  const FrameLayout layout = frame_layout(320, 240);
  const picture::Canvas c = render_pose_frame(renderer_, pose(kNoMotion, kNoMotion, 0), nullptr, 320, 240);
  EXPECT_EQ(ink(c, layout.figure), 0u);
}

TEST_F(PoseFrame, SizesOutsideTheLayoutsLimitsAreRefused) {
  EXPECT_THROW(frame_layout(159, 240), std::invalid_argument);
  EXPECT_THROW(frame_layout(320, 119), std::invalid_argument);
  EXPECT_NO_THROW(frame_layout(160, 120));
}

std::vector<std::string> g_log;
void record(const char* line) noexcept { g_log.emplace_back(line); }

TEST_F(PoseFrame, TheIntakeCountsWhatTheDecoderAndTheTablesRefuseAndPassesTheRest) {
  g_log.clear();
  DisplayIntake intake(renderer_, "udp test", record);
  std::vector<std::uint32_t> passed;
  const auto take = [&](const PosePacket& p) {
    const auto b = bytes_of(p);
    intake.take_datagram(b, "127.0.0.1:9", [&](const PosePacket& q) { passed.push_back(q.sequence); });
  };
  take(pose(0, 0, 1, 0));
  take(pose(0, 0, 2, 2));                                // 1 missing
  take(pose(0, 0, 3, 1));                                // stale
  take(pose(0, 0, tables_.motions[0].actor_frames, 3));  // out of range
  take(pose(9, 0, 0, 4));                                // unknown motion
  take(pose(0, 5, 0, 5));                                // unknown primitive
  take(pose(kNoMotion, kNoMotion, 0, 6));                // no pose: passed
  auto bad = bytes_of(pose(0, 0, 1, 7));
  bad[33] ^= 0x40;
  intake.take_datagram(bad, nullptr, [&](const PosePacket&) { ADD_FAILURE() << "a bad CRC passed"; });
  intake.take_datagram(std::span(bad).first(20), nullptr, [&](const PosePacket&) { ADD_FAILURE() << "short passed"; });
  EXPECT_EQ(passed, (std::vector<std::uint32_t>{0, 2, 6}));
  EXPECT_EQ(intake.counts().accepted, 3u);
  EXPECT_EQ(intake.counts().no_pose, 1u);
  EXPECT_EQ(intake.counts().stale, 1u);
  EXPECT_EQ(intake.counts().rejected_of(PacketVerdict::kFrameOutOfRange), 1u);
  EXPECT_EQ(intake.counts().rejected_of(PacketVerdict::kUnknownMotion), 1u);
  EXPECT_EQ(intake.counts().rejected_of(PacketVerdict::kUnknownPrimitive), 1u);
  EXPECT_EQ(intake.decoder_counters().missing, 1u);
  EXPECT_EQ(intake.bad_total(), 2u);
  char line[512];
  intake.format_counts(line, sizeof line);
  EXPECT_STREQ(line,
               "accepted 3 no_pose 1 stale 1 unknown_motion 1 unknown_primitive 1 out_of_range 1 short 1 long 0 "
               "bad_magic 0 bad_version 0 bad_crc 1 reserved 0 framing 0 gaps 1 moves 0 stale_moves 0 "
               "rejected_moves 0 bad_moves 0 move_gaps 0");
  // One line per kind, naming the link, the sender and what is wrong.
  ASSERT_EQ(g_log.size(), 6u);
  EXPECT_NE(g_log[0].find("udp test from 127.0.0.1:9: packet 1 is not after the newest one"), std::string::npos)
      << g_log[0];
  EXPECT_NE(g_log[1].find("actor frame 80 is beyond motion"), std::string::npos) << g_log[1];
  EXPECT_NE(g_log[2].find("motion 9 is not in the tables (2 motions)"), std::string::npos) << g_log[2];
  EXPECT_NE(g_log[3].find("primitive 5 is not one of motion"), std::string::npos) << g_log[3];
  EXPECT_NE(g_log[4].find("48-byte packet: "), std::string::npos) << g_log[4];
  EXPECT_NE(g_log[5].find("20-byte packet: "), std::string::npos) << g_log[5];
}

TEST_F(PoseFrame, TheStreamIntakeCountsFramingErrorsAndDecodesFramesSplitAnywhere) {
  DisplayIntake intake(renderer_, "serial test", nullptr);
  std::vector<std::uint8_t> stream;
  for (std::uint32_t s = 0; s < 5; ++s) {
    const auto b = bytes_of(pose(0, 0, s, s));
    std::array<std::uint8_t, cobs_max_encoded_size(kPosePacketBytes)> enc{};
    const std::size_t n = cobs_encode(b, enc);
    stream.insert(stream.end(), enc.begin(), enc.begin() + static_cast<std::ptrdiff_t>(n));
    stream.push_back(0);
    if (s == 2) stream.insert(stream.end(), {0x05, 0x11, 0x00});  // a block longer than what follows
  }
  std::vector<std::uint32_t> passed;
  for (std::size_t at = 0; at < stream.size(); at += 7) {
    intake.take_stream(std::span(stream).subspan(at, std::min<std::size_t>(7, stream.size() - at)),
                       [&](const PosePacket& q) { passed.push_back(q.sequence); });
  }
  EXPECT_EQ(passed, (std::vector<std::uint32_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(intake.decoder_counters().framing_errors, 1u);
  EXPECT_EQ(intake.bad_total(), 1u);
}

// Move events through the intake: a valid one is passed on (never as a pose to draw)
// and becomes the overlay's last move; stale, unknown and corrupted ones are counted,
// the corrupted among the bad packets, with the summary's move figures.
TEST_F(PoseFrame, TheIntakePassesMoveEventsForTheOverlayAndCountsBadOnes) {
  g_log.clear();
  DisplayIntake intake(renderer_, "udp test", record);
  std::vector<std::uint32_t> poses, events;
  std::vector<MoveEventPacket> shown;
  const auto take = [&](std::span<const std::uint8_t> bytes) {
    intake.take_datagram(
        bytes, "127.0.0.1:9", [&](const PosePacket& q) { poses.push_back(q.sequence); },
        [&](const MoveEventPacket& e) {
          events.push_back(e.sequence);
          shown.push_back(e);
        });
  };
  take(bytes_of(pose(0, 0, 1, 0)));
  take(event_bytes(0, 1, 0));
  take(event_bytes(1, kWholeMotion, 1));
  take(event_bytes(1, kWholeMotion, 1));  // repeated: stale
  take(event_bytes(9, 0, 2));             // unknown motion
  take(event_bytes(0, 7, 3));             // unknown primitive
  auto corrupted = event_bytes(0, 0, 4);
  corrupted[20] ^= 0x10;  // the peak speed's bytes: bad CRC
  take(corrupted);
  take(std::span<const std::uint8_t>(corrupted).first(30));  // short, yet "KMOV"
  take(bytes_of(pose(0, 0, 2, 1)));
  EXPECT_EQ(poses, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(events, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(intake.counts().moves, 2u);
  EXPECT_EQ(intake.counts().stale_moves, 1u);
  EXPECT_EQ(intake.counts().rejected_moves, 2u);
  EXPECT_EQ(intake.counts().accepted, 2u);
  EXPECT_EQ(intake.decoder_counters().rejected_event_of(MoveEventDecodeError::kBadCrc), 1u);
  EXPECT_EQ(intake.decoder_counters().rejected_event_of(MoveEventDecodeError::kShort), 1u);
  EXPECT_EQ(intake.decoder_counters().rejected_total(), 0u) << "an event is no bad pose packet";
  EXPECT_EQ(intake.bad_total(), 2u);
  char line[512];
  intake.format_counts(line, sizeof line);
  EXPECT_NE(std::string(line).find(" gaps 0 moves 2 stale_moves 1 rejected_moves 2 bad_moves 2 move_gaps 0"),
            std::string::npos)
      << line;  // the unknown ones decode (sequences 2, 3): no gap; the corrupted one is no sequence
  // Each fault said once: stale, unknown (one line for both), bad CRC, short.
  ASSERT_EQ(g_log.size(), 4u);
  EXPECT_NE(g_log[0].find("move event 1 is not after the newest one"), std::string::npos) << g_log[0];
  EXPECT_NE(g_log[1].find("move event 2: motion 9 primitive 0 is not in the tables"), std::string::npos) << g_log[1];
  EXPECT_NE(g_log[2].find("56-byte move event: "), std::string::npos) << g_log[2];
  EXPECT_NE(g_log[3].find("30-byte move event: "), std::string::npos) << g_log[3];

  // The overlay text of the two shown.
  char text[96];
  format_last_move(tables_, shown[0], text, sizeof text);
  EXPECT_EQ(std::string(text),
            tables_.motions[0].name + "/" + tables_.motions[0].primitives[1].name + " quality 0.87 peak 2.3 m/s");
  format_last_move(tables_, shown[1], text, sizeof text);
  EXPECT_EQ(std::string(text), tables_.motions[1].name + " (whole motion) quality 0.87 peak 2.3 m/s");
  char tiny[8];
  format_last_move(tables_, shown[1], tiny, sizeof tiny);
  EXPECT_EQ(std::string(tiny).size(), 7u);  // truncated, terminated

  // In the picture the last move changes the overlay band only.
  OverlayState before, after;
  std::snprintf(after.last_move, sizeof after.last_move, "%s", text);
  const FrameLayout layout = frame_layout(320, 240);
  const picture::Canvas a = render_pose_frame(renderer_, pose(0, 0, 3), &before, 320, 240);
  const picture::Canvas b = render_pose_frame(renderer_, pose(0, 0, 3), &after, 320, 240);
  EXPECT_GT(differing(a, b, layout.overlay), 20u);
  EXPECT_EQ(differing(a, b, layout.figure), 0u);
}

TEST_F(PoseFrame, TheStreamIntakePassesMoveEventsAndCountsCorruptedOnes) {
  DisplayIntake intake(renderer_, "serial test", nullptr);
  std::vector<std::uint8_t> stream;
  const auto frame = [&](std::span<const std::uint8_t> b) {
    std::array<std::uint8_t, cobs_max_encoded_size(kMoveEventPacketBytes)> enc{};
    const std::size_t n = cobs_encode(b, enc);
    stream.insert(stream.end(), enc.begin(), enc.begin() + static_cast<std::ptrdiff_t>(n));
    stream.push_back(0);
  };
  frame(bytes_of(pose(0, 0, 1, 0)));
  frame(event_bytes(0, 0, 0));
  frame(bytes_of(pose(0, 0, 2, 1)));
  auto corrupted = event_bytes(0, 1, 1);
  corrupted[50] ^= 0x01;  // the quality's bytes: bad CRC
  frame(corrupted);
  frame(event_bytes(1, 0, 2));
  std::vector<std::uint32_t> poses, events;
  for (std::size_t at = 0; at < stream.size(); at += 5) {
    intake.take_stream(
        std::span(stream).subspan(at, std::min<std::size_t>(5, stream.size() - at)),
        [&](const PosePacket& q) { poses.push_back(q.sequence); },
        [&](const MoveEventPacket& e) { events.push_back(e.sequence); });
  }
  EXPECT_EQ(poses, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(events, (std::vector<std::uint32_t>{0, 2}));
  EXPECT_EQ(intake.counts().moves, 2u);
  EXPECT_EQ(intake.decoder_counters().rejected_event_of(MoveEventDecodeError::kBadCrc), 1u);
  EXPECT_EQ(intake.decoder_counters().missing_events, 1u);
  EXPECT_EQ(intake.bad_total(), 1u);
}

TEST(PoseFrameAllocations, TheCounterSeesADeliberateNewAndMalloc) { test::expect_deliberate_allocations_counted(); }

// Per packet, after the first: no allocation in the intake or the drawing (the canvas
// and the scratch pose are reused; FreeType rendered the overlay's glyphs once, on the
// first packet, and the text renderer keeps them: 2136 C allocations over these 20
// packets before it did).
TEST_F(PoseFrame, TakingAndDrawingAPacketMakesNoAllocationAfterTheFirst) {
  DisplayIntake intake(renderer_, "udp test", nullptr);
  picture::Canvas canvas(320, 240);
  OverlayState overlay;
  std::size_t drawn = 0;
  const auto draw = [&](const PosePacket& p) { drawn += renderer_.render(p, &overlay, canvas) ? 1 : 0; };
  std::vector<std::array<std::uint8_t, kPosePacketBytes>> packets;
  for (std::uint32_t s = 0; s < 20; ++s) packets.push_back(bytes_of(pose(s % 2, 1, (s * 13) % 80, s)));
  packets.push_back(bytes_of(pose(0, 0, 500, 20)));  // rejected: logged nowhere, counted
  intake.take_datagram(packets[0], "127.0.0.1:9", draw);
  AllocationCounts allocations;
  {
    const AllocationCountScope counting;
    for (std::size_t k = 1; k < packets.size(); ++k) intake.take_datagram(packets[k], "127.0.0.1:9", draw);
    allocations = counting.counts();
  }
  std::printf("[ measured ] 20 packets taken and drawn: %llu operator new, %llu malloc family%s\n",
              static_cast<unsigned long long>(allocations.operator_new),
              static_cast<unsigned long long>(allocations.malloc_family),
              malloc_counted() ? "" : " (not counted: sanitizer build)");
  EXPECT_EQ(allocations.operator_new, 0u);
  EXPECT_EQ(allocations.malloc_family, 0u);
  EXPECT_EQ(drawn, 20u);
}

// The picture module's pose_into (added for the display): the same body as pose(),
// written into one reused StickBody.
TEST_F(PoseFrame, PoseIntoGivesThePoseOfEachFrameInOneReusedBody) {
  const picture::StickModel model = picture::StickModel::for_actor(tables_);
  picture::StickBody body;
  for (const std::size_t f : {0u, 33u, 79u, 5u}) {
    model.pose_into(tables_.motions[1].actor_positions.data() + f * tables_.actor_markers.size() * 3, body);
    const picture::StickBody fresh = picture::actor_pose(tables_, model, 1, f);
    EXPECT_EQ(body.joints, fresh.joints) << "frame " << f;
    EXPECT_EQ(body.markers, fresh.markers) << "frame " << f;
    EXPECT_EQ(body.bones, fresh.bones);
    EXPECT_EQ(body.head, fresh.head);
  }
}

}  // namespace
}  // namespace kata::display
