#pragma once
// --marker-map FILE: which source marker stands for which of the tables' markers, where
// the labels differ by more than a subject or asset prefix (MarkerLayout::find covers
// those). A TOML file of string keys and values, table name = source name:
//   "LFWT" = "LASI"
//   "male:RBAC" = "Bastian:RBAK"
// Every key must be one of the tables' user markers; no two keys may name one source
// marker. Read before the loop starts (allocates, throws).
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace kata::cli {

using MarkerMap = std::map<std::string, std::string>;

// Throws std::invalid_argument "FILE:LINE:COLUMN: ..." for a file that does not parse, a
// value that is not a string, or a key or value that is empty.
MarkerMap read_marker_map(const std::string& path);
MarkerMap parse_marker_map(std::string_view text, const std::string& path);

// The names to look for in the source, one per tables' marker: its map entry, or itself.
// Throws std::invalid_argument naming a key that is not one of `labels`, or two keys with
// one value.
std::vector<std::string> source_names(const std::vector<std::string>& labels, const MarkerMap& map,
                                      const std::string& path);

// source_names(labels, read_marker_map(path)), errors naming "--marker-map PATH".
std::vector<std::string> source_names_from_file(const std::vector<std::string>& labels, const std::string& path);

}  // namespace kata::cli
