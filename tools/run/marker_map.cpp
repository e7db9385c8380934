#include "tools/run/marker_map.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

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
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--marker-map " + path + ": cannot read the file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_marker_map(text.str(), path);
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

}  // namespace kata::cli
