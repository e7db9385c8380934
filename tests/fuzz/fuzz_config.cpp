// libFuzzer target: a TOML configuration applied to a command's CLI11 options
// (tools/run/config_file, what `kata run --config` runs), with options of every kind
// it maps (number with a range, integer, unsigned, text from a set, flag, several
// values, an option in a section). A bad file yields problems, never an exception.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tests/fuzz/fuzz_target.hpp"
#include "tools/run/config_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return kata::fuzz::run_parser(data, size, [](std::string_view text) {
    CLI::App command("fuzz", "run");
    double rate = 30;
    int offset = 0;
    std::uint64_t frames = 0;
    std::string pace = "file", tables;
    bool loop = false;
    std::vector<std::string> motions;
    double idle_s = 0;
    bool kiosk = false;
    std::vector<std::string> peers;
    command.add_option("--rate", rate)->check(CLI::Range(0.1, 10000.0));
    command.add_option("--offset", offset);
    command.add_option("--frames", frames)->check(CLI::NonNegativeNumber);
    command.add_option("--tables", tables);
    command.add_option("--replay-pace", pace)->check(CLI::IsMember({"file", "loop"}));
    command.add_flag("--replay-loop", loop);
    command.add_option("--kiosk-motions", motions);
    command.add_option("--kiosk-idle-timeout", idle_s)->check(CLI::Range(0.0, 3600.0));
    command.add_flag("--kiosk-enabled,--kiosk", kiosk);  // kata run's: key kiosk.enabled
    command.add_option("--control-peer", peers);
    command.parse(std::vector<std::string>{});
    const auto problems = kata::cli::apply_config_text(command, text, "fuzz.toml", {"replay", "kiosk", "control"});
    for (const auto& p : problems) {
      if (p.message.rfind("fuzz.toml:", 0) != 0) std::abort();  // every problem says where
    }
  });
}
