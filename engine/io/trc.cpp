#include "engine/io/trc.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "engine/io/input_error.hpp"
#include "engine/io/text_cursor.hpp"

namespace kata {

namespace {

constexpr std::size_t kMaxTrcMarkers = 10000;

double mm_per_unit(const std::string& units, const TextCursor& at) {
  const std::string u = to_lower(units);
  if (u == "mm") return 1.0;
  if (u == "cm") return 10.0;
  if (u == "m") return 1000.0;
  at.fail("unknown Units '" + units + "' (expected mm, cm or m)");
}

}  // namespace

Recording parse_trc(std::string_view text, const std::string& file) {
  TextCursor in(text, file);
  if (!in.next_line() || !trim(in.line()).starts_with("PathFileType")) in.fail("not a TRC file (no PathFileType line)");
  if (!in.next_line()) in.fail("missing the DataRate header line");
  const auto keys = split_fields(in.line(), '\t');
  if (!in.next_line()) in.fail("missing the header values line");
  const auto values = split_fields(in.line(), '\t');
  double rate = 0.0;
  long long frames = -1, markers = -1;
  std::string units = "mm";
  for (std::size_t i = 0; i < keys.size() && i < values.size(); ++i) {
    const std::string key(trim(keys[i]));
    if (key == "DataRate") rate = in.to_double(trim(values[i]), "DataRate");
    if (key == "NumFrames") frames = in.to_integer(trim(values[i]), "NumFrames");
    if (key == "NumMarkers") markers = in.to_integer(trim(values[i]), "NumMarkers");
    if (key == "Units") units = std::string(trim(values[i]));
  }
  if (!(rate > 0.0) || !std::isfinite(rate) || rate > 100000.0) in.fail("DataRate must be a positive rate in Hz");
  if (frames < 0) in.fail("NumFrames missing or negative");
  if (markers <= 0 || markers > static_cast<long long>(kMaxTrcMarkers)) {
    in.fail("NumMarkers must be between 1 and " + std::to_string(kMaxTrcMarkers));
  }
  const double scale = mm_per_unit(units, in);

  if (!in.next_line()) in.fail("missing the marker label line");
  const auto label_fields = split_fields(in.line(), '\t');
  if (label_fields.size() < 2 || trim(label_fields[0]) != "Frame#") in.fail("label line must start with Frame#");
  MarkerLayout layout;
  for (std::size_t i = 2; i < label_fields.size(); ++i) {
    const std::string_view label = trim(label_fields[i]);
    if (!label.empty()) layout.labels.emplace_back(label);
  }
  if (layout.count() != static_cast<std::size_t>(markers)) {
    in.fail("NumMarkers is " + std::to_string(markers) + " but the label line names " + std::to_string(layout.count()) +
            " markers");
  }
  if (!in.next_line()) in.fail("missing the X1 Y1 Z1 line");

  Recording recording(layout, rate);
  recording.source.format = "trc";
  recording.source.path = file;
  recording.source.units = units;
  recording.source.up_axis = UpAxis::Z;
  // Each row holds at least one character per field: NumFrames cannot ask for more
  // rows than the rest of the file could hold.
  recording.reserve_frames(
      std::min<std::size_t>(static_cast<std::size_t>(frames), text.size() / (2 * layout.count() + 2) + 1));

  const std::size_t m = layout.count();
  std::vector<Vec3f> positions(m);
  std::vector<bool> valid(m);
  while (in.next_line()) {
    if (trim(in.line()).empty()) continue;
    const auto fields = split_fields(in.line(), '\t');
    if (fields.size() < 2 + 3 * m) {
      in.fail("row has " + std::to_string(fields.size()) + " fields, expected " + std::to_string(2 + 3 * m));
    }
    for (std::size_t k = 0; k < m; ++k) {
      const std::string_view x = trim(fields[2 + 3 * k]), y = trim(fields[3 + 3 * k]), z = trim(fields[4 + 3 * k]);
      if (x.empty() || y.empty() || z.empty()) {
        positions[k] = Vec3f::Zero();
        valid[k] = false;
        continue;
      }
      positions[k] = Vec3f(static_cast<float>(in.to_double(x, "a coordinate") * scale),
                           static_cast<float>(in.to_double(y, "a coordinate") * scale),
                           static_cast<float>(in.to_double(z, "a coordinate") * scale));
      valid[k] = true;
    }
    if (recording.frame_count() >= static_cast<std::size_t>(frames)) {
      in.fail("more rows than NumFrames (" + std::to_string(frames) + ")");
    }
    recording.append_frame(positions, valid);
  }
  if (recording.frame_count() != static_cast<std::size_t>(frames)) {
    throw InputError(file, "NumFrames is " + std::to_string(frames) + " but the file has " +
                               std::to_string(recording.frame_count()) + " rows");
  }
  return recording;
}

Recording read_trc(const std::string& path) { return parse_trc(read_file_bytes(path, kMaxInputFileBytes), path); }

std::string format_trc(const Recording& recording, const std::string& file_name) {
  std::string out;
  char buffer[64];
  const std::size_t m = recording.marker_count();
  const std::size_t frames = recording.frame_count();
  out += "PathFileType\t4\t(X/Y/Z)\t" + std::filesystem::path(file_name).filename().string() + "\n";
  out += "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  std::snprintf(buffer, sizeof buffer, "%.9g", recording.rate_hz());
  const std::string rate = buffer;
  out += rate + "\t" + rate + "\t" + std::to_string(frames) + "\t" + std::to_string(m) + "\tmm\t" + rate + "\t1\t" +
         std::to_string(frames) + "\n";
  out += "Frame#\tTime";
  for (const std::string& label : recording.layout().labels) out += "\t" + label + "\t\t";
  out += "\n\t";
  for (std::size_t k = 1; k <= m; ++k) {
    const std::string n = std::to_string(k);
    out += "\tX" + n + "\tY" + n + "\tZ" + n;
  }
  out += "\n\n";
  for (std::size_t f = 0; f < frames; ++f) {
    std::snprintf(buffer, sizeof buffer, "%zu\t%.9g", f + 1, static_cast<double>(f) / recording.rate_hz());
    out += buffer;
    for (std::size_t k = 0; k < m; ++k) {
      if (!recording.valid(f, k)) {
        out += "\t\t\t";
        continue;
      }
      const Vec3f& p = recording.position(f, k);
      // %.9g: enough significant digits for any float to read back bit-exact.
      std::snprintf(buffer, sizeof buffer, "\t%.9g\t%.9g\t%.9g", static_cast<double>(p.x()), static_cast<double>(p.y()),
                    static_cast<double>(p.z()));
      out += buffer;
    }
    out += "\n";
  }
  return out;
}

}  // namespace kata
