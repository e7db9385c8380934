#pragma once
// Runs the kata binary under test (through the cross build's emulator when there is
// one), for the CLI test binaries, which define KATA_EXECUTABLE and KATA_EMULATOR.
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/loopback_udp.hpp"

namespace kata::test {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

inline CommandResult kata(const std::string& arguments) {
  const std::string emulator = KATA_EMULATOR;
  const std::string command =
      (emulator.empty() ? "" : emulator + " ") + std::string(KATA_EXECUTABLE) + " " + arguments + " 2>&1";
  CommandResult run;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) run.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

// Writes dir/kick.toml, the training plan the CLI tests share: HDM05 front kick, actor
// bd's take 001, user bk's take 007, from the folder `kick` (the real data's
// asfamc/hdm05_kickLFront). Returns the plan's path.
inline std::string write_kick_plan(const std::string& dir, const std::string& kick) {
  const std::string plan_path = dir + "/kick.toml";
  std::ofstream plan(plan_path);
  plan << "rate_hz = 30\nalign = \"dtw\"\n[[motion]]\nname = \"front_kick\"\n"
       << "actor = { file = \"" << kick << "/HDM_bd_kickLFront1Reps_001_120.amc\", skeleton = \"" << kick
       << "/HDM_bd.asf\" }\n"
       << "users = [ { file = \"" << kick << "/HDM_bk_kickLFront1Reps_007_120.amc\", skeleton = \"" << kick
       << "/HDM_bk.asf\" } ]\n";
  return plan_path;
}

// A UDP port on 127.0.0.1 nobody uses now (bound by the system, then closed): for a
// port a child process binds.
inline std::uint16_t free_port(int type) {
  std::uint16_t port = 0;
  const int fd = bind_loopback(type, port);
  if (fd >= 0) ::close(fd);
  return port;
}
inline std::uint16_t free_udp_port() { return free_port(SOCK_DGRAM); }
// The same for a TCP port (the web display's).
inline std::uint16_t free_tcp_port() { return free_port(SOCK_STREAM); }

// A scratch folder of this test process: <tmp>/<prefix>-<pid>, created if missing.
inline std::string process_temp_dir(const std::string& prefix) {
  const auto dir = std::filesystem::temp_directory_path() / (prefix + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

// Runs `kata train` on write_kick_plan's plan into dir/kick.tables (the tables the
// run and bench tests replay against); the caller checks the result.
inline CommandResult train_kick_tables(const std::string& dir, const std::string& kick) {
  return kata("train " + write_kick_plan(dir, kick) + " -o " + dir + "/kick.tables");
}

// A figure of kata run's final stats line ("final stats: ... <name> <value> ..."), or
// -1 when the line or the name is missing.
inline long long final_stats_figure(const std::string& out, const std::string& name) {
  const auto line = out.find("final stats:");
  if (line == std::string::npos) return -1;
  const auto at = out.find(name + " ", line);
  if (at == std::string::npos) return -1;
  return std::atoll(out.c_str() + at + name.size() + 1);
}

}  // namespace kata::test
