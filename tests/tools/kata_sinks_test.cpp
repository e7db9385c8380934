// `kata run` with several sinks at once, as an installation runs it (docs/display.md):
// UDP (our receiver), OSC (liblo's own oscdump, a child process, as the receiver) and
// the web display (a real headless chromium loading the page, its DOM, canvas and a
// screenshot read over the DevTools protocol), replaying a real recording.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <openssl/evp.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "engine/tables/tables.hpp"
#include "tests/support/mocap_data.hpp"
#include "tests/tools/headless_browser.hpp"
#include "tests/tools/kata_command.hpp"
#include "tests/tools/pose_receivers.hpp"
#include "tools/picture/png.hpp"

namespace kata {
namespace {

using test::CommandResult;
using test::kata;

constexpr std::size_t kPeriods = 300;

std::string temp_dir() { return test::process_temp_dir("kata-sinks"); }

// oscdump -L PORT, its output into a file; ended (SIGTERM) by finish().
class OscDump {
 public:
  OscDump(std::uint16_t port, const std::string& out) : out_(out) {
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      const std::string p = std::to_string(port);
      ::execlp("oscdump", "oscdump", "-L", p.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // Listening once the port can no longer be bound here.
    for (int i = 0; i < 100 && !bound(port); ++i) ::usleep(50'000);
  }
  ~OscDump() { finish(); }
  std::vector<std::string> finish() {
    if (pid_ > 0) {
      ::usleep(300'000);  // the last datagrams
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
    std::vector<std::string> lines;
    std::ifstream in(out_);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }
  static bool bound(std::uint16_t port) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_ANY);
    const bool taken = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0;
    ::close(fd);
    return taken;
  }

 private:
  std::string out_;
  pid_t pid_ = -1;
};

bool tcp_port_answers(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

// The per-sink line of kata run's output: "sink SPEC: packets N failures N queue drops N ...".
struct SinkLine {
  long long packets = -1, failures = -1, queue_drops = -1;
};
SinkLine sink_line(const std::string& out, const std::string& spec) {
  SinkLine s;
  const std::string head = "sink " + spec + ": ";
  const auto at = out.find(head);
  if (at != std::string::npos &&
      std::sscanf(out.c_str() + at + head.size(), "packets %lld failures %lld queue drops %lld", &s.packets,
                  &s.failures, &s.queue_drops) != 3) {
    s = SinkLine{};
  }
  return s;
}

// One line of oscdump: "TIMETAG ADDRESS TYPES ARG ...", a string argument in quotes.
struct OscLine {
  std::string address, types;
  std::vector<std::string> args;  // strings without their quotes
};
bool parse_osc_line(const std::string& line, OscLine& out) {
  std::istringstream in(line);
  std::string timetag;
  if (!(in >> timetag >> out.address >> out.types)) return false;
  out.args.clear();
  in >> std::ws;
  while (in.peek() != EOF) {
    std::string arg;
    if (in.peek() == '"') {
      in.get();
      std::getline(in, arg, '"');
    } else {
      in >> arg;
    }
    out.args.push_back(arg);
    in >> std::ws;
  }
  return true;
}

// The pixels of a PNG that differ from its top-left corner's colour (the background).
std::size_t ink_pixels(const std::string& png_path) {
  const picture::Canvas canvas = picture::read_png(png_path);
  const picture::Rgb background = canvas.at(0, canvas.height() - 1);
  std::size_t ink = 0;
  for (int y = 0; y < canvas.height(); ++y) {
    for (int x = 0; x < canvas.width(); ++x) ink += canvas.at(x, y) == background ? 0 : 1;
  }
  return ink;
}

class KataSinks : public test::RealData {
 protected:
  static std::string tables_path_;
  static std::string motion_name_;

  void SetUp() override {
    test::RealData::SetUp();
    if (test::headless_browser_path().empty()) {
      FAIL() << "no chromium-headless-shell (tools/setup-debian.sh installs it): the web display needs a browser";
    }
    if (!tables_path_.empty()) return;
    const std::string dir = temp_dir();
    const CommandResult run = test::train_kick_tables(dir, path("asfamc/hdm05_kickLFront"));
    ASSERT_EQ(run.exit_code, 0) << run.out;
    tables_path_ = dir + "/kick.tables";
    motion_name_ = read_tables(tables_path_).motions.at(0).name;
  }
  // HDM05 bk's front kick 009 (a take the tables, trained on bk 007, never saw), 300
  // periods at 30 Hz, looped. (dg's, another person's, completes no move on tables of
  // one take of bk paired by pose: the kick holds in its first primitive.)
  std::string run_arguments() const {
    const std::string kick = path("asfamc/hdm05_kickLFront");
    return "run --tables " + tables_path_ + " --source replay:" + kick + "/HDM_bk_kickLFront1Reps_009_120.amc" +
           " --skeleton " + kick + "/HDM_bk.asf --replay-pace loop --replay-loop --frames " + std::to_string(kPeriods) +
           " --status stderr";
  }
  // A browser on the web display kata serves on `port`, once the port answers (kata is
  // starting on another thread).
  static test::HeadlessBrowser open_web_display(std::uint16_t port) {
    for (int i = 0; i < 200 && !tcp_port_answers(port); ++i) ::usleep(50'000);
    return test::HeadlessBrowser("http://127.0.0.1:" + std::to_string(port) + "/");
  }
};
// The page's received-packets counter above n (a JavaScript condition for wait_for).
std::string packets_above(long long n) {
  return "Number(document.getElementById('packets').textContent) > " + std::to_string(n);
}
std::string KataSinks::tables_path_;
std::string KataSinks::motion_name_;

TEST_F(KataSinks, UdpOscAndTheWebDisplayAtOnceEachGetEveryPeriod) {
  test::UdpPoseReceiver udp;
  const std::uint16_t osc_port = test::free_udp_port();
  const std::uint16_t web_port = test::free_tcp_port();
  OscDump dump(osc_port, temp_dir() + "/oscdump.txt");
  const std::string udp_spec = "udp:127.0.0.1:" + std::to_string(udp.port());
  const std::string osc_spec = "osc:127.0.0.1:" + std::to_string(osc_port);
  const std::string ws_spec = "ws:" + std::to_string(web_port);
  CommandResult run;
  std::thread kata_run(
      [&] { run = kata(run_arguments() + " --sink " + udp_spec + " --sink " + osc_spec + " --sink " + ws_spec); });

  try {
    test::HeadlessBrowser browser = open_web_display(web_port);
    EXPECT_TRUE(browser.wait_for(packets_above(0) + " && document.getElementById('motion').textContent !== '-'",
                                 std::chrono::seconds(8)));
    EXPECT_EQ(browser.text_of("motion"), motion_name_);
    EXPECT_GT(std::stoll(browser.text_of("packets")), 0);
    EXPECT_EQ(browser.text_of("rejected"), "0");
    // The figure is drawn: the canvas holds pixels other than its background.
    const long long canvas_ink = browser
                                     .evaluate(
                                         "(() => { const c = document.getElementById('figure');"
                                         " const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;"
                                         " let n = 0; for (let i = 0; i < d.length; i += 4)"
                                         " if (d[i] !== 0x11 || d[i + 1] !== 0x11 || d[i + 2] !== 0x11) n++;"
                                         " return n; })()")
                                     .get<long long>();
    EXPECT_GT(canvas_ink, 500) << "the canvas is blank";
    // And the screenshot shows it (docs/display.md's picture is this file).
    const std::string base64 = browser.screenshot_base64();
    ASSERT_FALSE(base64.empty());
    std::vector<unsigned char> png(base64.size());
    const int decoded = EVP_DecodeBlock(png.data(), reinterpret_cast<const unsigned char*>(base64.data()),
                                        static_cast<int>(base64.size()));
    ASSERT_GT(decoded, 0);
    const std::string shot = temp_dir() + "/web-display.png";
    std::ofstream(shot, std::ios::binary).write(reinterpret_cast<const char*>(png.data()), decoded);
    EXPECT_GT(ink_pixels(shot), 2000u) << shot;
    std::printf("screenshot: %s\n", shot.c_str());
  } catch (const std::exception& e) {
    ADD_FAILURE() << "the browser: " << e.what();  // kata still runs: joined below
  }
  kata_run.join();
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::printf("%s", run.out.c_str());

  // UDP: every period's pose packet.
  const std::vector<PosePacket> packets = udp.finish();
  EXPECT_EQ(packets.size(), kPeriods);
  EXPECT_EQ(test::final_stats_figure(run.out, "drops: frame queue"), 0);
  EXPECT_NE(run.out.find("allocations after start: 0 "), std::string::npos) << run.out;
  for (const std::string& spec : {udp_spec, osc_spec, ws_spec}) {
    const SinkLine s = sink_line(run.out, spec);
    EXPECT_GE(s.packets + s.failures, static_cast<long long>(kPeriods)) << spec;
    // The browser is closed (killed) while kata still runs: a write or two to it may
    // fail then. None to the others.
    EXPECT_LE(s.failures, spec == ws_spec ? 2 : 0) << spec;
    EXPECT_EQ(s.queue_drops, 0) << spec;
  }

  // OSC: oscdump printed a /kata/pose for (nearly) every period, with the documented
  // arguments: ,iisisiffi sequence motion_id "motion" primitive_id "primitive"
  // actor_frame estimate score flags.
  std::size_t poses = 0, named = 0, moves = 0;
  for (const std::string& line : dump.finish()) {
    OscLine m;
    ASSERT_TRUE(parse_osc_line(line, m)) << line;
    if (m.address == "/kata/pose") {
      ASSERT_EQ(m.types, "iisisiffi") << line;
      ASSERT_EQ(m.args.size(), 9u) << line;
      ++poses;
      if (m.args[1] == "0") {
        EXPECT_EQ(m.args[2], motion_name_) << line;
        EXPECT_EQ(m.args[4].empty(), m.args[3] == "-1") << line;  // a primitive's name, "" between them
        ++named;
      } else {
        EXPECT_EQ(m.args[1], "-1") << line;
        EXPECT_EQ(m.args[2], "") << line;
      }
    } else if (m.address == "/kata/move") {
      EXPECT_EQ(m.types, "iisisfffi") << line;
      EXPECT_EQ(m.args.size(), 9u) << line;
      ++moves;
    } else {
      ADD_FAILURE() << "not a documented message: " << line;
    }
  }
  std::printf("oscdump: %zu /kata/pose (%zu naming the motion), %zu /kata/move\n", poses, named, moves);
  EXPECT_GE(poses, kPeriods - 5);
  EXPECT_GT(named, kPeriods / 2);
  EXPECT_GT(moves, 0u);
}

TEST_F(KataSinks, ReceiversThatAreGoneCostTheOthersNothing) {
  test::UdpPoseReceiver udp;
  const std::uint16_t closed_osc_port = test::free_udp_port();  // nobody listens
  const std::uint16_t web_port = test::free_tcp_port();
  const std::string udp_spec = "udp:127.0.0.1:" + std::to_string(udp.port());
  const std::string osc_spec = "osc:127.0.0.1:" + std::to_string(closed_osc_port);
  const std::string ws_spec = "ws:" + std::to_string(web_port);
  CommandResult run;
  std::thread kata_run(
      [&] { run = kata(run_arguments() + " --sink " + osc_spec + " --sink " + ws_spec + " --sink " + udp_spec); });
  try {
    // A browser that goes away mid-stream, killed without closing its connection.
    test::HeadlessBrowser browser = open_web_display(web_port);
    EXPECT_TRUE(browser.wait_for(packets_above(10), std::chrono::seconds(8)));
    browser.kill_now();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "the browser: " << e.what();
  }
  kata_run.join();
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::printf("%s", run.out.c_str());
  EXPECT_EQ(udp.finish().size(), kPeriods);  // every period, whatever the others did
  const SinkLine u = sink_line(run.out, udp_spec), o = sink_line(run.out, osc_spec), w = sink_line(run.out, ws_spec);
  EXPECT_EQ(u.failures, 0);
  EXPECT_GE(u.packets, static_cast<long long>(kPeriods));
  // The closed port's refusals are counted for the OSC sink alone (the kernel reports
  // one on the next send: about every other message).
  EXPECT_GT(o.failures, static_cast<long long>(kPeriods) / 4) << run.out;
  EXPECT_GE(o.packets + o.failures, static_cast<long long>(kPeriods));
  // The web sink went on with nobody (or its dead browser) to write to: its packets
  // are counted, taken or failed; none was queued beyond its room.
  EXPECT_GE(w.packets + w.failures + w.queue_drops, static_cast<long long>(kPeriods));
  EXPECT_EQ(test::final_stats_figure(run.out, "overruns"), 0);
}

TEST_F(KataSinks, TheWebDisplayReconnectsByItselfWhenKataRestarts) {
  const std::uint16_t web_port = test::free_tcp_port();
  const std::string sink = " --sink ws:" + std::to_string(web_port);
  CommandResult first, second;
  std::thread first_run([&] { first = kata(run_arguments() + sink); }), second_run;
  try {
    test::HeadlessBrowser browser = open_web_display(web_port);
    EXPECT_TRUE(browser.wait_for(packets_above(0), std::chrono::seconds(8)));
    first_run.join();
    EXPECT_EQ(first.exit_code, 0) << first.out;
    // kata is gone: the page says so, and keeps trying.
    EXPECT_TRUE(browser.wait_for("document.getElementById('state').textContent !== 'open'", std::chrono::seconds(5)));
    const long long before = std::stoll(browser.text_of("packets"));
    second_run = std::thread([&] { second = kata(run_arguments() + sink); });
    EXPECT_TRUE(browser.wait_for(packets_above(before) + " && document.getElementById('state').textContent === 'open'",
                                 std::chrono::seconds(15)));
  } catch (const std::exception& e) {
    ADD_FAILURE() << "the browser: " << e.what();
  }
  if (first_run.joinable()) first_run.join();
  if (second_run.joinable()) second_run.join();
  EXPECT_EQ(second.exit_code, 0) << second.out;
}

TEST_F(KataSinks, AConfigurationFileGivesSeveralSinksAsAnArray) {
  test::UdpPoseReceiver first, second;
  const std::string config = temp_dir() + "/sinks.toml";
  std::ofstream(config) << "sink = [\"udp:127.0.0.1:" << first.port() << "\", \"udp:127.0.0.1:" << second.port()
                        << "\"]\n";
  const CommandResult run = kata(run_arguments() + " --config " + config);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_EQ(first.finish().size(), kPeriods);
  EXPECT_EQ(second.finish().size(), kPeriods);
}

TEST_F(KataSinks, BadSinkSpecsGiveOneLineErrors) {
  for (const char* bad : {"--sink osc:", "--sink osc:nohost", "--sink ws:", "--sink ws:localhost:80", "--sink tcp:1",
                          "--sink osc:127.0.0.1:9 --osc-prefix kata", "--sink ws:127.0.0.1:99999"}) {
    const CommandResult run = kata(run_arguments() + " " + std::string(bad));
    EXPECT_NE(run.exit_code, 0) << bad;
    EXPECT_EQ(run.out.find("internal error"), std::string::npos) << bad << ": " << run.out;
    EXPECT_LE(std::count(run.out.begin(), run.out.end(), '\n'), 3) << bad << ": " << run.out;
  }
}

}  // namespace
}  // namespace kata
