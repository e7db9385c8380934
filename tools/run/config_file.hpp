#pragma once
// A TOML configuration file for a command's options: every key is one of the command's
// own CLI11 options, so a value from the file goes through exactly the option
// definition (type conversion, validators, range checks) a value typed on the command
// line goes through. The command line wins: a key whose option was given there is
// checked (known key, right TOML type) but not applied.
//
// Key names: the option's long name without "--", dashes written as underscores
// (--replay-pace -> replay_pace), except that an option whose name starts with a
// section's name and a dash lives in that section's table ([kiosk] idle_timeout ->
// --kiosk-idle-timeout). A TOML string, integer, float or boolean is accepted where the
// option takes that kind of value (an integer also where a number is taken); an array
// only for an option taking several values. --config and --help are not keys.
//
// Every problem is collected, each as "FILE:LINE:COLUMN: key 'NAME': what" (the key's
// position), in the file's order, so one run lists them all. Runs before any loop starts (allocates, may throw std::bad_alloc).
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

namespace kata::cli {

struct ConfigProblem {
  std::string message;   // "FILE:LINE:COLUMN: key 'NAME': what"
  std::size_t line = 0;  // of the key (1-based), for the order problems are listed in
  std::size_t column = 0;
};

// Applies `path` to the options of `command`, which has parsed its command line (call it
// from the command's callback). `sections` are the table names options may be grouped
// under. Returns the problems (empty: every key was applied or overridden).
std::vector<ConfigProblem> apply_config_file(CLI::App& command, const std::string& path,
                                             const std::vector<std::string>& sections);

// The same over the file's text (`path` names it in the problems); what
// apply_config_file runs once it has read the file, and what the fuzz target feeds.
std::vector<ConfigProblem> apply_config_text(CLI::App& command, std::string_view text, const std::string& path,
                                             const std::vector<std::string>& sections);

// A configuration is a few hundred bytes; anything beyond this is not one.
inline constexpr std::size_t kMaxConfigFileBytes = std::size_t{1} << 20;

// The TOML key of an option (its first long name, see above), e.g. "replay.pace"; and
// of any one of its long names (each is a key: the later ones are aliases).
std::string config_key_of(const CLI::Option& option, const std::vector<std::string>& sections);
std::string config_key_of_name(std::string long_name, const std::vector<std::string>& sections);

// Throws std::invalid_argument listing every problem, one per line, when there is any.
void throw_if_problems(const std::string& path, const std::vector<ConfigProblem>& problems);

}  // namespace kata::cli
