#include "engine/core/frame.hpp"

#include <algorithm>

namespace kata {

int MarkerLayout::index_of(const std::string& label) const {
  const auto it = std::find(labels.begin(), labels.end(), label);
  return it == labels.end() ? -1 : static_cast<int>(it - labels.begin());
}

std::string_view without_prefix(std::string_view label) {
  const auto colon = label.rfind(':');
  return colon == std::string_view::npos ? label : label.substr(colon + 1);
}

int MarkerLayout::find(const std::string& wanted) const {
  if (const int exact = index_of(wanted); exact >= 0) return exact;
  const std::string_view name = without_prefix(wanted);
  int found = -1;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (without_prefix(labels[i]) != name) continue;
    if (found >= 0) return -1;  // several: ambiguous
    found = static_cast<int>(i);
  }
  return found;
}

}  // namespace kata
