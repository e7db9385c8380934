#pragma once
// The C3D writer: what `kata record` and `kata convert -o FILE.c3d` write (the
// defaults: Intel, float storage, mm, no analog channels), and, through its options,
// every storage variant the reader must read (processor type, float or int16, analog
// channels, units, more than 255 labels, frame counts above 65535) for the reader's
// tests and fuzz seeds. It writes what the c3d.org user guide describes, with its own
// encoders, independent of the reader's code. Offline: returns the bytes (the caller
// writes the file; the engine writes none).
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/core/recording.hpp"

namespace kata {

enum class C3dProcessor : std::uint8_t { kIntel = 84, kDec = 85, kMips = 86 };
enum class C3dStorage { kFloat, kInt16 };

// Where a frame count above 65535 is written (POINT:FRAMES is saturated at 65535 in
// the latter two, as the writers that use them do).
enum class C3dLongFrameCount { kFloatPointFrames, kPointLongFrames, kTrialFields };

// What a C3D file holds, in the terms of a Recording: positions in mm, Z up.
struct C3dContent {
  std::vector<std::string> labels;  // one per marker
  double rate_hz = 120.0;
  std::vector<std::vector<Vec3f>> positions_mm;  // [frame][marker]
  std::vector<std::vector<bool>> valid;          // [frame][marker]; false writes residual -1
};

struct C3dWriteOptions {
  C3dProcessor processor = C3dProcessor::kIntel;
  C3dStorage storage = C3dStorage::kFloat;
  std::string units = "mm";  // "mm", "cm" or "m": positions are converted to it
  // File units per integer step in int16 storage; 0 chooses max |coordinate| / 32000.
  float int16_scale = 0.0f;
  std::size_t analog_channels = 0;
  std::size_t analog_samples_per_channel = 1;  // per point frame
  C3dLongFrameCount long_frame_count = C3dLongFrameCount::kFloatPointFrames;
  // Writes only the first N labels (to test names generated for missing labels).
  std::size_t labels_written = static_cast<std::size_t>(-1);
};

// Where the writer put a parameter, so that tests can corrupt it precisely.
struct C3dParameterLocation {
  std::size_t record = 0;  // the name-length byte
  std::size_t link = 0;    // the 16-bit offset to the next record
  std::size_t type = 0;    // the element type byte
  std::size_t data = 0;    // the first value
};

struct C3dFile {
  std::string bytes;
  std::map<std::string, C3dParameterLocation> parameters;  // by "GROUP:NAME"
  std::size_t parameter_offset = 0;                        // the 4-byte parameter section header
  std::size_t data_offset = 0;                             // first frame
  std::size_t data_end = 0;                                // one past the last frame (before padding)
  float scale = 0.0f;                                      // POINT:SCALE as written
};

C3dFile write_c3d(const C3dContent& content, const C3dWriteOptions& options = {});

// The content of a recording, for re-writing it in another storage variant.
C3dContent c3d_content(const Recording& recording);

// The file of a recording in the default variant: its bytes.
std::string format_c3d(const Recording& recording);

}  // namespace kata
