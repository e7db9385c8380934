#include "tools/run/marker_map.hpp"

#include <algorithm>
#include <stdexcept>

#include <toml++/toml.h>

#include "engine/io/input_error.hpp"

namespace kata::cli {
namespace {

std::string at(const std::string& path, const toml::source_region& region) {
  return path + ":" + std::to_string(region.begin.line) + ":" + std::to_string(region.begin.column);
}

}  // namespace

MarkerMap parse_marker_map(std::string_view text, const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(at(path, e.source()) + ": " + std::string(e.description()));
  }
  MarkerMap map;
  for (const auto& [key, node] : root) {
    const std::string name(key.str());
    const std::optional<std::string> value = node.value<std::string>();
    if (!value) {
      throw std::invalid_argument(at(path, node.source()) + ": '" + name +
                                  "' must be a string: the source's name for the tables' marker '" + name + "'");
    }
    if (name.empty() || value->empty()) throw std::invalid_argument(at(path, node.source()) + ": an empty name");
    map[name] = *value;
  }
  return map;
}

MarkerMap read_marker_map(const std::string& path) {
  constexpr std::size_t kMaxMapBytes = 1 << 20;  // a line per marker: far below a megabyte
  try {
    return parse_marker_map(read_file_bytes(path, kMaxMapBytes), path);
  } catch (const InputError& e) {
    throw std::invalid_argument(std::string("--marker-map ") + e.what());
  }
}

std::vector<std::string> source_names(const std::vector<std::string>& labels, const MarkerMap& map,
                                      const std::string& path) {
  for (const auto& [key, value] : map) {
    if (std::find(labels.begin(), labels.end(), key) == labels.end()) {
      std::string have;
      for (const std::string& label : labels) have += (have.empty() ? "" : ", ") + label;
      throw std::invalid_argument(path + ": '" + key + "' is not one of the tables' user markers (" + have + ")");
    }
    for (const auto& [other, other_value] : map) {
      if (other < key && other_value == value) {
        throw std::invalid_argument(path + ": '" + other + "' and '" + key + "' both name the source's '" + value +
                                    "'");
      }
    }
  }
  std::vector<std::string> names;
  for (const std::string& label : labels) {
    const auto found = map.find(label);
    names.push_back(found == map.end() ? label : found->second);
  }
  return names;
}

std::vector<std::string> source_names_from_file(const std::vector<std::string>& labels, const std::string& path) {
  return source_names(labels, read_marker_map(path), "--marker-map " + path);
}

}  // namespace kata::cli
