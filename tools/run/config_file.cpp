#include "tools/run/config_file.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <stdexcept>

#include <toml++/toml.h>

#include "engine/io/input_error.hpp"

namespace kata::cli {
namespace {

// What a TOML value must be for an option, from CLI11's own type name of the option.
enum class ValueKind { kFlag, kInteger, kUnsigned, kNumber, kText };

ValueKind kind_of(const CLI::Option& option) {
  if (option.get_items_expected_max() == 0) return ValueKind::kFlag;
  const std::string type = option.get_type_name();
  const std::string base = type.substr(0, type.find(':'));
  if (base == "UINT") return ValueKind::kUnsigned;
  if (base == "INT") return ValueKind::kInteger;
  if (base == "FLOAT") return ValueKind::kNumber;
  if (base == "BOOLEAN") return ValueKind::kFlag;
  return ValueKind::kText;
}

const char* kind_text(ValueKind kind) {
  switch (kind) {
    case ValueKind::kFlag: return "a boolean (true or false)";
    case ValueKind::kInteger: return "an integer";
    case ValueKind::kUnsigned: return "an integer >= 0";
    case ValueKind::kNumber: return "a number";
    case ValueKind::kText: return "a string";
  }
  return "a value";
}

std::string where(const std::string& path, const toml::source_region& s) {
  return path + ":" + std::to_string(s.begin.line) + ":" + std::to_string(s.begin.column);
}

// One scalar as the text CLI11 would have received on the command line; false (and
// `why`) when the TOML type does not fit the option.
bool scalar_text(const toml::node& node, ValueKind kind, std::string& out) {
  switch (kind) {
    case ValueKind::kFlag:
      if (!node.is_boolean()) return false;
      out = *node.value<bool>() ? "true" : "false";
      return true;
    case ValueKind::kInteger:
    case ValueKind::kUnsigned:
      if (!node.is_integer()) return false;
      if (kind == ValueKind::kUnsigned && *node.value<std::int64_t>() < 0) return false;
      out = std::to_string(*node.value<std::int64_t>());
      return true;
    case ValueKind::kNumber:
      if (node.is_integer()) {
        out = std::to_string(*node.value<std::int64_t>());
        return true;
      }
      if (!node.is_floating_point()) return false;
      {
        char text[64];
        std::snprintf(text, sizeof text, "%.17g", *node.value<double>());
        out = text;
      }
      return true;
    case ValueKind::kText:
      if (!node.is_string()) return false;
      out = *node.value<std::string>();
      return true;
  }
  return false;
}

std::string normalised(std::string key) {
  for (char& c : key) {
    if (c == '-' || c == '.') c = '_';
  }
  return key;
}

struct Applier {
  CLI::App& command;
  const std::string& path;
  std::map<std::string, CLI::Option*> by_key;
  std::vector<ConfigProblem> problems;

  // At the key's position (the line a reader looks for), or an array element's.
  void problem(const toml::source_region& at, const std::string& key, const std::string& what) {
    problems.push_back({where(path, at) + ": key '" + key + "': " + what, at.begin.line, at.begin.column});
  }

  void unknown(const toml::source_region& node, const std::string& key) {
    std::string hint;
    for (const auto& [known, option] : by_key) {
      if (normalised(known) == normalised(key)) hint = " (did you mean '" + known + "'?)";
    }
    problem(node, key,
            "unknown key" + hint + "; `kata " + command.get_name() +
                " --help` lists the options, "
                "each the key of its long name");
  }

  void apply(const toml::source_region& at, const toml::node& node, const std::string& key, CLI::Option& option) {
    const ValueKind kind = kind_of(option);
    std::vector<std::string> values;
    if (const toml::array* array = node.as_array()) {
      if (option.get_items_expected_max() <= 1) {
        problem(at, key, std::string("must be ") + kind_text(kind) + ", not an array");
        return;
      }
      for (const toml::node& element : *array) {
        std::string text;
        if (!scalar_text(element, kind, text)) {
          problem(element.source(), key, std::string("every element must be ") + kind_text(kind));
          return;
        }
        values.push_back(std::move(text));
      }
    } else {
      std::string text;
      if (!scalar_text(node, kind, text)) {
        problem(at, key, std::string("must be ") + kind_text(kind));
        return;
      }
      values.push_back(std::move(text));
    }
    // Given on the command line: that value wins; the key was still checked above.
    if (option.count() > 0) return;
    try {
      for (std::string& v : values) option.add_result(std::move(v));
      option.run_callback();  // CLI11's own validators and conversion, as for the command line
    } catch (const CLI::Error& e) {
      option.clear();
      problem(at, key, e.what());
    }
  }

  void walk(const toml::table& table, const std::string& prefix, const std::vector<std::string>& sections) {
    for (const auto& [name, node] : table) {
      const std::string key = prefix.empty() ? std::string(name.str()) : prefix + "." + std::string(name.str());
      const toml::table* sub = node.as_table();
      bool is_section = false;
      for (const std::string& s : sections) is_section = is_section || (prefix.empty() && s == key);
      if (sub != nullptr && is_section) {
        walk(*sub, key, sections);
        continue;
      }
      const auto found = by_key.find(key);
      if (found == by_key.end()) {
        unknown(name.source(), key);
        continue;
      }
      apply(name.source(), node, key, *found->second);
    }
  }
};

bool is_config_option(const CLI::Option& option) {
  const auto& names = option.get_lnames();
  if (names.empty()) return false;  // positional only
  return names.front() != "config" && names.front() != "help" && names.front() != "check-config";
}

}  // namespace

std::string config_key_of(const CLI::Option& option, const std::vector<std::string>& sections) {
  return config_key_of_name(option.get_lnames().front(), sections);
}

std::string config_key_of_name(std::string name, const std::vector<std::string>& sections) {
  std::string key;
  for (const std::string& s : sections) {
    if (name.size() > s.size() + 1 && name.compare(0, s.size(), s) == 0 && name[s.size()] == '-') {
      key = s + ".";
      name = name.substr(s.size() + 1);
      break;
    }
  }
  for (char& c : name) {
    if (c == '-') c = '_';
  }
  return key + name;
}

std::vector<ConfigProblem> apply_config_text(CLI::App& command, std::string_view text, const std::string& path,
                                             const std::vector<std::string>& sections) {
  Applier applier{command, path, {}, {}};
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& at = e.source().begin;
    applier.problems.push_back(
        {path + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) + ": " + std::string(e.description()),
         at.line, at.column});
    return applier.problems;
  }
  for (CLI::Option* option : command.get_options()) {
    if (!is_config_option(*option)) continue;
    // Every long name is a key: an option renamed to carry its unit (--stats-s) keeps its
    // old name as an alias (--stats), in configurations as on the command line.
    for (const std::string& name : option->get_lnames()) applier.by_key[config_key_of_name(name, sections)] = option;
  }
  applier.walk(root, "", sections);
  // In the file's order (a TOML table iterates by key).
  std::stable_sort(applier.problems.begin(), applier.problems.end(),
                   [](const ConfigProblem& a, const ConfigProblem& b) {
                     return a.line != b.line ? a.line < b.line : a.column < b.column;
                   });
  return applier.problems;
}

std::vector<ConfigProblem> apply_config_file(CLI::App& command, const std::string& path,
                                             const std::vector<std::string>& sections) {
  std::string text;
  try {
    text = read_file_bytes(path, kMaxConfigFileBytes);
  } catch (const InputError& e) {
    return {{e.what(), 0, 0}};
  }
  return apply_config_text(command, text, path, sections);
}

void throw_if_problems(const std::string& path, const std::vector<ConfigProblem>& problems) {
  if (problems.empty()) return;
  std::string text = path + ": " + std::to_string(problems.size()) + (problems.size() == 1 ? " problem" : " problems");
  for (const ConfigProblem& p : problems) text += "\n  " + p.message;
  throw std::invalid_argument(text);
}

}  // namespace kata::cli
