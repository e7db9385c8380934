// `kata run` end to end, as a user runs it (a child process) on real data and real
// links: a replayed real recording -> kata run -> UDP on loopback, and -> a pty pair
// (raw at both ends); a receiver here decodes every packet (CRC checked by the
// decoder), checks the sequence numbers and compares the actor frames with what
// `kata eval --out` computes offline from the same file, and with the same frame step
// run here over the looped frames. And: malformed KMRK datagrams on a UDP source are
// counted while the loop keeps its rate; bad specs give one-line errors.
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/resample.hpp"
#include "engine/io/read_recording.hpp"
#include "engine/protocol/marker_datagram.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "engine/protocol/pose_stream.hpp"
#include "engine/runtime/frame_step.hpp"
#include "engine/tables/tables.hpp"
#include "tests/support/mocap_data.hpp"
#include "tests/tools/kata_command.hpp"
#include "tests/tools/pose_receivers.hpp"
#include "tests/tools/replayed_poses.hpp"

namespace kata {
namespace {

constexpr std::size_t kPackets = 3000;

using test::CommandResult;
using test::kata;

std::string temp_dir() { return test::process_temp_dir("kata-run"); }

// The kick tables (HDM05: actor bd, user bk), trained once per test binary.
class KataRun : public test::RealData {
 protected:
  static std::string tables_path_;

  void SetUp() override {
    test::RealData::SetUp();
    if (!tables_path_.empty()) return;
    const std::string dir = temp_dir();
    const std::string kick = path("asfamc/hdm05_kickLFront");
    const CommandResult run = test::train_kick_tables(dir, kick);
    ASSERT_EQ(run.exit_code, 0) << run.out;
    tables_path_ = dir + "/kick.tables";
  }

  // The replayed input: CMU 135_04 (front kicks by another subject, 11 s), a real AMC.
  std::string input() const { return path("asfamc/cmu135/135_04.amc"); }
  std::string skeleton() const { return path("asfamc/cmu135/135.asf"); }

  // What the frame step makes of the file played `count` frames long, looping, the
  // frames prepared as kata eval prepares them (user markers by label, tables' rate).
  std::vector<PoseOutput> offline(std::size_t count) const {
    return test::replayed_poses(tables_path_, input(), skeleton(), count);
  }

  // `kata eval --out` over the same file: (flags, actor frame or -1) per row.
  std::vector<std::pair<int, long>> eval_rows() const {
    const std::string csv = temp_dir() + "/eval.csv";
    const CommandResult run =
        kata("eval --tables " + tables_path_ + " --input " + input() + " --skeleton " + skeleton() + " --out " + csv);
    EXPECT_EQ(run.exit_code, 0) << run.out;
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line.rfind("frame,motion,primitive,actor_frame,estimate,score,flags", 0), 0u) << line;
    std::vector<std::pair<int, long>> rows;
    while (std::getline(in, line)) {
      std::vector<std::string> fields;
      std::stringstream ss(line);
      std::string field;
      while (std::getline(ss, field, ',')) fields.push_back(field);
      if (fields.size() < 7) {
        ADD_FAILURE() << "short eval row: " << line;
        break;
      }
      rows.emplace_back(std::stoi(fields[6]), fields[3].empty() ? -1L : std::stol(fields[3]));
    }
    return rows;
  }

  // Checks a run's packets: 3000, no gap, and the decisions of eval and of the offline step.
  void check_packets(const std::vector<PosePacket>& packets) const {
    ASSERT_EQ(packets.size(), kPackets);
    for (std::size_t i = 0; i < packets.size(); ++i) {
      ASSERT_EQ(packets[i].sequence, i) << "sequence gap or reordering at packet " << i;
      EXPECT_EQ(packets[i].flags & kPoseNoInput, 0) << "packet " << i;
      EXPECT_GE(packets[i].send_time_ns, packets[i].capture_time_ns) << "packet " << i;
      if (i > 0) {
        EXPECT_GT(packets[i].capture_time_ns, packets[i - 1].capture_time_ns) << "packet " << i;
      }
    }
    const std::vector<std::pair<int, long>> eval = eval_rows();
    ASSERT_GT(eval.size(), 300u);
    ASSERT_LT(eval.size(), kPackets);  // the file loops within the run
    std::size_t valid = 0;
    for (std::size_t i = 0; i < eval.size(); ++i) {
      EXPECT_EQ(packets[i].flags, eval[i].first) << "frame " << i;
      if ((packets[i].flags & kPoseValid) != 0) {
        ++valid;
        EXPECT_EQ(static_cast<long>(packets[i].actor_frame), eval[i].second) << "frame " << i;
      }
    }
    EXPECT_GT(valid, eval.size() / 2);  // the comparison is about real decisions
    // Past the first pass the frame step carries its history across the loop; the
    // same step here, over the same looped frames, decides the same.
    const std::vector<PoseOutput> expected = offline(kPackets);
    for (std::size_t i = 0; i < kPackets; ++i) {
      EXPECT_EQ(packets[i].flags, expected[i].flags) << "frame " << i;
      EXPECT_EQ(packets[i].motion, expected[i].motion) << "frame " << i;
      EXPECT_EQ(packets[i].primitive, expected[i].primitive) << "frame " << i;
      EXPECT_EQ(packets[i].actor_frame, expected[i].actor_frame) << "frame " << i;
      EXPECT_EQ(packets[i].estimate, expected[i].estimate) << "frame " << i;
    }
  }

  std::string replay_arguments() const {
    // At 300 Hz with the loop pulling one frame per period: 3000 packets in 10 s.
    return "run --tables " + tables_path_ + " --source replay:" + input() + " --skeleton " + skeleton() +
           " --replay-pace loop --replay-loop --rate 300 --frames " + std::to_string(kPackets) + " --stats 2";
  }
};
std::string KataRun::tables_path_;

using UdpReceiver = test::UdpPoseReceiver;

TEST_F(KataRun, ReplayOfARealRecordingToUdpGives3000PacketsWithoutGapsAndEvalsActorFrames) {
  UdpReceiver receiver;
  const CommandResult run = kata(replay_arguments() + " --sink udp:127.0.0.1:" + std::to_string(receiver.port()));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const std::vector<PosePacket> packets = receiver.finish();
  EXPECT_EQ(receiver.counters().rejected_total(), 0u);  // every datagram decoded, CRC right
  EXPECT_EQ(receiver.counters().missing, 0u);
  EXPECT_EQ(test::final_stats_figure(run.out, "packets out"), static_cast<long long>(kPackets)) << run.out;
  EXPECT_EQ(test::final_stats_figure(run.out, "packet queue"), 0) << run.out;
  EXPECT_NE(run.out.find("real-time:"), std::string::npos) << run.out;  // what RT was granted, said once
  // The step's work on these tables, measured before the loop started (step_work.hpp).
  EXPECT_NE(run.out.find("kata run: the frame step, measured on the tables' poses: median "), std::string::npos)
      << run.out;
  check_packets(packets);
  std::printf("%s", run.out.c_str());  // the stats lines and latencies, for the log
}

using PtyReceiver = test::PtyPoseReceiver;

TEST_F(KataRun, TheSameOverSerialThroughAPtyPair) {
  PtyReceiver receiver;
  const CommandResult run = kata(replay_arguments() + " --sink serial:" + receiver.slave_path() + "@921600");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const std::vector<PosePacket> packets = receiver.finish();
  EXPECT_EQ(receiver.counters().framing_errors, 0u);
  EXPECT_EQ(receiver.counters().rejected_total(), 0u);
  EXPECT_EQ(receiver.counters().missing, 0u);
  EXPECT_EQ(test::final_stats_figure(run.out, "packets out"), static_cast<long long>(kPackets)) << run.out;
  check_packets(packets);
}

TEST_F(KataRun, MalformedDatagramsOnAUdpSourceAreCountedWhileTheLoopKeepsItsRate) {
  const Tables tables = read_tables(tables_path_);
  ReadOptions read;
  read.skeleton = skeleton();
  Recording rec = select_markers(read_recording(input(), read), tables.user_markers);
  rec = resample(rec, tables.rate_hz);

  // The source's port: one the system has free now (kata binds it a moment later).
  const int source_port = test::free_udp_port();

  UdpReceiver receiver;
  // 100 good frames are stepped, then the run ends (--frames); at 30 Hz with good
  // frames sent at 30 Hz and garbage in between.
  CommandResult run;
  std::atomic<bool> exited{false};
  std::thread child([&] {
    run = kata("run --tables " + tables_path_ + " --source udp:127.0.0.1:" + std::to_string(source_port) +
               " --sink udp:127.0.0.1:" + std::to_string(receiver.port()) + " --rate 30 --frames 100 --stats 1");
    exited.store(true);
  });
  int sender = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};  // kata's source
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(source_port));
  std::array<std::uint8_t, kMarkerDatagramMaxBytes> good{};
  std::size_t bad_sent = 0;
  const auto start = std::chrono::steady_clock::now();
  for (std::uint32_t i = 0; i < 400 && std::chrono::steady_clock::now() - start < std::chrono::seconds(20); ++i) {
    const Frame frame = rec.frame(i % rec.frame_count());
    const std::size_t size = encode_marker_datagram(frame, 0, i, 0, good);
    if (size == 0) {
      ADD_FAILURE() << "frame " << i << " does not encode";
      break;
    }
    ::sendto(sender, good.data(), size, 0, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    if (i >= 30) {  // kata is certainly listening by now: everything sent counts
      std::vector<std::uint8_t> bad(good.begin(), good.begin() + static_cast<long>(size));
      switch (i % 4) {
        case 0: bad.resize(10); break;         // short
        case 1: bad[0] = 'X'; break;           // wrong magic
        case 2: bad[size - 1] ^= 0xFF; break;  // wrong CRC
        case 3:
          bad[6] = 0xFF;
          bad[7] = 0x7F;
          break;  // absurd marker count
      }
      ::sendto(sender, bad.data(), bad.size(), 0, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
      ++bad_sent;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(33));
    if (exited.load()) break;
  }
  child.join();
  ::close(sender);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const std::vector<PosePacket> packets = receiver.finish();
  const long long bad_counted = test::final_stats_figure(run.out, "bad input");
  // Everything after the first 30 good frames was garbage-interleaved; the run ended
  // after 100 stepped frames, so the bad datagrams it saw are those up to then.
  EXPECT_GE(bad_counted, 60) << run.out;
  EXPECT_LE(bad_counted, static_cast<long long>(bad_sent)) << run.out;
  // The loop kept its rate: one packet per period, sequences without a gap, and every
  // 30 Hz period the packets' send times span is either a packet or a period the loop
  // counted as skipped (an overrun). Wall-clock time is only compared through the
  // loop's own accounting: this machine's scheduler stalls threads for milliseconds,
  // and a late loop skips and counts rather than bursting.
  ASSERT_GE(packets.size(), 100u);  // 100 stepped frames, plus any period a frame missed
  for (std::size_t i = 0; i < packets.size(); ++i) ASSERT_EQ(packets[i].sequence, i);
  const double span_s = static_cast<double>(packets.back().send_time_ns - packets.front().send_time_ns) * 1e-9;
  const double periods = span_s * 30.0;
  const long long overruns = test::final_stats_figure(run.out, "overruns");
  EXPECT_NEAR(periods, static_cast<double>(packets.size() - 1 + static_cast<std::size_t>(overruns)),
              2.0 + 0.02 * periods)
      << run.out;
  std::printf("%zu packets over %.2f periods of 30 Hz, %lld counted overruns\n", packets.size(), periods, overruns);
  EXPECT_NE(run.out.find("bad"), std::string::npos);  // logged (once per kind) by the source
  std::printf("%s", run.out.c_str());
}

TEST_F(KataRun, BadSpecsAndInputsGiveOneLineErrors) {
  struct Case {
    std::string arguments;
    std::string says;
    // Found in the spec itself, so `--check-config` (which opens nothing) refuses it
    // too, with the same words: what the check passes, the run opens.
    bool in_the_spec = true;
  };
  const std::string t = "run --tables " + tables_path_;
  const std::string replay = " --source replay:" + input() + " --skeleton " + skeleton();
  const std::vector<Case> cases{
      {t + " --source nope:1 --sink udp:127.0.0.1:9", "--source: 'nope:1': expected replay:FILE"},
      {t + replay + " --sink tcp:1", "--sink: 'tcp:1': expected udp:HOST:PORT"},
      {t + " --source udp:notaport --sink udp:127.0.0.1:9", "notaport"},
      {t + " --source replay:/nonexistent.c3d --sink udp:127.0.0.1:9", "/nonexistent.c3d", false},
      {t + " --source replay:" + path("c3d/cmu_135_02.c3d") + " --sink udp:127.0.0.1:9", "is not in the recording",
       false},
      {t + replay + " --sink serial:/dev/null@1234", "baud rate 1234 is not supported"},
      {t + replay + " --sink serial:", "serial:DEVICE[@BAUD]: no device given"},
      {t + " --source udp:0 --replay-loop --sink udp:127.0.0.1:9", "apply to --source replay:FILE only"},
      {t + " --source reactor:zz --sink udp:127.0.0.1:9", "USB id 'zz'"},
      {t + " --source natnet: --sink udp:127.0.0.1:9", "natnet:SERVER[:COMMAND_PORT]: no server given"},
      {t + replay + " --sink udp:127.0.0.1:9 --gpio nonsense", "gpio spec 'nonsense'"},
      {t + replay + " --sink udp:127.0.0.1:9 --gpio gpiochip99:1,2,3", "gpiochip99", false},
      {t + replay + " --sink udp:127.0.0.1:9 --rate 0", "--rate: '0' is not a number in [0.1, 10000]"},
      {t + replay + " --sink udp:127.0.0.1:9 --rate nan", "--rate: 'nan' is not a number in [0.1, 10000]"},
      {t + replay + " --sink udp:127.0.0.1:9 --stats-s nan", "--stats-s: 'nan' is not a number"},
      // The kiosk's values without the kiosk would be ignored, so they are refused.
      {t + replay + " --sink udp:127.0.0.1:9 --kiosk-min-r2 0.5", "--kiosk-min-r2 (the [kiosk] table) needs --kiosk"},
  };
  for (const Case& c : cases) {
    const CommandResult run = kata(c.arguments);
    EXPECT_NE(run.exit_code, 0) << c.arguments;
    EXPECT_NE(run.out.find(c.says), std::string::npos) << c.arguments << "\n" << run.out;
    EXPECT_EQ(run.out.find("internal error"), std::string::npos) << run.out;
    if (!c.in_the_spec) continue;
    // A mistake on the command line: a usage error (README, "Exit status").
    EXPECT_EQ(run.exit_code, 2) << c.arguments << "\n" << run.out;
    const CommandResult checked = kata(c.arguments + " --check-config");
    EXPECT_EQ(checked.exit_code, 2) << c.arguments << " --check-config\n" << checked.out;
    EXPECT_NE(checked.out.find(c.says), std::string::npos) << c.arguments << " --check-config\n" << checked.out;
  }
  // A serial display that is not there (yet) is no bad spec: kata waits for it, and
  // the packets of the periods without it are counted as lost to the link.
  const CommandResult absent = kata(t + " --source replay:" + input() + " --skeleton " + skeleton() +
                                    " --replay-pace loop --rate 300 --frames 30 --sink serial:/dev/nonexistent-tty");
  EXPECT_EQ(absent.exit_code, 0) << absent.out;
  EXPECT_NE(absent.out.find("/dev/nonexistent-tty: waiting for the device"), std::string::npos) << absent.out;
  EXPECT_NE(absent.out.find("packets out 0 of 30 periods"), std::string::npos) << absent.out;
  EXPECT_NE(absent.out.find("link 30"), std::string::npos) << absent.out;
}

TEST_F(KataRun, WithoutRealTimePermissionItSaysSoOnceAndRuns) {
  // As the unprivileged user nobody (no CAP_SYS_NICE, no CAP_IPC_LOCK, RLIMIT_RTPRIO 0).
  if (std::system("command -v setpriv >/dev/null 2>&1") != 0) GTEST_SKIP() << "setpriv (util-linux) is not installed";
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to switch to the user nobody";
  UdpReceiver receiver;
  const std::string command = "setpriv --reuid=65534 --regid=65534 --clear-groups --inh-caps=-all " +
                              std::string(KATA_EXECUTABLE) + " run --tables " + tables_path_ +
                              " --source replay:" + input() + " --skeleton " + skeleton() +
                              " --replay-pace loop --rate 300 --frames 150" +
                              " --stats 0 --sink udp:127.0.0.1:" + std::to_string(receiver.port()) + " 2>&1";
  CommandResult run;
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) run.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << run.out;
  const auto first = run.out.find("real-time: running without:");
  ASSERT_NE(first, std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("real-time:", first + 1), std::string::npos) << "said more than once:\n" << run.out;
  EXPECT_NE(run.out.find("SCHED_FIFO"), std::string::npos) << run.out;
  EXPECT_EQ(test::final_stats_figure(run.out, "packets out"), 150) << run.out;
  EXPECT_EQ(receiver.finish().size(), 150u);
}

TEST(KataRunHelp, DescribesEverySourceAndSink) {
  const CommandResult run = kata("run --help");
  EXPECT_EQ(run.exit_code, 0);
  for (const char* part : {"replay:FILE", "udp:[ADDR:]PORT", "reactor[:VID:PID]", "udp:HOST:PORT",
                           "serial:DEVICE[@BAUD]", "--skeleton", "--rate", "--gpio", "--stats", "--frames", "SIGINT"}) {
    EXPECT_NE(run.out.find(part), std::string::npos) << part;
  }
}

TEST_F(KataRun, SigintStopsCleanlyAndPrintsTheFinalStats) {
  UdpReceiver receiver;
  const std::string command = std::string(KATA_EXECUTABLE) + " run --tables " + tables_path_ +
                              " --source replay:" + input() + " --skeleton " + skeleton() +
                              " --replay-loop --sink udp:127.0.0.1:" + std::to_string(receiver.port()) + " --stats 0";
  const std::string out_path = temp_dir() + "/sigint.out";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Signal once the loop runs (loading the tables and the file comes first), then let
  // it run a second.
  const auto read_all = [&out_path] {
    std::ifstream in(out_path);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  for (int i = 0; i < 600 && read_all().find("running at") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "kata did not exit by itself after SIGINT";
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const std::string out = read_all();
  EXPECT_NE(out.find("final stats:"), std::string::npos) << out;
  EXPECT_NE(out.find("stopped by signal 2"), std::string::npos) << out;
  EXPECT_GT(test::final_stats_figure(out, "packets out"), 20) << out;  // ~1 s at 30 Hz
  EXPECT_GT(receiver.finish().size(), 20u);
}

}  // namespace
}  // namespace kata
