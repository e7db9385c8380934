#pragma once
// The checks every command puts on its numeric options, and the error for a command line
// that parses but does not make sense. One mechanism, so that every option refuses the
// same things the same way: CLI11's own Range lets "nan" through (every comparison with
// NaN is false) and words its limits with 300 digits.
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "engine/io/input_error.hpp"  // number_text

namespace kata::cli {

// A finite number in [lo, hi]; "--rate: 'nan' is not a number in [0.1, 10000]".
CLI::Validator number_in(double lo, double hi);
// A finite number in (lo, hi]: above lo (a rate, a duration, a scale), at most hi.
CLI::Validator number_above(double lo, double hi);

// kata run's and kata bench's --rate, control periods per second: [0.1, kMaxLoopRateHz]
// (slower than 0.1 Hz, a period of 10 s, is no control loop).
CLI::Validator loop_rate();

// A command-line mistake found after parsing: options that do not go together, or a
// value that only the command can judge. Reported as CLI11's own errors are: exit 2
// (README, "Exit status"), with where to look for usage.
inline CLI::ValidationError usage_error(const std::string& what) { return CLI::ValidationError(what); }

// What `parse` makes of an option's spec, or a usage error that names the option
// ("--to: '127.0.0.1': expected HOST:PORT"); the spec parsers (net::parse_*) throw
// std::invalid_argument naming the value alone.
template <typename Parse>
auto named_spec(const std::string& option, const std::string& spec, Parse parse) -> decltype(parse(spec)) {
  try {
    return parse(spec);
  } catch (const std::invalid_argument& e) {
    throw usage_error(option + ": " + e.what());
  }
}

// Refuses an output whose folder does not exist, before any work is done and before
// any other output is written: "--truth out/t.csv: no directory out" (a usage error).
// `option` may be empty (a positional or -o named by its path alone).
void check_output_folder(const std::string& option, const std::string& path);

}  // namespace kata::cli
