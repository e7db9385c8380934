// `kata run` under a service manager, for real: this test plays systemd's side of the
// notification protocol (NOTIFY_SOCKET, an AF_UNIX datagram socket bound here, and
// WATCHDOG_USEC) and reads every datagram kata sends: READY=1 once the loop runs,
// STATUS= lines, WATCHDOG=1 while the loop is healthy and none while it is not (the
// process frozen with SIGSTOP: its first window back serves too few periods), and
// STOPPING=1 at the end. And the status line's destinations: UDP on loopback (from
// the configured address) and the journal (the journal's socket bound here, in a
// mount namespace of kata's own, root only).
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/build_info.hpp"
#include "engine/runtime/pose_output.hpp"
#include "engine/tables/tables.hpp"
#include "platform/linux/atomic_file.hpp"
#include "tests/engine/runtime/step_tables.hpp"
#include "tests/support/mocap_data.hpp"
#include "tests/tools/kata_command.hpp"
#include "tests/tools/pose_receivers.hpp"
#if KATA_WITH_REACTOR
#include "hal/reactor/reactor_codec.hpp"
#endif

namespace kata {
namespace {

using Clock = std::chrono::steady_clock;

struct Datagram {
  std::string text;
  double at_s = 0;   // since the child started
  std::string from;  // UDP: sender address
};

// A socket of this test: an AF_UNIX datagram socket at `path`, or UDP on 127.0.0.1.
class Receiver {
 public:
  static Receiver unix_datagram(const std::string& path) {
    Receiver r;
    ::unlink(path.c_str());
    r.fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
    EXPECT_EQ(::bind(r.fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << std::strerror(errno);
    ::chmod(path.c_str(), 0666);
    return r;
  }
  static Receiver udp_loopback() {
    Receiver r;
    r.fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(r.fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    socklen_t n = sizeof a;
    ::getsockname(r.fd_, reinterpret_cast<sockaddr*>(&a), &n);
    r.port_ = ntohs(a.sin_port);
    return r;
  }
  Receiver() = default;
  Receiver(Receiver&& o) noexcept : fd_(o.fd_), port_(o.port_) { o.fd_ = -1; }
  ~Receiver() {
    if (fd_ >= 0) ::close(fd_);
  }
  int port() const { return port_; }

  // Everything that arrives within timeout_ms, stamped against `start`.
  void drain(std::vector<Datagram>& out, int timeout_ms, Clock::time_point start) {
    pollfd p{fd_, POLLIN, 0};
    while (::poll(&p, 1, timeout_ms) > 0) {
      char buffer[4096];
      sockaddr_storage from{};
      socklen_t from_length = sizeof from;
      const ssize_t n = ::recvfrom(fd_, buffer, sizeof buffer, 0, reinterpret_cast<sockaddr*>(&from), &from_length);
      if (n < 0) break;
      Datagram d;
      d.text.assign(buffer, static_cast<std::size_t>(n));
      d.at_s = std::chrono::duration<double>(Clock::now() - start).count();
      if (from.ss_family == AF_INET) {
        d.from = std::to_string(ntohl(reinterpret_cast<sockaddr_in*>(&from)->sin_addr.s_addr));
      }
      out.push_back(std::move(d));
      timeout_ms = 0;
    }
  }

 private:
  int fd_ = -1;
  int port_ = 0;
};

// kata as a child process with extra environment; output to a file. `journal_dir`:
// bind-mounted over /run/systemd/journal in a mount namespace of the child's own.
pid_t spawn_kata(const std::string& arguments, const std::vector<std::string>& environment, const std::string& output,
                 const std::string& journal_dir = "") {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  if (!journal_dir.empty()) {
    if (::unshare(CLONE_NEWNS) != 0 || ::mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
        ::mount("tmpfs", "/run/systemd", "tmpfs", 0, nullptr) != 0 || ::mkdir("/run/systemd/journal", 0755) != 0 ||
        ::mount(journal_dir.c_str(), "/run/systemd/journal", nullptr, MS_BIND, nullptr) != 0) {
      ::_exit(120);
    }
  }
  for (const std::string& e : environment) ::putenv(const_cast<char*>(e.c_str()));
  const int fd = ::open(output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(fd, 1);
  ::dup2(fd, 2);
  const std::string command = std::string("exec ") + KATA_EXECUTABLE + " " + arguments;
  ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
  ::_exit(127);
}

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool running(pid_t pid) {
  int status = 0;
  return ::waitpid(pid, &status, WNOHANG) == 0;
}

std::string file_text(const std::string& path) {
  std::string text;
  if (FILE* f = std::fopen(path.c_str(), "r")) {
    char b[4096];
    std::size_t n = 0;
    while ((n = std::fread(b, 1, sizeof b, f)) > 0) text.append(b, n);
    std::fclose(f);
  }
  return text;
}

// Ends a child the test still has when an assertion returns early.
struct ChildGuard {
  pid_t pid;
  ~ChildGuard() {
    if (pid > 0 && running(pid)) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

bool has(const Datagram& d, const char* assignment) { return d.text.find(assignment) != std::string::npos; }

class KataService : public test::RealData {
 protected:
  static std::string tables_;
  std::string dir = test::process_temp_dir("kata-service");

  void SetUp() override {
    test::RealData::SetUp();
    if (tables_.empty()) {
      const test::CommandResult run = test::train_kick_tables(dir, path("asfamc/hdm05_kickLFront"));
      ASSERT_EQ(run.exit_code, 0) << run.out;
      tables_ = dir + "/kick.tables";
    }
  }
  // CMU 135_04 (front kicks, 11 s) replayed one frame per period.
  std::string replay(int sink_port) const {
    return "run --tables " + tables_ + " --source replay:" + path("asfamc/cmu135/135_04.amc") + " --skeleton " +
           path("asfamc/cmu135/135.asf") +
           " --replay-pace loop --rate 30 --sink udp:127.0.0.1:" + std::to_string(sink_port);
  }
};
std::string KataService::tables_;

TEST_F(KataService, NotifiesReadyStatusWatchdogAndStopping) {
  Receiver notify = Receiver::unix_datagram(dir + "/notify.sock");
  Receiver sink = Receiver::udp_loopback();
  Receiver status = Receiver::udp_loopback();
  // 120 frames at 30 Hz: a 4 s run that ends with the replay's --frames.
  const auto start = Clock::now();
  const pid_t pid =
      spawn_kata(replay(sink.port()) + " --frames 120 --status udp:127.0.0.1:" + std::to_string(status.port()),
                 {"NOTIFY_SOCKET=" + dir + "/notify.sock", "WATCHDOG_USEC=1000000"}, dir + "/run1.out");
  ChildGuard guard{pid};
  std::vector<Datagram> notes, lines, ignored;
  while (running(pid) && Clock::now() - start < std::chrono::seconds(30)) {
    notify.drain(notes, 50, start);
    status.drain(lines, 0, start);
    sink.drain(ignored, 0, start);
  }
  const int exit_code = wait_exit(pid);
  notify.drain(notes, 200, start);
  status.drain(lines, 0, start);
  const std::string out = file_text(dir + "/run1.out");
  ASSERT_EQ(exit_code, 0) << out;

  ASSERT_FALSE(notes.empty()) << out;
  EXPECT_TRUE(has(notes.front(), "READY=1")) << notes.front().text;
  EXPECT_TRUE(has(notes.front(), "STATUS=running at 30 Hz")) << notes.front().text;
  std::size_t watchdogs = 0, statuses = 0, stopping_at = notes.size(), last_watchdog = 0;
  for (std::size_t i = 0; i < notes.size(); ++i) {
    if (has(notes[i], "WATCHDOG=1")) {
      ++watchdogs;
      last_watchdog = i;
    }
    if (has(notes[i], "STATUS=status: mode run | source receiving | sink ok | stats: frames in")) ++statuses;
    if (has(notes[i], "STOPPING=1") && stopping_at == notes.size()) stopping_at = i;
  }
  // WATCHDOG_USEC 1 s: one keep-alive every half second of the 4 s run.
  EXPECT_GE(watchdogs, 5u) << out;
  EXPECT_LE(watchdogs, 10u) << out;
  EXPECT_GE(statuses, 2u);  // the status line, once a second
  ASSERT_LT(stopping_at, notes.size()) << "no STOPPING=1";
  EXPECT_LT(last_watchdog, stopping_at) << "a keep-alive after the run ended";
  EXPECT_TRUE(has(notes[stopping_at], "STATUS=stopping: the run has ended")) << notes[stopping_at].text;

  // The same line over UDP, from the loopback address (the default --status-bind).
  ASSERT_GE(lines.size(), 2u) << out;
  for (const Datagram& d : lines) {
    EXPECT_EQ(d.text.rfind("status: mode run | source ", 0), 0u) << d.text;
    EXPECT_NE(d.text.find("| stats: frames in "), std::string::npos) << d.text;
    EXPECT_EQ(d.from, std::to_string(INADDR_LOOPBACK));
  }
  EXPECT_NE(out.find("final stats: frames in 120 stepped 120"), std::string::npos) << out;
}

TEST_F(KataService, NoKeepAliveWhileTheLoopIsFrozen) {
  Receiver notify = Receiver::unix_datagram(dir + "/notify2.sock");
  Receiver sink = Receiver::udp_loopback();
  const auto start = Clock::now();
  const pid_t pid = spawn_kata(replay(sink.port()) + " --replay-loop --stats 0",
                               {"NOTIFY_SOCKET=" + dir + "/notify2.sock", "WATCHDOG_USEC=1000000"}, dir + "/run2.out");
  ChildGuard guard{pid};
  std::vector<Datagram> notes, ignored;
  auto collect_for = [&](double seconds) {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < until) {
      notify.drain(notes, 20, start);
      sink.drain(ignored, 0, start);
    }
  };
  // Loading the tables and the recording takes a while on a busy machine: from READY on.
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < give_up && (notes.empty() || !has(notes.front(), "READY=1")) && running(pid)) collect_for(0.05);
  ASSERT_FALSE(notes.empty()) << file_text(dir + "/run2.out");
  ASSERT_TRUE(has(notes.front(), "READY=1")) << notes.front().text;
  collect_for(1.5);
  const std::size_t before = notes.size();
  ASSERT_GE(before, 3u) << file_text(dir + "/run2.out");
  // Frozen for 2 s: control serves nothing, then its first window back is judged.
  ASSERT_EQ(::kill(pid, SIGSTOP), 0);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  notify.drain(notes, 0, start);
  const double resumed_s = std::chrono::duration<double>(Clock::now() - start).count();
  ASSERT_EQ(::kill(pid, SIGCONT), 0);
  collect_for(2.5);
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  const int exit_code = wait_exit(pid);
  notify.drain(notes, 200, start);
  const std::string out = file_text(dir + "/run2.out");
  EXPECT_EQ(exit_code, 0) << out;

  // The first window judged after the freeze spans it: unhealthy, not fed. One
  // keep-alive may still arrive just after SIGCONT: decided before the freeze, its
  // datagram was on its way when the process stopped.
  double unhealthy_at = -1, watchdog_after_unhealthy = -1;
  int decided_before_freeze = 0;
  for (std::size_t i = before; i < notes.size(); ++i) {
    if (notes[i].at_s < resumed_s) continue;
    // Either verdict is a frozen loop's: "control periods stalled" when supervision
    // judges its window before control has woken, "sustained missed periods" after
    // control counted the deadlines it skipped; which comes first is the scheduler's.
    if (unhealthy_at < 0 && has(notes[i], "STATUS=unhealthy (")) unhealthy_at = notes[i].at_s;
    if (has(notes[i], "WATCHDOG=1")) {
      if (unhealthy_at < 0)
        ++decided_before_freeze;
      else if (watchdog_after_unhealthy < 0)
        watchdog_after_unhealthy = notes[i].at_s;
    }
  }
  ASSERT_GE(unhealthy_at, 0) << "no unhealthy status after the freeze\n" << out;
  // Judged by order, not by the wall clock (a loaded machine, a sanitizer build, can
  // delay any of it): at most the one keep-alive decided before the freeze comes
  // before the unhealthy status, and a later window (half a second each) is fed again.
  // How long each took is printed, not judged.
  std::printf("[ measured ] unhealthy %.3f s after SIGCONT; keep-alives again %.3f s after that\n",
              unhealthy_at - resumed_s, watchdog_after_unhealthy < 0 ? -1.0 : watchdog_after_unhealthy - unhealthy_at);
  EXPECT_LE(decided_before_freeze, 1);
  ASSERT_GE(watchdog_after_unhealthy, 0) << "the keep-alives did not resume\n" << out;
  // The next window (half a second) is healthy again and fed: not sooner than a window.
  EXPECT_GE(watchdog_after_unhealthy - unhealthy_at, 0.3);
  EXPECT_TRUE(out.find("unhealthy (sustained missed periods)") != std::string::npos ||
              out.find("unhealthy (control periods stalled)") != std::string::npos)
      << out;
  EXPECT_NE(out.find("(watchdog not fed)"), std::string::npos) << out;
  bool stopping = false;
  for (const Datagram& d : notes) stopping = stopping || (has(d, "STOPPING=1") && has(d, "STATUS=stopping: signal"));
  EXPECT_TRUE(stopping);
}

TEST_F(KataService, StatusLinesGoToTheJournal) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root: the journal's socket is bound in a mount namespace of its own";
  // This test is journald here: the native protocol's datagrams on <dir>/journal/socket,
  // which kata sees as /run/systemd/journal/socket.
  const std::string journal = dir + "/journal";
  std::filesystem::create_directories(journal);
  Receiver socket = Receiver::unix_datagram(journal + "/socket");
  Receiver sink = Receiver::udp_loopback();
  const auto start = Clock::now();
  const pid_t pid = spawn_kata(replay(sink.port()) + " --frames 75 --status journal", {}, dir + "/run3.out", journal);
  ChildGuard guard{pid};
  std::vector<Datagram> entries, ignored;
  while (running(pid) && Clock::now() - start < std::chrono::seconds(30)) {
    socket.drain(entries, 50, start);
    sink.drain(ignored, 0, start);
  }
  const int exit_code = wait_exit(pid);
  socket.drain(entries, 100, start);
  const std::string out = file_text(dir + "/run3.out");
  ASSERT_EQ(exit_code, 0) << out;
  std::size_t lines = 0;
  for (const Datagram& d : entries) {
    if (d.text.find("MESSAGE=status: mode run | source receiving | sink ok | stats: frames in") == std::string::npos)
      continue;
    ++lines;
    EXPECT_NE(d.text.find("\nPRIORITY=6"), std::string::npos) << d.text;
    EXPECT_NE(d.text.find("\nSYSLOG_IDENTIFIER=kata"), std::string::npos) << d.text;
  }
  EXPECT_GE(lines, 1u) << out;  // 2.5 s of run, a line a second (the journal's default)
  EXPECT_EQ(out.find("kata run: status:"), std::string::npos) << "the status went to stderr too\n" << out;
}

TEST_F(KataService, TheStatusLineSaysWhenTheSourceIsSilent) {
  // A UDP marker source nobody sends to: periods go on (no input), the source is silent.
  Receiver sink = Receiver::udp_loopback();
  Receiver status = Receiver::udp_loopback();
  const auto start = Clock::now();
  const pid_t pid = spawn_kata("run --tables " + tables_ +
                                   " --source udp:127.0.0.1:0 --sink udp:127.0.0.1:" + std::to_string(sink.port()) +
                                   " --status udp:127.0.0.1:" + std::to_string(status.port()),
                               {}, dir + "/silent.out");
  ChildGuard guard{pid};
  std::vector<Datagram> lines, ignored;
  while (running(pid) && lines.size() < 2 && Clock::now() - start < std::chrono::seconds(30)) {
    status.drain(lines, 50, start);
    sink.drain(ignored, 0, start);
  }
  ::kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid), 0) << file_text(dir + "/silent.out");
  ASSERT_GE(lines.size(), 2u) << file_text(dir + "/silent.out");
  for (const Datagram& d : lines) {
    EXPECT_EQ(d.text.rfind("status: mode run | source silent | sink ok | stats: frames in 0 stepped 0", 0), 0u)
        << d.text;
  }
}

#if KATA_WITH_REACTOR
TEST_F(KataService, WaitingForTheReactorAtStartFeedsTheWatchdogSaysSoAndStopsCleanly) {
  // A kiosk switched on before its ReActor, as the unit runs it: READY, STATUS "source
  // waiting for the ReActor", a keep-alive every half watchdog interval (the engine is
  // healthy: its periods run), and exit 0 on SIGTERM (the unit then does not restart
  // it; RestartPreventExitStatus=1 2 is for bad configuration only, which this is not).
  test::StepTablesShape shape;
  shape.markers = 30;
  Tables tables = test::step_tables(shape);
  tables.user_markers = reactor::reactor_marker_labels();
  write_file_atomically(dir + "/reactor.tables", encode_tables(tables));
  Receiver notify = Receiver::unix_datagram(dir + "/notify-reactor.sock");
  Receiver sink = Receiver::udp_loopback();
  const auto start = Clock::now();
  // No USB device 1209:ffff exists here (nor under umockdev): it is waited for.
  const pid_t pid =
      spawn_kata("run --tables " + dir + "/reactor.tables --source reactor:1209:ffff --rate 30 " +
                     "--stats 1 --status stderr --sink udp:127.0.0.1:" + std::to_string(sink.port()),
                 {"NOTIFY_SOCKET=" + dir + "/notify-reactor.sock", "WATCHDOG_USEC=1000000"}, dir + "/reactor.out");
  ChildGuard guard{pid};
  std::vector<Datagram> notes, packets;
  while (running(pid) && Clock::now() - start < std::chrono::seconds(4)) {
    notify.drain(notes, 50, start);
    sink.drain(packets, 0, start);
  }
  ASSERT_TRUE(running(pid)) << file_text(dir + "/reactor.out");
  ::kill(pid, SIGTERM);
  const int exit_code = wait_exit(pid);
  notify.drain(notes, 200, start);
  const std::string out = file_text(dir + "/reactor.out");
  EXPECT_EQ(exit_code, 0) << out;
  EXPECT_NE(out.find("kata: waiting for the ReActor (no USB device 1209:ffff is connected)"), std::string::npos) << out;
  std::size_t ready = 0, watchdogs = 0, waiting = 0;
  for (const Datagram& d : notes) {
    ready += has(d, "READY=1") ? 1 : 0;
    watchdogs += has(d, "WATCHDOG=1") ? 1 : 0;
    waiting += has(d, "STATUS=status: mode run | source waiting for the ReActor 1209:ffff | sink ok") ? 1 : 0;
  }
  EXPECT_EQ(ready, 1u) << out;
  EXPECT_GE(watchdogs, 4u) << out;  // about 4 s at one every 0.5 s, less the start
  EXPECT_GE(waiting, 2u) << out;
  EXPECT_GE(packets.size(), 90u);  // no-input packets at the rate meanwhile
  EXPECT_NE(out.find("stopped by signal 15"), std::string::npos) << out;
  // The unit restarts on failure only and not for exit codes 1 and 2: a clean 0 is final.
  const std::string unit = file_text(std::string(KATA_SOURCE_ROOT) + "/tools/service/kata.service");
  EXPECT_NE(unit.find("Restart=on-failure"), std::string::npos);
  EXPECT_NE(unit.find("RestartPreventExitStatus=1 2"), std::string::npos);
}
#endif

TEST_F(KataService, TheUdpStatusSocketBindsOnlyToTheConfiguredAddress) {
  // 192.0.2.1 (TEST-NET-1) is no address of this host: refused before anything runs.
  const test::CommandResult run =
      test::kata(replay(9) + " --frames 3 --status udp:127.0.0.1:9 --status-bind 192.0.2.1");
  EXPECT_EQ(run.exit_code, 1) << run.out;
  EXPECT_NE(run.out.find("status udp:127.0.0.1:9: bind to '192.0.2.1': Cannot assign requested address"),
            std::string::npos)
      << run.out;
  const test::CommandResult family = test::kata(replay(9) + " --frames 3 --status udp:127.0.0.1:9 --status-bind ::1");
  EXPECT_EQ(family.exit_code, 1) << family.out;
  EXPECT_NE(family.out.find("bind address '::1' is not of the destination's family"), std::string::npos) << family.out;
}

// What the unit grants, without systemd: a non-root user (nobody) holding only
// CAP_SYS_NICE and CAP_IPC_LOCK, ambient and bounding as AmbientCapabilities= and
// CapabilityBoundingSet= set them, gets everything the real-time setup asks for
// (SCHED_FIFO for every thread, mlockall); the same user without them does not.
TEST_F(KataService, TheUnitsTwoCapabilitiesAreAllTheRealTimeSetupNeeds) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root: setpriv gives another user capabilities";
  Receiver sink = Receiver::udp_loopback();
  const std::string as_nobody = "/usr/bin/setpriv --reuid=65534 --regid=65534 --clear-groups ";
  const std::string caps =
      "--inh-caps=-all,+sys_nice,+ipc_lock --ambient-caps=+sys_nice,+ipc_lock "
      "--bounding-set=-all,+sys_nice,+ipc_lock ";
  const std::string run = replay(sink.port()) + " --frames 30 --stats 0";
  ::chmod(dir.c_str(), 0755);
  std::vector<Datagram> ignored;
  for (const bool granted : {true, false}) {
    const std::string out_file = dir + (granted ? "/caps.out" : "/nocaps.out");
    const auto start = Clock::now();
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int fd = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      const std::string command =
          "exec " + as_nobody + (granted ? caps : "--bounding-set=-all ") + KATA_EXECUTABLE + " " + run;
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ChildGuard guard{pid};
    while (running(pid) && Clock::now() - start < std::chrono::seconds(30)) sink.drain(ignored, 50, start);
    const int exit_code = wait_exit(pid);
    const std::string out = file_text(out_file);
    ASSERT_EQ(exit_code, 0) << out;
    // A sanitizer build never locks memory (its shadow memory cannot be locked) and says
    // so; the capabilities are then judged on the scheduling alone.
    if (granted) {
      if (KATA_SANITIZED_BUILD) {
        EXPECT_NE(out.find("memory locking: skipped in a sanitizer build"), std::string::npos) << out;
        EXPECT_EQ(out.find("SCHED_FIFO priority"), std::string::npos) << out;
      } else {
        EXPECT_NE(out.find("kata run: real-time: all granted"), std::string::npos) << out;
      }
    } else {
      EXPECT_NE(out.find("SCHED_FIFO priority"), std::string::npos) << out;
      if (!KATA_SANITIZED_BUILD) {
        EXPECT_NE(out.find("mlockall"), std::string::npos) << out;
      }
    }
    EXPECT_NE(out.find("final stats: frames in 30 stepped 30"), std::string::npos) << out;
  }
}

// kata run --kiosk (docs/kiosk.md, "kata run --kiosk"): the kiosk's processor, its
// trainer thread and its control port in the real binary.
class KataKiosk : public KataService {
 protected:
  std::string key_path = dir + "/control.key";
  void SetUp() override {
    KataService::SetUp();
    std::filesystem::remove(key_path);
    std::ofstream(key_path) << "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff\n";
    ::chmod(key_path.c_str(), 0600);
  }
  // kata run --kiosk replaying the kicks in a loop to pose_port, its status lines to
  // status_port, its control port on control_port with the installation's key; the
  // kiosk's own settings in `kiosk_options`; output into `out_file`.
  pid_t spawn_kiosk(int pose_port, int status_port, int control_port, const std::string& kiosk_options,
                    const std::string& out_file) {
    // These sessions calibrate first (--kiosk-play-first false): what they check is the
    // calibration's swap; the play-first flow is KioskSession's.
    return spawn_kata(replay(pose_port) + " --replay-loop --kiosk --kiosk-play-first false " + kiosk_options +
                          " --status udp:127.0.0.1:" + std::to_string(status_port) +
                          " --control-bind 127.0.0.1:" + std::to_string(control_port) + " --control-key " + key_path,
                      {}, out_file);
  }
  // The first status line at or after `from` that contains `text`, or nullptr.
  static const Datagram* line_with(const std::vector<Datagram>& lines, const std::string& text, std::size_t from = 0) {
    for (std::size_t i = from; i < lines.size(); ++i) {
      if (lines[i].text.find(text) != std::string::npos) return &lines[i];
    }
    return nullptr;
  }
};

long long final_overruns(const std::string& out) { return test::final_stats_figure(out, "overruns"); }

// A 48-byte KCTL version 1 datagram whose tag is all zeros (no key), from 127.0.0.1: a
// configured peer, so only the HMAC check refuses it.
void send_unsigned_start(int port) {
  std::uint8_t bytes[48] = {'K', 'C', 'T', 'L', 1, 1, 0, 0};
  timespec now{};
  ::clock_gettime(CLOCK_REALTIME, &now);
  const std::uint64_t counter =
      static_cast<std::uint64_t>(now.tv_sec) * 1'000'000'000u + static_cast<std::uint64_t>(now.tv_nsec);
  for (int i = 0; i < 8; ++i) bytes[8 + i] = static_cast<std::uint8_t>(counter >> (8 * i));
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  EXPECT_EQ(::sendto(fd, bytes, sizeof bytes, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to), 48);
  ::close(fd);
}

TEST_F(KataKiosk, StartsInAttractRefusesForgedCommandsAndASignedStartCalibrates) {
  test::UdpPoseReceiver poses;
  Receiver status = Receiver::udp_loopback();
  const int control = test::free_udp_port();
  const std::string to = " --to udp:127.0.0.1:" + std::to_string(control) + " ";
  const auto start = Clock::now();
  // get-ready 3 s: CALIBRATE lasts long enough to be seen in a status line.
  const pid_t pid =
      spawn_kiosk(poses.port(), status.port(), control, "--kiosk-get-ready-s 3 --stats 0.2", dir + "/kiosk.out");
  ChildGuard guard{pid};
  std::vector<Datagram> lines;
  // Collects status lines until one at or after `from` contains `text` (at most 20 s).
  auto wait_for = [&](const std::string& text, std::size_t from) -> const Datagram* {
    const auto give_up = Clock::now() + std::chrono::seconds(20);
    while (running(pid) && Clock::now() < give_up) {
      status.drain(lines, 50, start);
      if (const Datagram* d = line_with(lines, text, from)) return d;
    }
    return nullptr;
  };
  const Datagram* attract =
      wait_for("status: mode attract | source receiving | sink ok | control accepted 0 rejected 0 | stats: ", 0);
  ASSERT_NE(attract, nullptr) << file_text(dir + "/kiosk.out");

  // Forged (another key, by kata control) and unsigned: counted, and nothing changes.
  const std::string other_key = dir + "/other.key";
  std::ofstream(other_key) << std::string(64, '7') << "\n";
  ::chmod(other_key.c_str(), 0600);
  const test::CommandResult forged = test::kata("control --key " + other_key + to + "start");
  ASSERT_EQ(forged.exit_code, 0) << forged.out;
  send_unsigned_start(control);
  const Datagram* refused = wait_for("control accepted 0 rejected 2 (bad-mac 2)", lines.size());
  ASSERT_NE(refused, nullptr) << file_text(dir + "/kiosk.out");
  EXPECT_EQ(refused->text.rfind("status: mode attract | ", 0), 0u) << refused->text;

  // Signed with the installation's key: ATTRACT -> CALIBRATE.
  const std::size_t before_start = lines.size();
  const test::CommandResult signed_start = test::kata("control --key " + key_path + to + "start");
  ASSERT_EQ(signed_start.exit_code, 0) << signed_start.out;
  const Datagram* calibrate = wait_for("status: mode calibrate (get-ready motion 1) |", before_start);
  ASSERT_NE(calibrate, nullptr) << file_text(dir + "/kiosk.out");
  EXPECT_NE(calibrate->text.find("| control accepted 1 rejected 2 (bad-mac 2) | stats: "), std::string::npos)
      << calibrate->text;

  ::kill(pid, SIGTERM);
  const int exit_code = wait_exit(pid);
  const std::string out = file_text(dir + "/kiosk.out");
  EXPECT_EQ(exit_code, 0) << out;
  EXPECT_NE(out.find("kata run: control datagrams on 127.0.0.1:" + std::to_string(control)), std::string::npos) << out;
  // ATTRACT's and CALIBRATE's poses are the actor's, flagged demo (bit 4), of the one motion.
  const std::vector<PosePacket> packets = poses.finish();
  ASSERT_GE(packets.size(), 10u) << out;  // the run lasts about half a second
  for (const PosePacket& p : packets) {
    ASSERT_EQ(static_cast<int>(p.flags), kPoseValid | kPoseDemo) << "sequence " << p.sequence;
    ASSERT_EQ(p.motion, 0u) << "sequence " << p.sequence;
  }
}

// The whole way to PLAY in the real binary: the replayed CMU kicks are the visitor, the
// trainer thread trains on them, and PLAY runs on their tables or says why not.
TEST_F(KataKiosk, ASignedStartCalibratesOnTheTrainerThreadAndPlays) {
  Receiver sink = Receiver::udp_loopback();
  Receiver status = Receiver::udp_loopback();
  const int control = test::free_udp_port();
  const auto start = Clock::now();
  const pid_t pid =
      spawn_kiosk(sink.port(), status.port(), control, "--kiosk-get-ready-s 0.3 --stats 0.25", dir + "/kiosk-play.out");
  ChildGuard guard{pid};
  std::vector<Datagram> lines, ignored;
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  while (running(pid) && Clock::now() < give_up && line_with(lines, "status: mode attract") == nullptr) {
    status.drain(lines, 50, start);
    sink.drain(ignored, 0, start);
  }
  const test::CommandResult sent =
      test::kata("control --key " + key_path + " --to udp:127.0.0.1:" + std::to_string(control) + " start");
  ASSERT_EQ(sent.exit_code, 0) << sent.out;
  while (running(pid) && Clock::now() < give_up && line_with(lines, "status: mode play (") == nullptr) {
    status.drain(lines, 50, start);
    sink.drain(ignored, 0, start);
  }
  ::kill(pid, SIGTERM);
  const int exit_code = wait_exit(pid);
  const std::string out = file_text(dir + "/kiosk-play.out");
  EXPECT_EQ(exit_code, 0) << out;
  ASSERT_NE(line_with(lines, "status: mode calibrate (recording motion 1) |"), nullptr) << out;
  const Datagram* play = line_with(lines, "status: mode play (");
  ASSERT_NE(play, nullptr) << out;
  // The replay does not follow what the kiosk shows (it is a fixed recording, wherever
  // the start fell in it), so whether its tables pass is up to timing: measured, both
  // "visitor tables" (a manual run) and "default tables: training failed" (this test's
  // runs). Either way PLAY says which; the swap itself is kiosk_session_tests' (a
  // synthetic visitor following the kiosk).
  const bool visitor = play->text.rfind("status: mode play (visitor tables) | ", 0) == 0;
  const bool fallback = play->text.rfind("status: mode play (default tables: ", 0) == 0;
  EXPECT_TRUE(visitor || fallback) << play->text;
  // Real threads on this noisy 2-core VM: a missed period here depends on the host, so
  // it is reported, not asserted (kiosk_session_tests proves none is missed during the
  // swap, on the simulated clock). One -j2 run of this test failed with its output lost;
  // this was the only check in it that depends on the host's timing.
  const long long overruns = final_overruns(out);
  RecordProperty("overruns", static_cast<int>(overruns));
  if (overruns != 0) std::printf("note: %lld overrun(s) on this machine during the kiosk run\n", overruns);
}

TEST_F(KataKiosk, AKioskTableInTheConfigurationRunsTheKiosk) {
  Receiver sink = Receiver::udp_loopback();
  const std::string config = dir + "/kiosk.toml";
  std::ofstream(config) << "[kiosk]\nenabled = true\nget_ready_s = 0.5\nmin_r2 = 0.7\nsession_motions = [0]\n";
  const pid_t pid =
      spawn_kata(replay(sink.port()) + " --frames 45 --stats 0.5 --config " + config, {}, dir + "/kiosk-config.out");
  ChildGuard guard{pid};
  std::vector<Datagram> ignored;
  const auto start = Clock::now();
  while (running(pid) && Clock::now() - start < std::chrono::seconds(30)) sink.drain(ignored, 50, start);
  const int exit_code = wait_exit(pid);
  const std::string out = file_text(dir + "/kiosk-config.out");
  ASSERT_EQ(exit_code, 0) << out;
  EXPECT_NE(out.find("kata run: status: mode attract | source receiving | sink ok | stats: "), std::string::npos)
      << out;
  EXPECT_NE(out.find("final stats: frames in 45 stepped 45"), std::string::npos) << out;
}

TEST_F(KataKiosk, ABadKioskValueIsRefusedWithItsKeyNamed) {
  // Typed: a usage error, as any number out of its option's range.
  const test::CommandResult line = test::kata(replay(9) + " --kiosk --kiosk-min-r2 1.5 --check-config");
  EXPECT_EQ(line.exit_code, 2) << line.out;
  EXPECT_NE(line.out.find("--kiosk-min-r2: '1.5' is not a number in [0, 1]"), std::string::npos) << line.out;
  // The same when it runs (not only when checked), and for a motion the tables lack.
  const test::CommandResult motion = test::kata(replay(9) + " --kiosk --kiosk-session-motions 3");
  EXPECT_EQ(motion.exit_code, 1) << motion.out;
  EXPECT_NE(motion.out.find("--kiosk-session-motions (config kiosk.session_motions) [0]: motion 3 does not exist"),
            std::string::npos)
      << motion.out;
  // In a configuration file: every bad value at once, each at its line.
  const std::string config = dir + "/bad-kiosk.toml";
  std::ofstream(config) << "[kiosk]\nenabled = true\nplay_absence_s = -1.0\nmin_r2 = 2.0\n";
  const test::CommandResult file = test::kata(replay(9) + " --config " + config + " --check-config");
  EXPECT_EQ(file.exit_code, 1) << file.out;
  EXPECT_NE(file.out.find("bad-kiosk.toml:3:1: key 'kiosk.play_absence_s'"), std::string::npos) << file.out;
  EXPECT_NE(file.out.find("'-1' is not a number in [0.1, 86400]"), std::string::npos) << file.out;
  EXPECT_NE(file.out.find("bad-kiosk.toml:4:1: key 'kiosk.min_r2'"), std::string::npos) << file.out;
  EXPECT_NE(file.out.find("'2' is not a number in [0, 1]"), std::string::npos) << file.out;
}

TEST_F(KataKiosk, ControlOptionsWithoutTheKioskAreRefused) {
  const test::CommandResult line =
      test::kata(replay(9) + " --control-bind 127.0.0.1:7010 --control-key " + key_path + " --check-config");
  EXPECT_EQ(line.exit_code, 2) << line.out;  // the command line's mistake: a usage error
  EXPECT_NE(line.out.find("need --kiosk ([kiosk] enabled = true): without the kiosk there is nothing to command"),
            std::string::npos)
      << line.out;
  const std::string config = dir + "/control-only.toml";
  std::ofstream(config) << "[control]\nbind = \"127.0.0.1:7010\"\nkey = \"" << key_path << "\"\n";
  const test::CommandResult file = test::kata(replay(9) + " --config " + config);
  EXPECT_EQ(file.exit_code, 1) << file.out;  // the configuration's: refused as bad configuration
  EXPECT_NE(file.out.find("without the kiosk there is nothing to command"), std::string::npos) << file.out;
  // With the kiosk, a bind without a key is refused too.
  const test::CommandResult no_key = test::kata(replay(9) + " --kiosk --control-bind 127.0.0.1:7010 --check-config");
  EXPECT_EQ(no_key.exit_code, 2) << no_key.out;
  EXPECT_NE(no_key.out.find("needs both --control-bind (key control.bind) and --control-key"), std::string::npos)
      << no_key.out;
}

}  // namespace
}  // namespace kata
