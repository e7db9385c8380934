#pragma once
// The training matrix (`kata train --matrix`): does training work on anyone? Takes of
// one motion by several people, in folders (a folder per motion); every take trained
// against itself (a self pair, sync), every (actor take, user take of another person)
// pair of one motion (dtw), and every pair across motions, which the motion check must
// refuse. For each trained pair, the predictive R^2 of its regressions on the user's
// other takes of the motion. Offline: allocates, reads files.
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "engine/core/recording.hpp"
#include "engine/method/training.hpp"

namespace kata {

// Who a take is: the stem of its skeleton file (an AMC take, one skeleton per person),
// else the name of the folder it lies in. The rule of the matrix and of kata train's
// leave-one-person-out report.
std::string person_of_take(const std::string& file, const std::string& skeleton);

struct MatrixTake {
  std::string path;
  std::string motion;   // the folder's name
  std::string person;   // the skeleton's stem for an AMC take, else the folder's name
  Recording recording;  // at the matrix's rate
};

// Every .amc (with the folder's .asf whose stem begins its name, or its only .asf),
// .c3d, .bvh and .trc file of `folder`, sorted by name, resampled to rate_hz and, when
// first_s > 0, cut to its first first_s seconds. Throws InputError for a file that
// does not read and std::invalid_argument for a folder without takes.
std::vector<MatrixTake> matrix_takes(const std::string& folder, double rate_hz, double first_s = 0);

enum class MatrixPairKind { kSelf, kSameMotion, kOtherMotion };
const char* matrix_pair_kind_name(MatrixPairKind kind);  // "self", "same motion", "other motion"

struct MatrixPair {
  std::size_t actor = 0, user = 0;  // indices into the takes
  MatrixPairKind kind = MatrixPairKind::kSelf;
  bool trained = false;
  TrainingRefusal refusal = TrainingRefusal::kBadInput;  // when not trained
  std::string message;                                   // the refusal's text
  double min_r2 = 0;                                     // trained: lowest in-sample R^2 of its primitives
  std::size_t primitives = 0;
  // Trained pairs across people: mean over the user's next two takes of the motion
  // (cyclically) of the mean over primitives of the R^2 on that take; NaN when the
  // user has no other take.
  double predictive_r2 = 0;
};

struct MatrixSummary {
  std::size_t pairs = 0, trained = 0;
  std::map<std::string, std::size_t> refusals;  // refusal_name -> count
  std::vector<double> predictive_r2;            // of the trained pairs that have one
};

struct TrainingMatrix {
  std::vector<MatrixTake> takes;
  std::vector<MatrixPair> pairs;
  MatrixSummary summary(MatrixPairKind kind) const;
};

// Runs every pair described above over the takes (which it keeps). `params` are the
// plan's settings; self pairs use sync pairing and the others dtw, whatever
// params.pairing says. cross_motion = false leaves the pairs across motions out.
TrainingMatrix run_training_matrix(std::vector<MatrixTake> takes, const TrainingParams& params,
                                   bool cross_motion = true);

// The R^2 of trained tables' regressions (all variables) on a take they were not
// trained on: the take is aligned to the actor (dtw, motion check off) and calibrated
// for body size as the run time would; per primitive 1 - SSE/SST over its pairs, mean
// over the primitives that have 3 pairs or more. NaN when none has.
double held_out_r2(const Tables& tables, std::size_t motion, const Recording& actor, const Recording& take,
                   const TrainingParams& params);

}  // namespace kata
