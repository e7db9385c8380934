// `kata run --config FILE`, as a user runs it (a child process): every key of the file
// goes through the same option definitions as the command line, the command line wins,
// every bad key is named with FILE:LINE:COLUMN (all of them, one run), and the example
// configuration the package installs (tools/service/kata.toml) is valid.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/tools/kata_command.hpp"

namespace kata {
namespace {

using test::CommandResult;
using test::kata;

class KataConfig : public ::testing::Test {
 protected:
  std::string dir = test::process_temp_dir("kata-config");
  // Any existing file passes --tables' check; --check-config opens nothing.
  std::string tables = dir + "/some.tables";

  void SetUp() override { std::ofstream(tables) << "not read by --check-config\n"; }

  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
};

TEST_F(KataConfig, AValidFileStandsInForTheCommandLine) {
  const std::string path = write("good.toml", "tables = \"" + tables +
                                                  "\"\nsource = \"replay:x.amc\"\nsink = \"udp:127.0.0.1:9001\"\n"
                                                  "rate = 60\nstats = 0.5\nstatus = \"journal\"\n"
                                                  "[replay]\npace = \"loop\"\nloop = true\n");
  const CommandResult run = kata("run --config " + path + " --check-config");
  EXPECT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("configuration OK"), std::string::npos) << run.out;
}

// An option renamed to carry its unit keeps its old name, as a key and on the command
// line: both spellings set the same value.
TEST_F(KataConfig, AnOptionsOldNameStillWorksBesideTheOneWithItsUnit) {
  for (const std::string key : {"stats_s", "stats"}) {
    const std::string path =
        write(key + ".toml", "tables = \"" + tables + "\"\nsource = \"replay:x.amc\"\nsink = \"udp:127.0.0.1:9001\"\n" +
                                 key + " = 0.5\n");
    const CommandResult run = kata("run --config " + path + " --check-config");
    EXPECT_EQ(run.exit_code, 0) << key << ": " << run.out;
  }
  for (const std::string option : {"--stats-s", "--stats"}) {
    const CommandResult run = kata("run --tables " + tables + " --source replay:x.amc --sink udp:127.0.0.1:9001 " +
                                   option + " 0.5 --check-config");
    EXPECT_EQ(run.exit_code, 0) << option << ": " << run.out;
  }
  const CommandResult bad = kata("run --tables " + tables +
                                 " --source replay:x.amc --sink udp:127.0.0.1:9001 "
                                 "--stats-s -1 --check-config");
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
}

TEST_F(KataConfig, EveryBadKeyIsNamedWithItsLine) {
  const std::string path = write("bad.toml",
                                 "tables = \"" + tables +
                                     "\"\n"                             // 1
                                     "source = \"replay:x.amc\"\n"      // 2
                                     "sink = \"udp:127.0.0.1:9001\"\n"  // 3
                                     "rat = 60\n"                       // 4 unknown key
                                     "rate = \"fast\"\n"                // 5 wrong type
                                     "stats = -1\n"                     // 6 impossible value
                                     "frames = -3\n"                    // 7 negative count
                                     "replay_pace = \"loop\"\n"         // 8 belongs in [replay]
                                     "status = \"syslog\"\n"            // 9 unknown destination
                                     "[replay]\n"                       // 10
                                     "pace = \"sometimes\"\n"           // 11 not one of file, loop
                                     "loop = 1\n");                     // 12 not a boolean
  const CommandResult run = kata("run --config " + path + " --check-config");
  EXPECT_EQ(run.exit_code, 1) << run.out;  // like every other bad input
  EXPECT_NE(run.out.find("bad.toml: 8 problems"), std::string::npos) << run.out;
  for (const char* expected : {
           "bad.toml:4:1: key 'rat': unknown key",
           "bad.toml:5:1: key 'rate': must be a number",
           "bad.toml:6:1: key 'stats': --stats-s: '-1' is not a number in [0, 86400]",
           "bad.toml:7:1: key 'frames': must be an integer >= 0",
           "bad.toml:8:1: key 'replay_pace': unknown key (did you mean 'replay.pace'?)",
           "bad.toml:9:1: key 'status': --status: 'syslog': expected stderr, journal or udp:HOST:PORT",
           "bad.toml:11:1: key 'replay.pace': --replay-pace: sometimes not in {file,loop}",
           "bad.toml:12:1: key 'replay.loop': must be a boolean (true or false)",
       }) {
    EXPECT_NE(run.out.find(expected), std::string::npos) << "missing: " << expected << "\n" << run.out;
  }
  // In the file's order.
  EXPECT_LT(run.out.find("bad.toml:4:1:"), run.out.find("bad.toml:12:1:"));
  EXPECT_EQ(run.out.find("configuration OK"), std::string::npos);
}

TEST_F(KataConfig, TheCommandLineOverridesTheFile) {
  // The file's rate is impossible, but the command line gives one: the key is checked
  // for its type only, and the run takes the command line's value.
  const std::string path = write("override.toml", "tables = \"" + tables +
                                                      "\"\nsource = \"replay:x.amc\"\nsink = \"udp:127.0.0.1:9001\"\n"
                                                      "rate = 0\n");
  EXPECT_EQ(kata("run --config " + path + " --check-config").exit_code, 1);
  const CommandResult run = kata("run --config " + path + " --rate 60 --check-config");
  EXPECT_EQ(run.exit_code, 0) << run.out;
  // A wrong type is refused even when overridden: the file is still wrong.
  const std::string typed = write("typed.toml", "tables = \"" + tables + "\"\nrate = \"x\"\n");
  const CommandResult wrong =
      kata("run --config " + typed + " --rate 60 --source replay:x --sink udp:h:1 --check-config");
  EXPECT_EQ(wrong.exit_code, 1) << wrong.out;
  EXPECT_NE(wrong.out.find("typed.toml:2:1: key 'rate': must be a number"), std::string::npos) << wrong.out;
}

TEST_F(KataConfig, MissingRequiredOptionsAndUnreadableFilesAreNamed) {
  const std::string path = write("partial.toml", "rate = 30\n");
  const CommandResult run = kata("run --config " + path + " --check-config");
  EXPECT_EQ(run.exit_code, 1) << run.out;
  EXPECT_NE(run.out.find("kata run needs --tables (key 'tables') --source (key 'source') --sink (key 'sink')"),
            std::string::npos)
      << run.out;
  const std::string broken = write("broken.toml", "rate = \n");
  const CommandResult parse = kata("run --config " + broken + " --check-config");
  EXPECT_EQ(parse.exit_code, 1) << parse.out;
  EXPECT_NE(parse.out.find("broken.toml:1:"), std::string::npos) << parse.out;
  const std::string nested = write("nested.toml", "[kiosk]\nidle = 3\n[display]\nx = 1\n");
  const CommandResult tables_unknown = kata("run --config " + nested + " --check-config");
  EXPECT_NE(tables_unknown.out.find("nested.toml:2:1: key 'kiosk.idle': unknown key"), std::string::npos)
      << tables_unknown.out;
  EXPECT_NE(tables_unknown.out.find("nested.toml:3:2: key 'display': unknown key"), std::string::npos)
      << tables_unknown.out;
  const CommandResult absent = kata("run --config " + dir + "/absent.toml --check-config");
  EXPECT_NE(absent.exit_code, 0);
  EXPECT_NE(absent.out.find("absent.toml"), std::string::npos) << absent.out;
}

TEST_F(KataConfig, TheInstalledExampleIsValid) {
  // Its tables path is the installation's (/var/lib/kata): the command line stands in.
  const CommandResult run = kata("run --config " KATA_EXAMPLE_CONFIG " --tables " + tables + " --check-config");
  EXPECT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("configuration OK"), std::string::npos) << run.out;
}

TEST_F(KataConfig, TheExamplesKioskAndControlTablesAreValidOnceUncommented) {
  // Everything from "# [kiosk]" on, uncommented: the kiosk's and the control port's keys.
  std::ifstream example(KATA_EXAMPLE_CONFIG);
  std::string text, line;
  bool kiosk_part = false;
  int uncommented = 0;
  while (std::getline(example, line)) {
    if (line.rfind("# [kiosk]", 0) == 0) kiosk_part = true;
    const bool entry = line.rfind("# [", 0) == 0 || (line.rfind("# ", 0) == 0 && line.find(" = ") != std::string::npos);
    if (kiosk_part && entry) {
      line = line.substr(2);
      ++uncommented;
    }
    text += line + "\n";
  }
  EXPECT_GE(uncommented, 16) << text;
  const std::string path = write("example-kiosk.toml", text);
  const CommandResult run = kata("run --config " + path + " --tables " + tables + " --check-config");
  EXPECT_EQ(run.exit_code, 0) << run.out << text;
  EXPECT_NE(run.out.find("configuration OK"), std::string::npos) << run.out;
}

TEST_F(KataConfig, HelpTellsAboutTheFile) {
  const CommandResult help = kata("run --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* text : {"--config", "--check-config", "TOML file holding any of these options", "[replay]",
                           "FILE:LINE:COLUMN", "the command line overrides the file", "--status", "--status-bind",
                           "[kiosk]", "[control]", "--kiosk", "--kiosk-min-r2", "--control-bind", "--control-peer"}) {
    EXPECT_NE(help.out.find(text), std::string::npos) << text;
  }
}

}  // namespace
}  // namespace kata
