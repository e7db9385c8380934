// libFuzzer target: the ground-truth CSV `kata eval --truth` reads (kata synth's format).
#include "tests/fuzz/fuzz_target.hpp"
#include "tools/eval/eval_run.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return kata::fuzz::run_parser(data, size, [](std::string_view text) { kata::cli::parse_truth(text, "fuzz.csv"); });
}
