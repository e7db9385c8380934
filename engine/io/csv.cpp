#include "engine/io/csv.hpp"

#include <cstdio>

namespace kata {

std::string format_csv(const Recording& recording) {
  std::string out = "frame,time_s";
  for (const std::string& label : recording.layout().labels) {
    out += "," + label + "_x," + label + "_y," + label + "_z";
  }
  out += "\n";
  char buffer[96];
  for (std::size_t f = 0; f < recording.frame_count(); ++f) {
    std::snprintf(buffer, sizeof buffer, "%zu,%.9g", f, static_cast<double>(f) / recording.rate_hz());
    out += buffer;
    for (std::size_t k = 0; k < recording.marker_count(); ++k) {
      if (!recording.valid(f, k)) {
        out += ",,,";
        continue;
      }
      const Vec3f& p = recording.position(f, k);
      std::snprintf(buffer, sizeof buffer, ",%.9g,%.9g,%.9g", static_cast<double>(p.x()), static_cast<double>(p.y()),
                    static_cast<double>(p.z()));
      out += buffer;
    }
    out += "\n";
  }
  return out;
}

}  // namespace kata
