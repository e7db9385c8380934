#pragma once
// Leave one person out, the training report's check that tables fit a visitor nobody
// recorded (`kata train`): for each motion and each person among its users, tables
// trained with the same settings on the other people's takes of the motion alone, and
// that person's takes played to them, each as a new visitor (a fresh frame step), with
// the engine's defaults. The truth of a take is its own alignment to the actor (the
// DTW pairing training makes); scored over the whole take as `kata eval --truth` scores
// (frame error and pose error, eval_run.hpp).
#include <string>
#include <vector>

#include "engine/method/training.hpp"
#include "tools/eval/eval_run.hpp"

namespace kata::cli {

struct PersonOut {
  std::string motion;
  std::string person;
  std::size_t takes = 0;        // that person's takes of the motion
  std::size_t other_takes = 0;  // the takes the tables were trained on
  bool trained = false;         // false: training without the person was refused
  std::string refusal;          // why, when not trained
  FrameErrorScore score;        // pooled over the person's takes, when trained
};

// A take's own truth: per frame, the actor frame its DTW alignment to the actor pairs it
// with, as training pairs (-1 where none). Throws std::invalid_argument when no built-in
// marker grouping fits a layout, or AlignmentError when the take cannot be aligned.
std::vector<double> aligned_truth(const Recording& take, const Recording& actor, const TrainingParams& params);

// persons[m][u]: the person of user take u of motion m (the same name for one person's
// takes). A motion whose users are all one person has nobody to leave out: no rows.
std::vector<PersonOut> leave_one_person_out(const std::vector<TrainingMotion>& motions,
                                            const std::vector<std::vector<std::string>>& persons,
                                            const TrainingParams& params);

}  // namespace kata::cli
