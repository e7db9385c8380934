#pragma once
// The distance d between the live frame and every reference frame of every primitive,
// shared by all recognisers (method section 8). Built once from the tables (load time,
// allocates); compute() is then called once per frame without allocating.
//
// d is the root-mean-square marker distance, mm: sqrt of the mean, over the markers
// valid in BOTH the live frame and the reference frame, of the squared 3-D distance.
// A mean rather than a sum so that an occluded marker does not make a primitive look
// closer; squared distances inside the mean so that the inner loop has no sqrt (one
// sqrt per reference frame, not per marker), which keeps the 10 x 3 x 100 x 30 case
// well inside the step's budget. RMS orders matches like the Euclidean distance of the
// stacked pose vectors, normalised by the number of markers compared.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/runtime/recogniser.hpp"
#include "engine/tables/tables.hpp"

namespace kata {

class ReferenceDistances {
 public:
  // tables must have passed validate_tables. Allocates.
  explicit ReferenceDistances(const Tables& tables);

  std::size_t markers() const { return markers_; }
  // Candidates are the primitives flattened over motions, motion-major.
  std::size_t candidates() const { return candidates_.size(); }
  PrimitiveRef candidate(std::size_t c) const { return candidates_[c].ref; }
  // Candidate c's reference frames are [first_frame(c), first_frame(c) + frames(c)) of
  // the flat frame index that distances() uses.
  std::size_t first_frame(std::size_t c) const { return candidates_[c].first_frame; }
  std::size_t frames(std::size_t c) const { return candidates_[c].frames; }
  std::size_t total_frames() const { return total_frames_; }

  // Loads the live frame (coordinates[3 m + axis], NaN, non-finite or beyond 1 km = invalid; a
  // span shorter than 3 x markers leaves the rest invalid) and fills distances() for
  // every reference frame: RMS mm, or +infinity for a reference frame that shares no
  // valid marker with the live frame. Returns false, leaving distances() unspecified,
  // when no marker of the live frame is valid. noexcept, no allocation.
  bool compute(std::span<const double> coordinates) noexcept;
  std::span<const float> distances() const { return distances_; }

 private:
  struct Candidate {
    PrimitiveRef ref;
    std::size_t first_frame = 0;
    std::size_t frames = 0;
  };
  // Markers are padded to a multiple of kLanes; padding is invalid (weight 0).
  static constexpr std::size_t kLanes = 8;

  std::size_t markers_ = 0;
  std::size_t padded_ = 0;
  std::size_t total_frames_ = 0;
  std::vector<Candidate> candidates_;
  // Per reference frame, four rows of padded_ floats: x, y, z (0 where invalid) and the
  // validity weight (1 or 0). Structure of arrays so that the loop over markers is a
  // straight, vectorisable pass over contiguous memory.
  std::vector<float> reference_;
  std::vector<float> live_;  // the same four rows for the live frame
  std::vector<float> distances_;
};

}  // namespace kata
