#pragma once
// Runs the kata binary under test (through the cross build's emulator when there is
// one), for the CLI test binaries, which define KATA_EXECUTABLE and KATA_EMULATOR.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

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

}  // namespace kata::test
