// `kata bench` as a user runs it (a child process) on a real recording and the real
// loop, threads and loopback UDP: the JSON report has every field and the figures
// are consistent with each other (frames stepped = packets sent = packets received,
// no drops, no allocation after start, percentiles ordered). No test here asserts a
// wall-clock latency: the machine's timing is what kata bench measures, not a given.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/mocap_data.hpp"
#include "tests/tools/allocation_report.hpp"
#include "tests/tools/kata_command.hpp"

namespace kata {
namespace {

using test::CommandResult;
using test::kata;

std::string temp_dir() { return test::process_temp_dir("kata-bench"); }

// The report: kata bench prints its JSON last on stdout; its stderr lines (the
// real-time report, what it runs) carry no brace.
nlohmann::json report(const CommandResult& run) {
  const auto brace = run.out.find('{');
  if (brace == std::string::npos) {
    ADD_FAILURE() << "no JSON in: " << run.out;
    return {};
  }
  return nlohmann::json::parse(run.out.substr(brace));
}

// A latency object: every figure present, and ordered as percentiles must be.
void expect_distribution(const nlohmann::json& d, const std::string& what) {
  SCOPED_TRACE(what);
  for (const char* key : {"count", "min", "mean", "p50", "p99", "p999", "max", "overflow"}) {
    ASSERT_TRUE(d.contains(key)) << key << " missing in " << d;
    ASSERT_TRUE(d[key].is_number()) << key << " in " << d;
  }
  EXPECT_GT(d["count"].get<long long>(), 0);
  EXPECT_GE(d["min"].get<double>(), 0.0);
  EXPECT_LE(d["min"].get<double>(), d["mean"].get<double>() + 1e-9);
  EXPECT_LE(d["mean"].get<double>(), d["max"].get<double>() + 1e-9);
  EXPECT_LE(d["p50"].get<long long>(), d["p99"].get<long long>());
  EXPECT_LE(d["p99"].get<long long>(), d["p999"].get<long long>());
  // A percentile is the bin [u, u + 1) us it falls in: never above the maximum.
  EXPECT_LE(d["p999"].get<double>(), d["max"].get<double>());
  // overflow (samples beyond 100 ms) is the machine's timing: present, not asserted.
  EXPECT_LE(d["overflow"].get<long long>(), d["count"].get<long long>());
}

// A ratio's interval: two positive numbers, low <= high.
void expect_interval(const nlohmann::json& interval, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_TRUE(interval.is_array()) << interval;
  ASSERT_EQ(interval.size(), 2u) << interval;
  EXPECT_GT(interval[0].get<double>(), 0.0);
  EXPECT_LE(interval[0].get<double>(), interval[1].get<double>());
}

// The kick tables (HDM05: actor bd, user bk), trained once per test binary, as
// kata_run_tests trains them; the replayed input is CMU 135_04 (another subject's front
// kicks, 11 s of real AMC).
class KataBench : public test::RealData {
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

  std::string bench(const std::string& extra) const {
    return "bench --tables " + tables_path_ + " --source replay:" + path("asfamc/cmu135/135_04.amc") + " --skeleton " +
           path("asfamc/cmu135/135.asf") + " " + extra;
  }
};
std::string KataBench::tables_path_;

TEST_F(KataBench, ThreeSecondsAt30HzReportEveryFieldConsistently) {
  const std::string plot = temp_dir() + "/lateness.svg";
  const CommandResult run = kata(bench("--rate 30 --duration 3 --window 0.5 --json --plot " + plot));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("real-time:"), std::string::npos) << "the real-time settings are reported once";
  const nlohmann::json j = report(run);
  ASSERT_TRUE(j.is_object());

  EXPECT_EQ(j["schema"], "kata.bench/1");
  // The run record: what a figure needs beside it to be trusted and repeated.
  const nlohmann::json& record = j["run"];
  EXPECT_EQ(record["date_utc"].get<std::string>().substr(0, 2), "20") << record;
  EXPECT_GT(record["machine"]["cpus_online"].get<int>(), 0);
  EXPECT_FALSE(record["machine"]["processor"].get<std::string>().empty());
  EXPECT_NE(record["machine"]["kernel"].get<std::string>().find("Linux"), std::string::npos);
  for (const char* key : {"clocksource", "cpuidle", "governor", "isolated_cpus"}) {
    EXPECT_FALSE(record["machine"][key].get<std::string>().empty()) << key << ": " << record;
  }
  const std::string load = record["load_average_end"].get<std::string>();
  EXPECT_EQ(std::count(load.begin(), load.end(), ' '), 2) << "three load averages: " << record;
  EXPECT_EQ(record["build"].get<std::string>().rfind("kata 0.1.0, ", 0), 0u) << record;
  EXPECT_NE(record["command"].get<std::string>().find(" bench --tables "), std::string::npos) << record;
  EXPECT_NE(record["command"].get<std::string>().find("--window 0.5 --json"), std::string::npos) << record;
  EXPECT_EQ(j["rate_hz"], 30.0);
  const long long frames = j["frames"].get<long long>();
  EXPECT_GT(frames, 0);
  // Engine windows are every other one of six: about half of 3 s at 30 Hz, never more
  // periods than deadlines in the engine's time.
  const double engine_s = j["engine_s"].get<double>();
  EXPECT_GT(engine_s, 0.0);
  EXPECT_GT(j["bare_s"].get<double>(), 0.0);
  EXPECT_LE(frames, static_cast<long long>(30.0 * engine_s) + 3);
  EXPECT_EQ(j["periods"], frames) << "a replay looping for the whole run gives a fresh frame every period";
  EXPECT_GT(j["frames_per_s"].get<double>(), 0.0);

  expect_distribution(j["end_to_end_us"], "end_to_end_us");
  EXPECT_EQ(j["end_to_end_us"]["count"], frames);
  for (const char* stage : {"arrival_to_dequeue", "dequeue_to_step_end", "step_end_to_written"}) {
    expect_distribution(j["stages_us"][stage], stage);
    EXPECT_EQ(j["stages_us"][stage]["count"], frames) << stage;
  }
  expect_distribution(j["wake_late_us"]["engine"], "wake_late_us.engine");
  expect_distribution(j["wake_late_us"]["bare"], "wake_late_us.bare");
  EXPECT_GT(j["jitter_ratio_p50"].get<double>(), 0.0);
  EXPECT_GT(j["jitter_ratio_p99"].get<double>(), 0.0);
  // Three windows of each loop: each ratio has its bootstrap interval, [low, high].
  expect_interval(j["jitter_ratio_p50_ci95"], "jitter_ratio_p50_ci95");
  expect_interval(j["jitter_ratio_p99_ci95"], "jitter_ratio_p99_ci95");
  EXPECT_EQ(j["a_a"], false);
  EXPECT_EQ(j["link"], "udp");
  EXPECT_TRUE(j["deadline_misses"].is_number_unsigned());
  EXPECT_TRUE(j["deadline_misses_bare"].is_number_unsigned());

  EXPECT_EQ(j["drops"]["total"], 0) << j["drops"];
  EXPECT_EQ(j["packets"]["sent"], frames);
  EXPECT_EQ(j["packets"]["received"], frames) << "the loopback receiver got every packet";
  EXPECT_EQ(j["packets"]["bad"], 0) << "every packet decoded, CRC included";
  EXPECT_EQ(j["packets"]["gaps"], 0);
  EXPECT_EQ(j["packets"]["out_of_order"], 0);
  test::expect_no_allocations(j["allocations_after_start"]);

  std::ifstream in(plot);
  ASSERT_TRUE(in.good()) << "no plot at " << plot;
  std::stringstream svg;
  svg << in.rdbuf();
  EXPECT_NE(svg.str().find("<svg"), std::string::npos);
  EXPECT_NE(svg.str().find("bare loop"), std::string::npos);
  EXPECT_NE(svg.str().find("engine"), std::string::npos);
  EXPECT_NE(svg.str().find("log scale"), std::string::npos);
}

// --markdown: the block docs/benchmarks.md quotes, one per run, with the same figures as
// the JSON (it is printed from it).
TEST_F(KataBench, AMarkdownReportHeadsItsTableWithTheRunAndNamesEveryFigure) {
  const CommandResult run = kata(bench("--rate 30 --duration 2 --window 0.5 --markdown"));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  for (const char* expected : {"| kata bench | |\n|---|---|\n",
                               "| date | 20",
                               "CPUs online, Linux ",
                               ", cpuidle ",
                               ", isolated CPUs ",
                               "| load average (1, 5, 15 min) | ",
                               " at the end |",
                               "| build | kata 0.1.0, ",
                               "| command | `",
                               " --markdown` |",
                               "| rate | 30 Hz, 2 s, ",
                               "| link | the UDP sink on loopback",
                               "| settings | real-time: ",
                               "| us | count | min | mean | p50 | p99 | p99.9 | max |",
                               "| arrival -> dequeue | ",
                               "| dequeue -> step end | ",
                               "| step end -> written | ",
                               "| **end to end** | ",
                               "| wake-up late, engine | ",
                               "| wake-up late, bare | ",
                               ": step end -> written | ",
                               "Jitter ratio engine/bare: p50 **",
                               "Drops 0; packets ",
                               " 0 bad, 0 gaps; allocations after start "}) {
    EXPECT_NE(run.out.find(expected), std::string::npos) << "'" << expected << "' missing in:\n" << run.out;
  }
  // A Markdown table row has the header's eight columns.
  const std::size_t row = run.out.find("| **end to end** | ");
  ASSERT_NE(row, std::string::npos);
  const std::string line = run.out.substr(row, run.out.find('\n', row) - row);
  EXPECT_EQ(std::count(line.begin(), line.end(), '|'), 9) << line;
  const CommandResult both = kata(bench("--duration 1 --json --markdown"));
  EXPECT_EQ(both.exit_code, 2) << both.out;
}

// --link serial: the measured sink is the real serial sink on a pseudo-terminal that the
// bench opens; its receiver decodes every COBS frame, so the counts are as strict as UDP's.
TEST_F(KataBench, TheSerialLinkOnAPtyIsMeasuredAsTheUdpOneIs) {
  const CommandResult run = kata(bench("--rate 30 --duration 2 --window 0.5 --link serial --json"));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const nlohmann::json j = report(run);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["link"], "serial");
  ASSERT_EQ(j["sinks"].size(), 1u) << j["sinks"];
  const nlohmann::json& sink = j["sinks"][0];
  EXPECT_EQ(sink["spec"].get<std::string>().rfind("serial:/dev/pts/", 0), 0u) << sink;
  const long long frames = j["frames"].get<long long>();
  EXPECT_GT(frames, 0);
  EXPECT_EQ(j["packets"]["sent"], frames);
  EXPECT_EQ(j["packets"]["received"], frames) << "the pty receiver got every pose packet";
  EXPECT_EQ(j["packets"]["bad"], 0) << "every COBS frame decoded, CRC included";
  EXPECT_EQ(j["packets"]["gaps"], 0);
  EXPECT_EQ(j["drops"]["total"], 0) << j["drops"];
  expect_distribution(sink["step_end_to_written_us"], "the serial sink's step end -> written");
  EXPECT_EQ(sink["step_end_to_written_us"]["count"], frames);
  test::expect_no_allocations(j["allocations_after_start"]);

  const CommandResult markdown = kata(bench("--rate 30 --duration 1 --link serial --markdown"));
  ASSERT_EQ(markdown.exit_code, 0) << markdown.out;
  EXPECT_NE(markdown.out.find("| link | the serial sink on a pseudo-terminal"), std::string::npos) << markdown.out;
  const CommandResult bad = kata(bench("--duration 1 --link carrier-pigeon"));
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.out.find("--link"), std::string::npos) << bad.out;
}

// --cpu-latency-us: the PM QoS request is held for the run where the device may be
// written (refused and said, not fatal, otherwise); a value out of range is a usage error.
TEST_F(KataBench, ACpuLatencyRequestIsHeldForTheRunOrSaidToBeRefused) {
  const CommandResult run = kata(bench("--rate 30 --duration 1 --cpu-latency-us 0 --json"));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const nlohmann::json j = report(run);
  // Granted where this process may write the device (root, on a kernel that has it).
  if (::access("/dev/cpu_dma_latency", W_OK) == 0) {
    EXPECT_EQ(j["realtime"].get<std::string>().find("CPU latency request"), std::string::npos) << j["realtime"];
  } else {
    EXPECT_NE(j["realtime"].get<std::string>().find("CPU latency request"), std::string::npos) << j["realtime"];
  }
  EXPECT_EQ(j["packets"]["received"], j["packets"]["sent"]);
  EXPECT_NE(j["run"]["command"].get<std::string>().find("--cpu-latency-us 0"), std::string::npos);
  const CommandResult bad = kata(bench("--duration 1 --cpu-latency-us -5"));
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.out.find("--cpu-latency-us"), std::string::npos) << bad.out;
}

TEST_F(KataBench, RateMaxRunsBackToBackAndStatesTheSustainedFrameRate) {
  const CommandResult run = kata(bench("--rate max --duration 1 --json"));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const nlohmann::json j = report(run);
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["rate_hz"].is_null());
  EXPECT_EQ(j["rate"], "max");
  const long long frames = j["frames"].get<long long>();
  EXPECT_GT(frames, 0);
  EXPECT_GT(j["frames_per_s"].get<double>(), 0.0);
  // No sleeping loop to compare with: no lateness and no ratio, said as nulls.
  EXPECT_TRUE(j["wake_late_us"]["engine"].is_null());
  EXPECT_TRUE(j["wake_late_us"]["bare"].is_null());
  EXPECT_TRUE(j["jitter_ratio_p50"].is_null());
  EXPECT_TRUE(j["jitter_ratio_p99"].is_null());
  EXPECT_TRUE(j["jitter_ratio_p50_ci95"].is_null());
  EXPECT_TRUE(j["jitter_ratio_p99_ci95"].is_null());
  EXPECT_EQ(j["deadline_misses"], 0);
  expect_distribution(j["end_to_end_us"], "end_to_end_us");
  EXPECT_EQ(j["packets"]["bad"], 0);
  EXPECT_EQ(j["packets"]["sent"].get<long long>() + j["drops"]["total"].get<long long>(), frames);
  EXPECT_LE(j["packets"]["received"].get<long long>(), j["packets"]["sent"].get<long long>());
  test::expect_no_allocations(j["allocations_after_start"]);

  const CommandResult text = kata(bench("--rate max --duration 0.5"));
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("frames/s sustained"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("no bare loop"), std::string::npos) << text.out;
}

TEST_F(KataBench, AnAARunComparesTheBareLoopWithItselfAndStepsNoFrame) {
  const CommandResult run = kata(bench("--rate 30 --duration 2 --window 0.25 --a-a --json"));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const nlohmann::json j = report(run);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["a_a"], true);
  EXPECT_EQ(j["frames"], 0) << "the engine's windows ran the second bare loop";
  EXPECT_TRUE(j["wake_late_us"]["engine"].is_null());
  expect_distribution(j["wake_late_us"]["bare"], "wake_late_us.bare");
  expect_distribution(j["wake_late_us"]["bare_in_engine_windows"], "wake_late_us.bare_in_engine_windows");
  EXPECT_GT(j["jitter_ratio_p99"].get<double>(), 0.0);
  expect_interval(j["jitter_ratio_p99_ci95"], "jitter_ratio_p99_ci95");
  test::expect_no_allocations(j["allocations_after_start"]);

  const CommandResult text = kata(bench("--rate 30 --duration 1 --window 0.25 --a-a"));
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("jitter ratio bare A/B (--a-a)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("95% interval"), std::string::npos) << text.out;
}

TEST_F(KataBench, WithoutRealTimePermissionItSaysSoOnceAndRuns) {
  // As the user nobody (no CAP_SYS_NICE, no CAP_IPC_LOCK, RLIMIT_RTPRIO 0), as kata run.
  if (std::system("command -v setpriv >/dev/null 2>&1") != 0) GTEST_SKIP() << "setpriv (util-linux) is not installed";
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to switch to the user nobody";
  const std::string command = "setpriv --reuid=65534 --regid=65534 --clear-groups --inh-caps=-all " +
                              std::string(KATA_EXECUTABLE) + " " + bench("--rate 50 --duration 1 --window 0.25") +
                              " 2>&1";
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  const int status = ::pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << out;
  const auto first = out.find("real-time: running without:");
  ASSERT_NE(first, std::string::npos) << out;
  EXPECT_EQ(out.find("real-time:", first + 1), std::string::npos) << "said more than once:\n" << out;
  EXPECT_NE(out.find("SCHED_FIFO"), std::string::npos) << out;
  EXPECT_NE(out.find("drops 0"), std::string::npos) << out;
  EXPECT_NE(out.find("gaps 0"), std::string::npos) << out;
}

TEST_F(KataBench, BadCommandLinesGiveOneClearError) {
  struct Case {
    std::string arguments;
    std::string says;
  };
  const std::string input = path("asfamc/cmu135/135_04.amc");
  const Case cases[] = {
      {bench("--rate fast"), "--rate: 'fast' is not a number in [0.1, 10000] (as kata run), nor 'max'"},
      {bench("--rate 0.05"), "--rate: '0.05'"},
      // A window without a whole period measured nothing, and was reported as if it had.
      {bench("--rate 1 --duration 1"), "a window of 0.5 s at 1 Hz holds no whole period: nothing to measure"},
      {bench("--rate 0"), "--rate: '0'"},
      {bench("--rate 20000"), "--rate: '20000'"},
      {bench("--rate 30x"), "--rate: '30x'"},
      {bench("--rate nan"), "--rate: 'nan'"},
      {bench("--duration-s 1 --window-s 2"), "--window-s 2 is longer than --duration-s 1"},
      {bench("--duration 1 --window 2"), "--window-s 2 is longer than --duration-s 1"},  // the old names
      {bench("--rate max --a-a"), "--a-a compares two sleeping loops: it needs a --rate in Hz, not max"},
      {bench("--duration 0"), "--duration"},
      {bench("--plot /no/such/dir/p.svg --duration 1 --window 0.5"),
       "--plot /no/such/dir/p.svg: no directory /no/such/dir"},
      {"bench --source replay:" + input, "--tables is required"},
      {"bench --tables /no/such.tables --source replay:" + input, "/no/such.tables"},
      {"bench --tables " + tables_path_ + " --source udp:5000", "kata bench plays a recording, --source replay:FILE"},
      {"bench --tables " + tables_path_ + " --source carrier-pigeon", "--source 'carrier-pigeon'"},
      {"bench --tables " + tables_path_ + " --source replay:/no/such.c3d", "/no/such.c3d"},
  };
  for (const Case& c : cases) {
    const CommandResult run = kata(c.arguments);
    EXPECT_NE(run.exit_code, 0) << c.arguments << "\n" << run.out;
    EXPECT_NE(run.out.find(c.says), std::string::npos) << c.arguments << "\n" << run.out;
    EXPECT_EQ(run.out.find("internal error"), std::string::npos) << run.out;
  }
}

}  // namespace
}  // namespace kata
