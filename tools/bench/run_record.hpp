#pragma once
// What a latency figure needs beside it to be trusted and repeated: when it was taken,
// on what machine (processor, CPUs online, kernel, clock source, load before and after),
// by which build, with which command. kata bench puts it in its JSON ("run") and heads
// its --markdown table with it, so that docs/benchmarks.md quotes each run as the
// command printed it rather than as someone copied it.
#include <string>

#include <nlohmann/json.hpp>

namespace kata {

struct RunRecord {
  std::string date_utc;     // "2026-12-24 08:20:11 UTC", at the start
  std::string processor;    // /proc/cpuinfo's first "model name" (or "unknown")
  int cpus_online = 0;      // sysconf(_SC_NPROCESSORS_ONLN)
  std::string kernel;       // uname: release and version
  std::string clocksource;  // /sys/devices/system/clocksource/clocksource0/current_clocksource
  // What decides how fast an idle CPU wakes and whether the loop's CPUs are shared:
  // the cpuidle driver (/sys/devices/system/cpu/cpuidle/current_driver), the cpufreq
  // governor of CPU 0 ("none" without cpufreq), the isolated CPUs ("none").
  std::string cpuidle;
  std::string governor;
  std::string isolated_cpus;
  std::string load_start;  // /proc/loadavg's three averages, at the start
  std::string load_end;    // the same at the end (finish())
  std::string build;       // "kata 0.1.0, Release, GCC 12.2.0"
  std::string command;     // the command line as given, each argument quoted as a shell would need

  // Everything but load_end, now. `command` is the command line to record.
  static RunRecord start(std::string command);
  // Reads the load average again.
  void finish();

  nlohmann::ordered_json to_json() const;
  // The "| field | value |" rows of a Markdown table (with its header), one per field.
  std::string markdown_rows() const;
};

// argv as one line a shell would read back: arguments with characters a shell treats
// specially are single-quoted.
std::string shell_command_line(int argc, const char* const* argv);

}  // namespace kata
