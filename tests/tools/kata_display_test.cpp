// `kata display` end to end, as a kiosk runs it (child processes, real UDP on loopback,
// a real pty in raw mode):
//  - kata run replays a real recording (an HDM05 front kick, looped) to the
//    display's port; the display, headless, writes one PNG per drawn packet. Each PNG's
//    figure panel equals, pixel for pixel, a direct rendering (actor_pose + the view
//    fitted over the motion + draw_body) of the index kata run sent for that sequence
//    number (the frame step run here over the same looped frames: the kata run tests
//    show that kata run sends exactly these);
//  - a stream of this test's own packets, 10 % of them corrupted (a flipped byte: bad CRC;
//    truncated), reordered pairs, an unknown motion and primitive, frames beyond the
//    motion, over UDP and over a pty: exactly the good ones are drawn, the rest counted
//    exactly in the summary line, nothing crashes;
//  - move events in that stream: the good ones become the overlay's last move (moves.csv),
//    the corrupted and unknown ones are counted, none makes a picture;
//  - --help lists the options; bad --listen, tables, --out give one-line errors.
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <zlib.h>

#include "engine/core/build_info.hpp"
#include "engine/core/resample.hpp"
#include "engine/io/read_recording.hpp"
#include "engine/protocol/cobs.hpp"
#include "engine/protocol/move_event_packet.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "engine/runtime/frame_step.hpp"
#include "engine/tables/tables.hpp"
#include "tests/support/mocap_data.hpp"
#include "tests/tools/kata_command.hpp"
#include "tests/tools/replayed_poses.hpp"
#include "tools/display/pose_frame.hpp"
#include "tools/picture/png.hpp"
#include "tools/picture/stick_figure.hpp"

namespace kata {
namespace {

using test::CommandResult;
using test::kata;
namespace fs = std::filesystem;

constexpr int kWidth = 320, kHeight = 240;

// A kata display child process: its stdout and stderr on one pipe, read on a thread.
class DisplayProcess {
 public:
  explicit DisplayProcess(const std::string& arguments) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    const std::string emulator = KATA_EMULATOR;
    const std::string command =
        "exec " + (emulator.empty() ? "" : emulator + " ") + std::string(KATA_EXECUTABLE) + " display " + arguments;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 1);
      ::dup2(fds[1], 2);
      ::close(fds[0]);
      ::close(fds[1]);
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    fd_ = fds[0];
    reader_ = std::thread([this] {
      std::array<char, 4096> buffer{};
      for (;;) {
        const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
        if (n <= 0) break;
        std::lock_guard lock(mutex_);
        out_.append(buffer.data(), static_cast<std::size_t>(n));
      }
    });
  }
  ~DisplayProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (reader_.joinable()) reader_.join();
    ::close(fd_);
  }

  std::string out() {
    std::lock_guard lock(mutex_);
    return out_;
  }
  // Waits (up to 30 s) for the line saying where it listens; the text after "listening on ".
  std::string wait_listening() {
    for (int i = 0; i < 3000; ++i) {
      const std::string text = out();
      const auto at = text.find("listening on ");
      if (at != std::string::npos && text.find(" (", at) != std::string::npos) {
        return text.substr(at + 13, text.find(" (", at) - at - 13);
      }
      if (exited()) return "";
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return "";
  }
  std::uint16_t udp_port() {
    const std::string where = wait_listening();  // "udp 127.0.0.1:PORT"
    const auto colon = where.rfind(':');
    return colon == std::string::npos ? 0 : static_cast<std::uint16_t>(std::atoi(where.c_str() + colon + 1));
  }
  void terminate() { ::kill(pid_, SIGTERM); }
  // Waits up to timeout_s for the exit; kills it (and returns -1) when it does not end.
  int finish(int timeout_s) {
    for (int i = 0; i < timeout_s * 100 && !exited(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (!exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status_, 0);
      exited_ = true;
      status_ = -1;
    }
    if (reader_.joinable()) reader_.join();
    return status_ >= 0 && WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }

 private:
  bool exited() {
    if (exited_) return true;
    if (::waitpid(pid_, &status_, WNOHANG) == pid_) exited_ = true;
    return exited_;
  }
  pid_t pid_ = -1;
  int fd_ = -1;
  int status_ = 0;
  bool exited_ = false;
  std::thread reader_;
  std::mutex mutex_;
  std::string out_;
};

// A figure of the summary line ("summary: ... <name> <value> ..."), -1 when missing.
long long summary_figure(const std::string& out, const std::string& name) {
  const auto line = out.find("summary:");
  if (line == std::string::npos) return -1;
  const auto at = out.find(" " + name + " ", line);
  if (at == std::string::npos) return -1;
  return std::atoll(out.c_str() + at + name.size() + 2);
}

double summary_value(const std::string& out, const std::string& name) {
  const auto line = out.find("summary:");
  const auto at = out.find(" " + name + " ", line);
  return line == std::string::npos || at == std::string::npos ? -1.0 : std::atof(out.c_str() + at + name.size() + 2);
}

struct DrawnRow {
  std::uint32_t sequence = 0;
  unsigned motion = 0, primitive = 0, actor_frame = 0, flags = 0;
  std::string png;
};

std::vector<DrawnRow> read_drawn(const std::string& dir) {
  std::ifstream in(dir + "/drawn.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "sequence,motion,primitive,actor_frame,flags,latency_us,png");
  std::vector<DrawnRow> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) f.push_back(field);
    if (f.size() != 7) {
      ADD_FAILURE() << "bad drawn.csv row: " << line;
      break;
    }
    rows.push_back({static_cast<std::uint32_t>(std::stoul(f[0])), static_cast<unsigned>(std::stoul(f[1])),
                    static_cast<unsigned>(std::stoul(f[2])), static_cast<unsigned>(std::stoul(f[3])),
                    static_cast<unsigned>(std::stoul(f[4])), f[6]});
  }
  return rows;
}

std::size_t png_count(const std::string& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".png" ? 1 : 0;
  return n;
}

// The direct rendering the display's figures are compared with: the picture module
// alone, the view fitted over every actor frame of the motion.
class DirectRendering {
 public:
  explicit DirectRendering(const Tables& tables) : tables_(tables), model_(picture::StickModel::for_actor(tables)) {
    for (std::size_t m = 0; m < tables.motions.size(); ++m) {
      std::vector<picture::StickBody> bodies;
      for (std::size_t f = 0; f < tables.motions[m].actor_frames; ++f)
        bodies.push_back(picture::actor_pose(tables, model_, m, f));
      views_.push_back(picture::fit_view(bodies, picture::widest_azimuth_deg(bodies)));
    }
  }
  picture::Canvas render(unsigned motion, unsigned frame) const {
    picture::Canvas c(kWidth, kHeight);
    if (motion != kNoMotion) {
      picture::draw_body(c, picture::actor_pose(tables_, model_, motion, frame), views_[motion], figure(),
                         picture::colour::kActor);
    }
    return c;
  }
  static picture::Panel figure() { return display::frame_layout(kWidth, kHeight).figure; }

 private:
  const Tables& tables_;
  picture::StickModel model_;
  std::vector<picture::View> views_;
};

// Pixels of the figure panel that differ, and the figure's own (non-background) pixels.
std::pair<std::size_t, std::size_t> compare_figure(const picture::Canvas& shown, const picture::Canvas& direct) {
  const picture::Panel p = DirectRendering::figure();
  std::size_t differ = 0, figure = 0;
  for (int y = p.y; y < p.y + p.height; ++y)
    for (int x = p.x; x < p.x + p.width; ++x) {
      differ += shown.at(x, y) == direct.at(x, y) ? 0 : 1;
      figure += direct.at(x, y) == picture::colour::kBackground ? 0 : 1;
    }
  return {differ, figure};
}

std::size_t overlay_ink(const picture::Canvas& c) {
  const picture::Panel p = display::frame_layout(kWidth, kHeight).overlay;
  std::size_t n = 0;
  for (int y = p.y; y < p.y + p.height; ++y)
    for (int x = p.x; x < p.x + p.width; ++x) n += c.at(x, y) == picture::colour::kBackground ? 0 : 1;
  return n;
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = test::process_temp_dir("kata-display") + "/" + name;
  fs::remove_all(dir);
  return dir;
}

class KataDisplay : public test::RealData {
 protected:
  static std::string tables_path_;

  void SetUp() override {
    test::RealData::SetUp();
    if (!tables_path_.empty()) return;
    const std::string dir = test::process_temp_dir("kata-display");
    const CommandResult run = test::train_kick_tables(dir, path("asfamc/hdm05_kickLFront"));
    ASSERT_EQ(run.exit_code, 0) << run.out;
    tables_path_ = dir + "/kick.tables";
  }
  // The replayed input: the training user's kick (HDM05 bk, take 007, 75 frames at the
  // tables' 30 Hz), whose actor frames the frame step follows through the kick (24
  // distinct ones). CMU 135_04, the kata run tests' input, holds one frame with these
  // tables: a figure that never moves would make a weak comparison.
  std::string input() const { return path("asfamc/hdm05_kickLFront/HDM_bk_kickLFront1Reps_007_120.amc"); }
  std::string skeleton() const { return path("asfamc/hdm05_kickLFront/HDM_bk.asf"); }

  // What kata run sends for sequence i of a --replay-pace loop run over input(): the
  // frame step over the file's frames, looped, prepared as kata run prepares them.
  std::vector<PoseOutput> sent(std::size_t count) const {
    return test::replayed_poses(tables_path_, input(), skeleton(), count);
  }
};
std::string KataDisplay::tables_path_;

TEST_F(KataDisplay, ItDrawsThePoseOfTheActorFrameIndicesKataRunSent) {
  constexpr std::size_t kPackets = 150;  // the kick twice
  const std::string out = fresh_dir("run");
  DisplayProcess display("--tables " + tables_path_ + " --listen udp:127.0.0.1:0 --headless --out " + out + " --size " +
                         std::to_string(kWidth) + "x" + std::to_string(kHeight) + " --frames " +
                         std::to_string(kPackets));
  const std::uint16_t port = display.udp_port();
  ASSERT_NE(port, 0) << display.out();
  const CommandResult run = kata("run --tables " + tables_path_ + " --source replay:" + input() + " --skeleton " +
                                 skeleton() + " --replay-pace loop --replay-loop --rate 60 --frames " +
                                 std::to_string(kPackets) + " --stats 0 --sink udp:127.0.0.1:" + std::to_string(port));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const int exit_code = display.finish(120);
  const std::string log = display.out();
  ASSERT_EQ(exit_code, 0) << log;
  EXPECT_EQ(summary_figure(log, "drawn"), static_cast<long long>(kPackets)) << log;
  EXPECT_EQ(summary_figure(log, "gaps"), 0) << log;
  EXPECT_EQ(summary_figure(log, "stale"), 0) << log;

  const std::vector<DrawnRow> rows = read_drawn(out);
  ASSERT_EQ(rows.size(), kPackets);
  EXPECT_EQ(png_count(out), kPackets);
  const std::vector<PoseOutput> expected = sent(kPackets);
  const Tables tables = read_tables(tables_path_);
  const DirectRendering direct(tables);
  std::set<unsigned> frames_shown;
  std::size_t poses = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const DrawnRow& row = rows[i];
    ASSERT_EQ(row.sequence, i);
    const PoseOutput& want = expected[row.sequence];
    // The index drawn is the index sent (kata run's decision for that frame).
    EXPECT_EQ(row.motion, want.motion) << "sequence " << row.sequence;
    EXPECT_EQ(row.actor_frame, want.actor_frame) << "sequence " << row.sequence;
    EXPECT_EQ(row.flags, want.flags) << "sequence " << row.sequence;
    char name[32];
    std::snprintf(name, sizeof name, "pose_%06zu.png", i);
    ASSERT_EQ(row.png, name);
    const picture::Canvas shown = picture::read_png(out + "/" + row.png);
    ASSERT_EQ(shown.width(), kWidth);
    ASSERT_EQ(shown.height(), kHeight);
    const picture::Canvas reference = direct.render(want.motion, want.actor_frame);
    const auto [differ, figure] = compare_figure(shown, reference);
    EXPECT_EQ(differ, 0u) << "sequence " << row.sequence << ": figure pixels differ from the direct rendering";
    EXPECT_GT(overlay_ink(shown), 500u) << "sequence " << row.sequence << ": no overlay text";
    if (want.motion != kNoMotion) {
      ++poses;
      frames_shown.insert(want.actor_frame);
      EXPECT_GT(figure, 300u) << "sequence " << row.sequence;
    }
  }
  // A real comparison: most packets carry a pose, and the pose moves.
  EXPECT_GT(poses, kPackets / 2);
  EXPECT_GT(frames_shown.size(), 15u);
  std::printf(
      "drawn %zu packets, %zu with a pose, %zu distinct actor frames; latency mean %.3f ms max %.3f ms "
      "(headless, debug build: includes the wait while PNGs are written)\n",
      rows.size(), poses, frames_shown.size(), summary_value(log, "latency_mean_ms"),
      summary_value(log, "latency_max_ms"));
}

// The bad-input stream: sequence numbers 0..199, one packet each, then the special
// datagrams. Every count of the summary follows from this plan:
//  - i % 20 == 3: a byte of the packet flipped (bad CRC), 10; i % 20 == 13: cut to 30
//    bytes (short), 10: 20 of 200 corrupted, each a gap in the sequence;
//  - i % 10 == 6: sent after i + 1 (reordered): i + 1 skips i (a gap), i then arrives
//    stale, not drawn: 20 gaps, 20 stale;
//  - 40 unknown motion, 41 and 42 actor frames beyond the motion (its frame count,
//    2^32 - 1), 44 unknown primitive: counted by the decoder as valid, rejected here;
//  - 50 no new input (holding), 51 demo, 52 no motion (no pose): drawn, flags shown;
//  - after 100: a 60-byte datagram (long), bad magic, bad version, reserved not zero;
//    over serial also a run that is not COBS (framing);
//  - after 120: move events 0 (primitive 0) and 1 (the whole motion), shown; 2 with a
//    flipped byte (bad CRC: a bad move, and a gap of the event sequence); 3 of motion 7
//    (rejected against the tables). No picture for any of them.
struct BadStreamPlan {
  std::vector<std::vector<std::uint8_t>> messages;  // datagrams, or frames before COBS
  std::set<std::uint32_t> drawn;                    // sequence numbers that must be drawn
  // After message k, how many PNGs the display must have written once it has taken
  // messages 0..k (the test waits for it every 25 messages: the display draws slower
  // than the test sends, and a full socket buffer would lose datagrams).
  std::vector<std::size_t> drawn_after;
};

std::vector<std::uint8_t> encoded(const PosePacket& p) {
  std::array<std::uint8_t, kPosePacketBytes> b{};
  encode_pose_packet(p, b);
  return {b.begin(), b.end()};
}

// Rewrites the CRC (zlib's crc32, docs/protocol.md) after a change to the first 44
// bytes: a packet that is wrong in another way than its CRC.
void reseal(std::vector<std::uint8_t>& bytes) {
  const std::uint32_t crc = static_cast<std::uint32_t>(::crc32(0L, bytes.data(), 44));
  for (int k = 0; k < 4; ++k) bytes[44 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(crc >> (8 * k));
}

BadStreamPlan bad_stream_plan(const Tables& tables) {
  BadStreamPlan plan;
  const MotionTable& motion = tables.motions[0];
  const auto packet = [&](std::uint32_t i) {
    PosePacket p;
    p.flags = kPoseValid;
    p.motion = 0;
    p.primitive = static_cast<std::uint16_t>(i % motion.primitives.size());
    p.actor_frame = (i * 7) % motion.actor_frames;
    p.sequence = i;
    p.capture_time_ns = 1000 + i;
    p.send_time_ns = 2000 + i;
    p.estimate = static_cast<float>(i);
    return p;
  };
  std::vector<std::uint32_t> order;
  for (std::uint32_t i = 0; i < 200; ++i) {
    if (i % 10 == 6) {
      order.push_back(i + 1);
      order.push_back(i);
      ++i;
    } else {
      order.push_back(i);
    }
  }
  for (const std::uint32_t i : order) {
    PosePacket p = packet(i);
    bool drawn = true;
    if (i == 40) p.motion = 7, drawn = false;
    if (i == 41) p.actor_frame = motion.actor_frames, drawn = false;
    if (i == 42) p.actor_frame = 0xFFFFFFFFu, drawn = false;
    if (i == 44) p.primitive = static_cast<std::uint16_t>(motion.primitives.size()), drawn = false;
    if (i == 50) p.flags = kPoseNoInput;
    if (i == 51) p.flags = kPoseValid | kPoseDemo;
    if (i == 52) p.motion = kNoMotion, p.primitive = kNoMotion, p.flags = 0;
    std::vector<std::uint8_t> bytes = encoded(p);
    if (i % 20 == 3) bytes[33] ^= 0x5A, drawn = false;  // the actor frame's bytes: the CRC no longer matches
    if (i % 20 == 13) bytes.resize(30), drawn = false;
    if (i % 10 == 6) drawn = false;  // arrives after i + 1: stale
    if (drawn) plan.drawn.insert(i);
    plan.messages.push_back(std::move(bytes));
    plan.drawn_after.push_back(plan.drawn.size());
    if (i == 100) {
      std::vector<std::uint8_t> long_one = encoded(packet(1000));
      long_one.resize(60, 0x11);
      plan.messages.push_back(long_one);
      std::vector<std::uint8_t> magic = encoded(packet(1001));
      magic[3] = 'B';
      plan.messages.push_back(magic);
      std::vector<std::uint8_t> version = encoded(packet(1002));
      version[4] = 2;
      reseal(version);
      plan.messages.push_back(version);
      std::vector<std::uint8_t> reserved = encoded(packet(1003));
      reserved[10] = 1;
      reseal(reserved);
      plan.messages.push_back(reserved);
      plan.drawn_after.resize(plan.messages.size(), plan.drawn.size());
    }
    if (i == 120) {
      const auto event = [&](std::uint16_t m, std::uint16_t primitive, std::uint32_t sequence) {
        MoveEvent e;
        e.motion = m;
        e.primitive = primitive;
        e.start_capture_ns = 500;
        e.end_capture_ns = 900;
        e.quality = 0.87f;
        e.peak_speed_mm_s = 2345.0f;
        std::array<std::uint8_t, kMoveEventPacketBytes> b{};
        encode_move_event_packet(make_move_event_packet(e, sequence, 120, 3000), b);
        return std::vector<std::uint8_t>(b.begin(), b.end());
      };
      plan.messages.push_back(event(0, 0, 0));
      plan.messages.push_back(event(0, kWholeMotion, 1));
      std::vector<std::uint8_t> corrupted = event(0, 0, 2);
      corrupted[49] ^= 0x21;  // the quality's bytes: the CRC no longer matches
      plan.messages.push_back(corrupted);
      plan.messages.push_back(event(7, 0, 3));
      plan.drawn_after.resize(plan.messages.size(), plan.drawn.size());
    }
  }
  return plan;
}

// Waits until the display has written `n` PNGs (it draws slower than the test sends).
bool wait_for_pngs(const std::string& dir, std::size_t n, DisplayProcess& display) {
  for (int i = 0; i < 6000; ++i) {
    if (fs::exists(dir) && png_count(dir) >= n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ADD_FAILURE() << "the display drew " << (fs::exists(dir) ? png_count(dir) : 0) << " of " << n << "\n"
                << display.out();
  return false;
}

void check_bad_stream_result(const std::string& out, const std::string& log, const BadStreamPlan& plan,
                             const Tables& tables, long long framing) {
  EXPECT_EQ(summary_figure(log, "drawn"), 156) << log;
  EXPECT_EQ(summary_figure(log, "accepted"), 156) << log;
  EXPECT_EQ(summary_figure(log, "no_pose"), 1) << log;
  EXPECT_EQ(summary_figure(log, "stale"), 20) << log;
  EXPECT_EQ(summary_figure(log, "unknown_motion"), 1) << log;
  EXPECT_EQ(summary_figure(log, "unknown_primitive"), 1) << log;
  EXPECT_EQ(summary_figure(log, "out_of_range"), 2) << log;
  EXPECT_EQ(summary_figure(log, "short"), 10) << log;
  EXPECT_EQ(summary_figure(log, "bad_crc"), 10) << log;
  EXPECT_EQ(summary_figure(log, "long"), 1) << log;
  EXPECT_EQ(summary_figure(log, "bad_magic"), 1) << log;
  EXPECT_EQ(summary_figure(log, "bad_version"), 1) << log;
  EXPECT_EQ(summary_figure(log, "reserved"), 1) << log;
  EXPECT_EQ(summary_figure(log, "framing"), framing) << log;
  EXPECT_EQ(summary_figure(log, "gaps"), 40) << log;
  EXPECT_EQ(summary_figure(log, "moves"), 2) << log;
  EXPECT_EQ(summary_figure(log, "stale_moves"), 0) << log;
  EXPECT_EQ(summary_figure(log, "rejected_moves"), 1) << log;
  EXPECT_EQ(summary_figure(log, "bad_moves"), 1) << log;
  EXPECT_EQ(summary_figure(log, "move_gaps"), 1) << log;
  EXPECT_NE(log.find("move event 3: motion 7 primitive 0 is not in the tables"), std::string::npos) << log;
  // The two good events became the overlay's last move, in order; none drew a picture
  // (the PNGs are exactly the good pose packets', below).
  {
    std::ifstream moves(out + "/moves.csv");
    std::string header, first, second, extra;
    std::getline(moves, header);
    EXPECT_EQ(header, "event_sequence,pose_sequence,motion,primitive,quality,peak_speed_mm_s,last_move");
    std::getline(moves, first);
    std::getline(moves, second);
    EXPECT_FALSE(std::getline(moves, extra)) << extra;
    const std::string kick = tables.motions[0].name;
    EXPECT_EQ(first, "0,120,0,0,0.870,2345.0," + kick + "/" + tables.motions[0].primitives[0].name +
                         " quality 0.87 peak 2.3 m/s");
    EXPECT_EQ(second, "1,120,0,65534,0.870,2345.0," + kick + " (whole motion) quality 0.87 peak 2.3 m/s");
  }
  // The rejections are said once per kind, with what is wrong.
  EXPECT_NE(log.find("packet 40: motion 7 is not in the tables (1 motions)"), std::string::npos) << log;
  EXPECT_NE(log.find("packet 41: actor frame " + std::to_string(tables.motions[0].actor_frames) +
                     " is beyond motion 'front_kick'"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("bad CRC"), std::string::npos) << log;

  // Exactly the good packets have a picture; each shows its own index.
  const std::vector<DrawnRow> rows = read_drawn(out);
  std::set<std::uint32_t> drawn;
  for (const DrawnRow& row : rows) drawn.insert(row.sequence);
  EXPECT_EQ(drawn, plan.drawn);
  EXPECT_EQ(png_count(out), plan.drawn.size());
  for (const std::uint32_t rejected : {3u, 13u, 6u, 40u, 41u, 42u, 44u}) {
    char name[32];
    std::snprintf(name, sizeof name, "/pose_%06u.png", rejected);
    EXPECT_FALSE(fs::exists(out + name)) << name;
  }
  const DirectRendering direct(tables);
  for (const DrawnRow& row : rows) {
    const picture::Canvas shown = picture::read_png(out + "/" + row.png);
    EXPECT_EQ(compare_figure(shown, direct.render(row.motion, row.actor_frame)).first, 0u) << row.png;
  }
}

TEST_F(KataDisplay, ACorruptedAndReorderedUdpStreamDrawsTheGoodPacketsAndCountsTheRestExactly) {
  const Tables tables = read_tables(tables_path_);
  ASSERT_EQ(tables.motions.size(), 1u);
  const BadStreamPlan plan = bad_stream_plan(tables);
  const std::string out = fresh_dir("bad-udp");
  DisplayProcess display("--tables " + tables_path_ + " --listen udp:0 --headless --out " + out + " --size " +
                         std::to_string(kWidth) + "x" + std::to_string(kHeight));
  const std::uint16_t port = display.udp_port();
  ASSERT_NE(port, 0) << display.out();
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(port);
  for (std::size_t m = 0; m < plan.messages.size(); ++m) {
    ASSERT_EQ(
        ::sendto(fd, plan.messages[m].data(), plan.messages[m].size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
        static_cast<ssize_t>(plan.messages[m].size()));
    if (m % 25 == 24) {
      ASSERT_TRUE(wait_for_pngs(out, plan.drawn_after[m], display));
    }
  }
  ::close(fd);
  ASSERT_TRUE(wait_for_pngs(out, plan.drawn.size(), display));
  display.terminate();
  ASSERT_EQ(display.finish(60), 0) << display.out();
  check_bad_stream_result(out, display.out(), plan, tables, 0);
}

// The same stream over a serial line: a pty pair, the display reading the slave in raw
// mode (the project's termios set-up), this test writing COBS frames to the master,
// with line noise (a run that is not COBS) among them.
TEST_F(KataDisplay, TheSameStreamOverAPtyIsDrawnAndCountedTheSameWithItsFramingErrors) {
  const Tables tables = read_tables(tables_path_);
  const BadStreamPlan plan = bad_stream_plan(tables);
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string slave = ::ptsname(master);
  const std::string out = fresh_dir("bad-serial");
  DisplayProcess display("--tables " + tables_path_ + " --listen serial:" + slave + "@921600 --headless --out " + out +
                         " --size " + std::to_string(kWidth) + "x" + std::to_string(kHeight));
  ASSERT_EQ(display.wait_listening(), "serial " + slave + "@921600") << display.out();
  const auto write_all = [&](const std::vector<std::uint8_t>& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(master, bytes.data() + done, bytes.size() - done);
      ASSERT_GT(n, 0);
      done += static_cast<std::size_t>(n);
    }
  };
  for (std::size_t m = 0; m < plan.messages.size(); ++m) {
    std::vector<std::uint8_t> frame(cobs_max_encoded_size(plan.messages[m].size()) + 1);
    frame.resize(cobs_encode(plan.messages[m], frame));
    frame.push_back(kCobsDelimiter);
    // A torn frame split across writes is still one frame to the reader.
    write_all(std::vector<std::uint8_t>(frame.begin(), frame.begin() + 5));
    write_all(std::vector<std::uint8_t>(frame.begin() + 5, frame.end()));
    if (m == 60) write_all({0x05, 0x11, 0x22, kCobsDelimiter});  // noise: a block longer than what follows
    if (m % 25 == 24) {
      ASSERT_TRUE(wait_for_pngs(out, plan.drawn_after[m], display));
    }
  }
  ASSERT_TRUE(wait_for_pngs(out, plan.drawn.size(), display));
  display.terminate();
  ASSERT_EQ(display.finish(60), 0) << display.out();
  ::close(master);
  check_bad_stream_result(out, display.out(), plan, tables, 1);
}

TEST_F(KataDisplay, HelpListsTheOptionsThatExist) {
  const CommandResult help = kata("display --help");
  ASSERT_EQ(help.exit_code, 0) << help.out;
  for (const char* option : {"--tables", "--listen", "--headless", "--out", "--frames", "--size", "--fullscreen",
                             "--no-overlay", "--font", "udp:[ADDR:]PORT", "serial:DEVICE[@BAUD]", "CLOCK_MONOTONIC"}) {
    EXPECT_NE(help.out.find(option), std::string::npos) << option << "\n" << help.out;
  }
  // And each option listed is accepted: a run with all of them gets as far as the tables.
  const CommandResult all =
      kata("display --tables /nonexistent.tables --listen udp:0 --headless --out " + fresh_dir("all") +
           " --frames 1 --size 200x150 --no-overlay --font " + picture::kDefaultFontPath);
  EXPECT_EQ(all.exit_code, 1) << all.out;
  EXPECT_NE(all.out.find("/nonexistent.tables"), std::string::npos) << all.out;
}

// One line each: "kata: error: ..." naming what is wrong and where; a mistake on the
// command line (exit 2) adds the line that says where to look for usage.
TEST_F(KataDisplay, BadListenTablesOrOutGiveOneLineErrors) {
  const auto one_line_error = [](const CommandResult& r, const std::string& must_say) {
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_EQ(r.out.rfind("kata: error: ", 0), 0u) << r.out;
    EXPECT_NE(r.out.find(must_say), std::string::npos) << r.out;
  };
  const auto usage_error = [](const CommandResult& r, const std::string& must_say) {
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << r.out;
    EXPECT_EQ(r.out.rfind("kata: error: ", 0), 0u) << r.out;
    EXPECT_NE(r.out.find(must_say), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Run 'kata display --help' for usage."), std::string::npos) << r.out;
  };
  const std::string ok_out = " --headless --out " + fresh_dir("errors");
  usage_error(kata("display --tables " + tables_path_ + " --listen tcp:9000" + ok_out), "--listen 'tcp:9000'");
  usage_error(kata("display --tables " + tables_path_ + " --listen udp:70000" + ok_out), "port '70000'");
  one_line_error(kata("display --tables " + tables_path_ + " --listen serial:/dev/nonexistent-tty" + ok_out),
                 "/dev/nonexistent-tty: cannot open");
  usage_error(kata("display --tables " + tables_path_ + " --listen serial:/dev/null@1234" + ok_out),
              "baud rate 1234 is not supported");
  one_line_error(kata("display --tables " + tables_path_ + " --listen serial:/dev/null" + ok_out), "not a terminal");
  one_line_error(kata("display --tables /nonexistent.tables --listen udp:0" + ok_out), "/nonexistent.tables");
  const std::string not_tables = fresh_dir("errors-tables");
  fs::create_directories(not_tables);
  std::ofstream(not_tables + "/bad.tables") << "not tables";
  one_line_error(kata("display --tables " + not_tables + "/bad.tables --listen udp:0" + ok_out), "bad.tables");
  // --out under a regular file cannot be made (root can write anywhere else).
  one_line_error(kata("display --tables " + tables_path_ + " --listen udp:0 --headless --out " + tables_path_ + "/x"),
                 "--out " + tables_path_ + "/x");
  usage_error(kata("display --tables " + tables_path_ + " --listen udp:0 --headless"), "--headless needs --out");
  usage_error(kata("display --tables " + tables_path_ + " --listen udp:0" + ok_out + " --size 10x10"),
              "--size '10x10'");
}

// The window (SDL2) without a display server: SDL's offscreen video driver. Packets
// paced slower than a frame is drawn are each presented; --frames ends the run; SIGTERM
// ends a run without --frames, with the summary.
TEST_F(KataDisplay, TheWindowShowsEachPacketAndStopsAfterFramesOrOnSigterm) {
  const Tables tables = read_tables(tables_path_);
  ::setenv("SDL_VIDEODRIVER", "offscreen", 1);
  // SDL's own software renderer, the same on every machine (the offscreen driver still
  // loads Mesa's llvmpipe for its EGL context; ThreadSanitizer's reports inside it are
  // suppressed in tests/tsan-suppressions.txt).
  ::setenv("SDL_RENDER_DRIVER", "software", 1);
  // In an AddressSanitizer build the window's process would fail at exit on leaks that
  // are SDL's: about 7 kB (strdup and calloc, with the software renderer too) from
  // modules SDL loads and unloads again before the leak report, so their frames show as
  // "<unknown module>" and no suppression can name them. The headless runs of kata
  // display above keep the leak check for kata's own code; here it is off.
  struct RestoredAtExit {
    const char* before = std::getenv("ASAN_OPTIONS");
    std::string saved = before != nullptr ? before : "";
    ~RestoredAtExit() {
      if (before != nullptr) {
        ::setenv("ASAN_OPTIONS", saved.c_str(), 1);
      } else {
        ::unsetenv("ASAN_OPTIONS");
      }
    }
  } asan_options;
  if (KATA_SANITIZED_BUILD) {
    ::setenv("ASAN_OPTIONS", (asan_options.saved + (asan_options.saved.empty() ? "" : ":") + "detect_leaks=0").c_str(),
             1);
  }
  const auto send_paced = [&](std::uint16_t port, int count) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(port);
    for (int i = 0; i < count; ++i) {
      PosePacket p;
      p.flags = kPoseValid;
      p.motion = 0;
      p.primitive = 0;
      p.actor_frame = static_cast<std::uint32_t>(i) % tables.motions[0].actor_frames;
      p.sequence = static_cast<std::uint32_t>(i);
      const std::vector<std::uint8_t> bytes = encoded(p);
      ::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    ::close(fd);
  };
  {
    DisplayProcess display("--tables " + tables_path_ + " --listen udp:0 --size 320x240 --frames 8");
    const std::uint16_t port = display.udp_port();
    ASSERT_NE(port, 0) << display.out();
    send_paced(port, 8);
    ASSERT_EQ(display.finish(30), 0) << display.out();
    const std::string log = display.out();
    EXPECT_NE(log.find("kata display: window 320x240 (offscreen video"), std::string::npos) << log;
    EXPECT_EQ(summary_figure(log, "drawn"), 8) << log;
    EXPECT_EQ(summary_figure(log, "superseded"), 0) << log;
  }
  {
    DisplayProcess display("--tables " + tables_path_ + " --listen udp:0 --size 320x240");
    const std::uint16_t port = display.udp_port();
    ASSERT_NE(port, 0) << display.out();
    send_paced(port, 3);
    display.terminate();
    ASSERT_EQ(display.finish(30), 0) << display.out();
    const std::string log = display.out();
    EXPECT_EQ(summary_figure(log, "drawn"), 3) << log;
    EXPECT_NE(log.find("stopped by signal 15"), std::string::npos) << log;
  }
  ::unsetenv("SDL_VIDEODRIVER");
  ::unsetenv("SDL_RENDER_DRIVER");
}

}  // namespace
}  // namespace kata
