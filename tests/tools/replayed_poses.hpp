#pragma once
// What `kata run --source replay:FILE --replay-pace loop` sends, computed in the test:
// the file's frames prepared as kata run and kata eval prepare them (the tables' user
// markers by label, resampled to the tables' rate), looped, through a frame step of
// the test's own. The CLI tests compare what a real kata run sent, or what a display
// drew, with it.
#include <string>
#include <vector>

#include "engine/core/resample.hpp"
#include "engine/io/read_recording.hpp"
#include "engine/runtime/frame_step.hpp"
#include "engine/tables/tables.hpp"

namespace kata::test {

inline std::vector<PoseOutput> replayed_poses(const std::string& tables_path, const std::string& input,
                                              const std::string& skeleton, std::size_t count) {
  const Tables tables = read_tables(tables_path);
  ReadOptions read;
  read.skeleton = skeleton;
  Recording rec = select_markers(read_recording(input, read), tables.user_markers);
  if (rec.rate_hz() != tables.rate_hz) rec = resample(rec, tables.rate_hz);
  FrameStep step(tables, FrameStepParams{});
  std::vector<PoseOutput> out;
  for (std::size_t i = 0; i < count; ++i) out.push_back(step.step(rec.frame(i % rec.frame_count())));
  return out;
}

}  // namespace kata::test
