#pragma once
// The sequence file of `kata eval --sequence SEQ.toml`: recordings of known motions to
// play to the frame step one after another, so that the true switch frames are known.
//   [[play]]
//   motion = "front_kick"      # the true motion, by its name in the tables
//   file = "u1_kick2.amc"      # relative to the sequence file's folder
//   skeleton = "u1.asf"        # ASF of an AMC file
//   frames = [0, 240]          # optional: [first, last) at the file's own rate
//   truth = "u1_kick2.csv"     # optional: user frame -> actor frame (kata eval --truth), whole file
//   truth_rate_hz = 30         # optional: the truth's rate (default: the file's own)
#include <string>
#include <vector>

#include "tools/train/plan.hpp"

namespace kata::cli {

struct SequencePlay {
  std::string motion;          // a motion name (checked against the tables by the caller)
  PlanRecording recording;     // paths absolute
  std::string truth;           // absolute path, or empty
  double truth_rate_hz = 0.0;  // 0: the recording's own rate
};

// Throws std::invalid_argument naming the file and the offending key (an unknown key
// included) or the TOML syntax error with its line.
std::vector<SequencePlay> read_sequence(const std::string& path);

}  // namespace kata::cli
