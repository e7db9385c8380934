#include "tools/bench/run_record.hpp"

#include <sys/utsname.h>
#include <unistd.h>

#include <ctime>
#include <fstream>
#include <string_view>

namespace kata {

namespace {

// The file's first line; `absent` when the file cannot be read, or the line is empty.
std::string first_line(const char* path, const char* absent = "unknown") {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line) || line.empty()) return absent;
  return line;
}

std::string processor_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    // x86: "model name"; aarch64 names no model there, only "CPU implementer"/"CPU part".
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos && colon + 2 <= line.size()) return line.substr(colon + 2);
    }
  }
  return "unknown";
}

// The three load averages of /proc/loadavg ("0.52 0.61 0.70").
std::string load_average() {
  const std::string line = first_line("/proc/loadavg");
  std::size_t end = 0;
  for (int field = 0; field < 3 && end != std::string::npos; ++field) end = line.find(' ', end + (field > 0));
  return end == std::string::npos ? line : line.substr(0, end);
}

std::string compiler() {
#if defined(__clang__)
  return std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("GCC ") + __VERSION__;
#else
  return "unknown compiler";
#endif
}

}  // namespace

RunRecord RunRecord::start(std::string command) {
  RunRecord r;
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char date[40];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S UTC", &utc);
  r.date_utc = date;
  r.processor = processor_model();
  r.cpus_online = static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN));
  utsname name{};
  r.kernel = ::uname(&name) == 0 ? std::string(name.sysname) + " " + name.release + " " + name.version : "unknown";
  r.clocksource = first_line("/sys/devices/system/clocksource/clocksource0/current_clocksource");
  r.cpuidle = first_line("/sys/devices/system/cpu/cpuidle/current_driver");
  r.governor = first_line("/sys/devices/system/cpu/cpu0/cpufreq/scaling_governor", "none");
  r.isolated_cpus = first_line("/sys/devices/system/cpu/isolated", "none");
  r.load_start = load_average();
  r.build = std::string("kata ") + KATA_VERSION + ", " + KATA_BUILD_TYPE + ", " + compiler();
  r.command = std::move(command);
  return r;
}

void RunRecord::finish() { load_end = load_average(); }

nlohmann::ordered_json RunRecord::to_json() const {
  return {{"date_utc", date_utc},
          {"machine",
           {{"processor", processor},
            {"cpus_online", cpus_online},
            {"kernel", kernel},
            {"clocksource", clocksource},
            {"cpuidle", cpuidle},
            {"governor", governor},
            {"isolated_cpus", isolated_cpus}}},
          {"load_average_start", load_start},
          {"load_average_end", load_end},
          {"build", build},
          {"command", command}};
}

std::string RunRecord::markdown_rows() const {
  std::string rows = "| kata bench | |\n|---|---|\n";
  const auto row = [&](std::string_view field, const std::string& value) {
    rows.append("| ").append(field).append(" | ").append(value).append(" |\n");
  };
  row("date", date_utc);
  row("machine", processor + ", " + std::to_string(cpus_online) + " CPUs online, " + kernel + ", clock source " +
                     clocksource + ", cpuidle " + cpuidle + ", cpufreq governor " + governor + ", isolated CPUs " +
                     isolated_cpus);
  row("load average (1, 5, 15 min)",
      load_start + " at the start, " + (load_end.empty() ? "?" : load_end) + " at the end");
  row("build", build);
  // A | inside the command would end the cell.
  std::string quoted = command;
  for (std::size_t at = quoted.find('|'); at != std::string::npos; at = quoted.find('|', at + 2))
    quoted.replace(at, 1, "\\|");
  row("command", "`" + quoted + "`");
  return rows;
}

std::string shell_command_line(int argc, const char* const* argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (i > 0) line += ' ';
    const bool plain = !arg.empty() && arg.find_first_not_of(
                                           "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                           "0123456789-_./=:,+@%") == std::string_view::npos;
    if (plain) {
      line += arg;
      continue;
    }
    line += '\'';
    for (const char c : arg) {
      if (c == '\'') {
        line += "'\\''";
      } else {
        line += c;
      }
    }
    line += '\'';
  }
  return line;
}

}  // namespace kata
