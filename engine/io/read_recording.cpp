#include "engine/io/read_recording.hpp"

#include <filesystem>

#include "engine/io/asf_amc.hpp"
#include "engine/io/bvh.hpp"
#include "engine/io/c3d.hpp"
#include "engine/io/input_error.hpp"
#include "engine/io/text_cursor.hpp"
#include "engine/io/trc.hpp"

namespace kata {

Recording read_recording(const std::string& path, const ReadOptions& options) {
  const std::string extension = to_lower(std::filesystem::path(path).extension().string());
  if (options.skeleton && extension != ".amc") {
    throw InputError(path, "a skeleton (--skeleton) belongs to an AMC file, not to a " + extension + " file");
  }
  if (extension == ".c3d") return read_c3d(path);
  if (extension == ".trc") return read_trc(path);
  if (extension == ".bvh") {
    BvhOptions bvh;
    if (options.bvh_mm_per_unit) bvh.mm_per_unit = *options.bvh_mm_per_unit;
    return read_bvh(path, bvh);
  }
  if (extension == ".amc") {
    if (!options.skeleton) throw InputError(path, "an AMC file needs its ASF skeleton (--skeleton FILE.asf)");
    const AsfSkeleton skeleton = read_asf(*options.skeleton);
    return read_amc(path, skeleton, options.amc_rate_hz.value_or(kDefaultAmcRateHz));
  }
  if (extension == ".asf")
    throw InputError(path, "an ASF file is a skeleton without motion: read its AMC with --skeleton");
  throw InputError(path, "unknown file type '" + extension + "' (kata reads .c3d, .amc with .asf, .bvh, .trc)");
}

}  // namespace kata
