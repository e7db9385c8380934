// `kata record` (and `kata run`) on a live NatNet stream, as a user runs them (child
// processes), against the server made of the real Motive 2.1 packets
// (tests/hal/natnet/natnet_test_server, a thread here): multicast on the loopback
// interface at the capture's 120 Hz. The data port is Motive's 1511: these tests hold
// the resource lock natnet_data_port.
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "engine/core/resample.hpp"
#include "engine/io/read_recording.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "engine/tables/tables.hpp"
#include "platform/linux/atomic_file.hpp"
#include "tests/engine/runtime/step_tables.hpp"
#include "tests/hal/natnet/natnet_test_server.hpp"
#include "tests/support/mocap_data.hpp"
#include "tests/tools/kata_command.hpp"
#include "tests/tools/pose_receivers.hpp"

namespace kata {
namespace {

using test::CommandResult;
using test::kata;

class KataNatNet : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::is_directory(test::natnet_dir())) {
      FAIL() << "the real NatNet packets are not at '" << test::natnet_dir()
             << "': set KATA_NATNET_DIR to the folder of ../shared/data/natnet";
    }
    dir_ = test::process_temp_dir("kata-natnet");
  }
  // Tables of five user markers U0..U4 (synthetic), and the marker map that names the
  // capture's RaceQuad:Marker1..5 for them.
  std::string write_five_marker_tables() const {
    test::StepTablesShape shape;
    shape.markers = 5;
    shape.variables = 3;
    const std::string tables = dir_ + "/five.tables";
    write_file_atomically(tables, encode_tables(test::step_tables(shape)));
    return tables;
  }
  std::string write_racequad_map() const {
    const std::string map = dir_ + "/racequad.toml";
    std::ofstream out(map);
    for (int m = 0; m < 5; ++m) out << "U" << m << " = \"RaceQuad:Marker" << m + 1 << "\"\n";
    return map;
  }
  std::string spec(const test::NatNetTestServer& server) const {
    return "--source natnet:127.0.0.1:" + std::to_string(server.command_port()) + " --natnet-local 127.0.0.1";
  }
  std::string dir_;
};

// The capture's labelled markers 1-5 of the rigid body RaceQuad, metres Y up.
constexpr float kMarkers[5][3] = {{0.1272162f, 1.5050275f, -0.8858284f},
                                  {0.2089852f, 1.4832807f, -0.7121866f},
                                  {-0.0457416f, 1.4310429f, -0.8313022f},
                                  {0.1813383f, 1.4358338f, -0.6535943f},
                                  {0.3213989f, 1.4146513f, -0.7529538f}};

void expect_the_capture(const Recording& recording) {
  ASSERT_EQ(recording.layout().labels,
            (std::vector<std::string>{"RaceQuad:Marker1", "RaceQuad:Marker2", "RaceQuad:Marker3", "RaceQuad:Marker4",
                                      "RaceQuad:Marker5"}));
  for (std::size_t f = 0; f < recording.frame_count(); f += 37) {
    for (std::size_t m = 0; m < 5; ++m) {
      ASSERT_TRUE(recording.valid(f, m)) << f << " " << m;
      // mm, Z up: (x, y, z) in metres Y up is (1000 x, -1000 z, 1000 y).
      const Vec3f p = recording.position(f, m);
      EXPECT_NEAR(p.x(), 1000.0 * kMarkers[m][0], 0.01) << f << " " << m;
      EXPECT_NEAR(p.y(), -1000.0 * kMarkers[m][2], 0.01) << f << " " << m;
      EXPECT_NEAR(p.z(), 1000.0 * kMarkers[m][1], 0.01) << f << " " << m;
    }
  }
}

TEST_F(KataNatNet, RecordWritesEveryFrameOfSixSecondsWithTheAssetsMarkers) {
  test::NatNetTestServer server({.packets_dir = test::natnet_dir()});
  const std::string out = dir_ + "/rec.trc";
  const CommandResult run = kata("record " + spec(server) + " --duration 6 -o " + out);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("bad input 0, disconnects 0"), std::string::npos) << run.out;
  std::printf("%s", run.out.c_str());  // the figures, for docs/sources.md
  const Recording recording = read_recording(out);
  EXPECT_NEAR(recording.rate_hz(), 120.0, 0.01);  // the server's rate, from its timestamps
  // 6 s at 120 Hz: every frame, but for the edges of the window.
  EXPECT_NEAR(static_cast<double>(recording.frame_count()), 720.0, 4.0) << run.out;
  expect_the_capture(recording);
}

TEST_F(KataNatNet, RecordToC3dReadsBackThroughKatasReader) {
  test::NatNetTestServer server({.packets_dir = test::natnet_dir(), .unicast = true});
  const std::string out = dir_ + "/rec.c3d";
  const CommandResult run = kata("record " + spec(server) + " --frames 240 -o " + out);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const Recording recording = read_recording(out);
  EXPECT_EQ(recording.frame_count(), 240u);
  EXPECT_NEAR(recording.rate_hz(), 120.0, 0.01);
  expect_the_capture(recording);
}

// kata run on the real packets' stream: tables of five markers (generated, U0..U4)
// mapped onto the rigid body's markers with --marker-map.
TEST_F(KataNatNet, RunReadsTheRealStreamThroughAMarkerMap) {
  const std::string tables = write_five_marker_tables();
  const std::string map = write_racequad_map();
  test::NatNetTestServer server({.packets_dir = test::natnet_dir()});
  test::UdpPoseReceiver receiver;
  const CommandResult run =
      kata("run --tables " + tables + " " + spec(server) + " --marker-map " + map +
           " --sink udp:127.0.0.1:" + std::to_string(receiver.port()) + " --rate 30 --frames 60 --stats 0");
  const std::vector<PosePacket> packets = receiver.finish();
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("frames in "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("stepped 60 | packets out 60 of 60 periods (no input 0)"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("bad input 0 disconnects 0"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("allocations after start: 0\n"), std::string::npos) << run.out;
  ASSERT_EQ(packets.size(), 60u);
  // Without the map the tables' markers are nowhere in the stream: refused, naming them.
  const CommandResult unmapped =
      kata("run --tables " + tables + " " + spec(server) + " --sink udp:127.0.0.1:9 --rate 30 --frames 10");
  EXPECT_EQ(unmapped.exit_code, 1) << unmapped.out;
  EXPECT_NE(unmapped.out.find("marker 'U0' (wanted by the tables) is not among its 5 markers: RaceQuad:Marker1"),
            std::string::npos)
      << unmapped.out;
}

TEST_F(KataNatNet, RunWaitsForAServerThatAnswersLateAndThenTakesItsFrames) {
  // A kiosk switched on before Motive streams: kata runs, says it waits (and the status
  // line), sends no-input packets at its rate, and takes the server when it answers.
  const std::string tables = write_five_marker_tables();
  const std::string map = write_racequad_map();
  test::NatNetTestServer server({.packets_dir = test::natnet_dir()});
  server.set_paused(true);  // silent: no answer, no frame
  test::UdpPoseReceiver receiver;
  CommandResult run;
  std::thread runner([&] {
    run = kata("run --tables " + tables + " " + spec(server) + " --marker-map " + map + " --sink udp:127.0.0.1:" +
               std::to_string(receiver.port()) + " --rate 30 --frames 60 --stats 0.5 --status stderr");
  });
  // Idle packets while the server is silent (the start-up's own handshake takes 3 s).
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (receiver.pose_packets() < 30 && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_GE(receiver.pose_packets(), 30u);
  EXPECT_EQ(receiver.new_frame_packets(), 0u);
  server.set_paused(false);
  runner.join();
  receiver.finish();
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::printf("%s", run.out.c_str());
  EXPECT_NE(run.out.find("kata: waiting for the NatNet server (natnet:127.0.0.1:"), std::string::npos) << run.out;
  EXPECT_NE(
      run.out.find("| source waiting for the NatNet server 127.0.0.1:" + std::to_string(server.command_port()) + " |"),
      std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("answered: its frames are taken from now on"), std::string::npos) << run.out;
  EXPECT_EQ(test::final_stats_figure(run.out, "stepped"), 60) << run.out;
  // The frame path's threads allocate nothing; the thread that opened the server did.
  // (Under a sanitizer the line also says that only operator new is counted.)
  const auto allocations = run.out.find("allocations after start: 0 ");
  ASSERT_NE(allocations, std::string::npos) << run.out;
  EXPECT_NE(run.out.find("(the frame path's threads; not counted, allocating by design: the thread that waits for the "
                         "NatNet server)",
                         allocations),
            std::string::npos)
      << run.out;
}

TEST_F(KataNatNet, RecordSaysWhatIsMissing) {
  const CommandResult endless = kata("record --source natnet:127.0.0.1 -o " + dir_ + "/x.trc");
  EXPECT_EQ(endless.exit_code, 2) << endless.out;  // a usage error
  EXPECT_NE(endless.out.find("give --frames or --duration-s"), std::string::npos) << endless.out;
  const CommandResult nobody = kata("record --source natnet:127.0.0.1:9 --frames 5 -o " + dir_ + "/x.trc");
  EXPECT_EQ(nobody.exit_code, 1) << nobody.out;
  EXPECT_NE(nobody.out.find("no NAT_SERVERINFO answer"), std::string::npos) << nobody.out;
  const CommandResult kmrk = kata("record --source udp:0 --frames 5 -o " + dir_ + "/x.trc");
  EXPECT_EQ(kmrk.exit_code, 1) << kmrk.out;
  EXPECT_NE(kmrk.out.find("KMRK datagrams carry no labels"), std::string::npos) << kmrk.out;
  const CommandResult bad_kind = kata("record --source tcp:1 --frames 5 -o " + dir_ + "/x.trc");
  EXPECT_EQ(bad_kind.exit_code, 2) << bad_kind.out;
  EXPECT_NE(bad_kind.out.find("natnet:SERVER[:COMMAND_PORT]"), std::string::npos) << bad_kind.out;
}

class KataNatNetRun : public test::RealData {};

// The kick tables (HDM05: actor bd, user bk) played by a third person's take (dg), once
// from a NatNet stream that `kata send` makes of the file, once from the file itself.
TEST_F(KataNatNetRun, RunOnAStreamFromKataSendGivesThePacketsOfTheReplayedFile) {
  const std::string dir = test::process_temp_dir("kata-natnet-run");
  const std::string kick = path("asfamc/hdm05_kickLFront");
  ASSERT_EQ(test::train_kick_tables(dir, kick).exit_code, 0);
  const std::string tables = dir + "/kick.tables";
  const std::string take = kick + "/HDM_dg_kickLFront1Reps_013_120.amc --skeleton " + kick + "/HDM_dg.asf";
  constexpr std::size_t kFrames = 300;

  const std::uint16_t command_port = test::free_udp_port();
  test::CommandResult sent;
  std::thread sender([&] {
    sent = kata("send --from " + take + " --format natnet --to udp:127.0.0.1:" + std::to_string(command_port) +
                " --rate 30 --loop --natnet-local 127.0.0.1 --wait-for-client --duration-s 15");
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  test::UdpPoseReceiver live_receiver;
  const CommandResult live =
      kata("run --tables " + tables + " --source natnet:127.0.0.1:" + std::to_string(command_port) +
           " --natnet-local 127.0.0.1 --sink udp:127.0.0.1:" + std::to_string(live_receiver.port()) +
           " --rate 30 --frames " + std::to_string(kFrames) + " --stats 0");
  const std::vector<PosePacket> streamed = live_receiver.finish();
  sender.join();
  ASSERT_EQ(live.exit_code, 0) << live.out;
  EXPECT_EQ(sent.exit_code, 0) << sent.out;
  std::printf("%s", live.out.c_str());
  EXPECT_NE(live.out.find("allocations after start: 0\n"), std::string::npos) << live.out;
  EXPECT_NE(live.out.find("bad input 0 disconnects 0"), std::string::npos) << live.out;

  test::UdpPoseReceiver replay_receiver;
  const CommandResult replay = kata("run --tables " + tables + " --source replay:" + take +
                                    " --replay-pace loop --replay-loop --rate 300 --frames " + std::to_string(kFrames) +
                                    " --sink udp:127.0.0.1:" + std::to_string(replay_receiver.port()));
  ASSERT_EQ(replay.exit_code, 0) << replay.out;
  const std::vector<PosePacket> replayed = replay_receiver.finish();
  ASSERT_EQ(replayed.size(), kFrames);

  // A packet every period, in order.
  ASSERT_GE(streamed.size(), kFrames);
  for (std::size_t i = 0; i < streamed.size(); ++i) ASSERT_EQ(streamed[i].sequence, i);
  // The stream joined the file somewhere (the source reads a few frames to learn the
  // rate): the offset where the decisions agree best, over the second half of both.
  const std::size_t period = 90;  // the take at 30 Hz
  std::size_t best = 0, best_offset = 0, compared = 0;
  for (std::size_t offset = 0; offset < period; ++offset) {
    std::size_t same = 0, n = 0;
    for (std::size_t i = kFrames / 2; i < kFrames; ++i) {
      const PosePacket& a = streamed[i];
      // The replay's second pass through the file (its state past the first start).
      const PosePacket& b = replayed[period + (i + offset) % period];
      ++n;
      same +=
          a.flags == b.flags && a.motion == b.motion && a.primitive == b.primitive && a.actor_frame == b.actor_frame;
    }
    if (same > best) {
      best = same;
      best_offset = offset;
      compared = n;
    }
  }
  std::printf("stream vs replay: %zu of %zu packets the same at offset %zu\n", best, compared, best_offset);
  ASSERT_GT(compared, 50u);
  EXPECT_GE(static_cast<double>(best), 0.9 * static_cast<double>(compared));
}

// The KMRK path of kata send, read back by kata record: the tables' user markers of
// the file at 30 Hz, frame for frame.
TEST_F(KataNatNetRun, SendAsKmrkIsRecordedFrameForFrame) {
  const std::string dir = test::process_temp_dir("kata-kmrk-send");
  const std::string kick = path("asfamc/hdm05_kickLFront");
  ASSERT_EQ(test::train_kick_tables(dir, kick).exit_code, 0);
  const std::string tables = dir + "/kick.tables";
  const std::string amc = kick + "/HDM_dg_kickLFront1Reps_013_120.amc", asf = kick + "/HDM_dg.asf";
  const std::uint16_t port = test::free_udp_port();
  test::CommandResult recorded;
  std::thread recorder([&] {
    recorded = kata("record --source udp:" + std::to_string(port) + " --tables " + tables +
                    " --rate 30 --frames 90 --duration-s 20 -o " + dir + "/kmrk.trc");
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const CommandResult sent = kata("send --from " + amc + " --skeleton " + asf + " --format kmrk --tables " + tables +
                                  " --rate 30 --to udp:127.0.0.1:" + std::to_string(port));
  recorder.join();
  ASSERT_EQ(sent.exit_code, 0) << sent.out;
  ASSERT_EQ(recorded.exit_code, 0) << recorded.out;
  const Recording got = read_recording(dir + "/kmrk.trc");
  ReadOptions read;
  read.skeleton = asf;
  const Tables t = read_tables(tables);
  const Recording want = resample(select_markers(read_recording(amc, read), t.user_markers), 30.0);
  ASSERT_EQ(got.frame_count(), want.frame_count());
  ASSERT_EQ(got.layout().labels, t.user_markers);
  for (std::size_t f = 0; f < want.frame_count(); ++f) {
    for (std::size_t m = 0; m < want.marker_count(); ++m) {
      ASSERT_EQ(got.valid(f, m), want.valid(f, m)) << f << " " << m;
      if (want.valid(f, m)) {
        EXPECT_LT((got.position(f, m) - want.position(f, m)).norm(), 0.01) << f << " " << m;
      }
    }
  }
  // The NatNet server's options mean nothing to a KMRK stream: refused, not ignored.
  for (const char* natnet_only : {"--wait-for-client", "--natnet-unicast", "--natnet-group 239.1.2.3"}) {
    const CommandResult refused = kata("send --from " + amc + " --skeleton " + asf + " --format kmrk --tables " +
                                       tables + " --to udp:127.0.0.1:" + std::to_string(port) + " " + natnet_only);
    EXPECT_EQ(refused.exit_code, 2) << natnet_only << "\n" << refused.out;
    const std::string option = std::string(natnet_only).substr(0, std::string(natnet_only).find(' '));
    EXPECT_NE(refused.out.find(option + " belongs to --format natnet"), std::string::npos) << refused.out;
  }
}

}  // namespace
}  // namespace kata
