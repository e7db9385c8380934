// libFuzzer target: a training plan's TOML (tools/train/plan, what `kata train PLAN`
// reads): the motions, recordings, settings and the user's marker grouping (`groups`, a
// set's name or a table of parts). A bad plan is refused with std::invalid_argument
// naming the plan; any other exception, a crash or a sanitizer report is a finding.
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "tests/fuzz/fuzz_target.hpp"
#include "tools/train/plan.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return kata::fuzz::run_parser(data, size, [](std::string_view text) {
    try {
      kata::cli::parse_plan(text, "fuzz.toml", "/nonexistent");
    } catch (const std::invalid_argument& e) {
      if (std::string(e.what()).rfind("fuzz.toml", 0) != 0) std::abort();  // every refusal names the plan
    }
  });
}
