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
//
// Precision: the reference coordinates are stored as int16 multiples of
// quantisation_step_mm() = (largest |valid reference coordinate|) / 32767, which halves
// the memory the step streams through per frame (3000 reference frames x 30 markers:
// 540 kB, inside a core's L2 cache, instead of 1.08 MB). Each stored coordinate is
// within step / 2 of the table's, so by the triangle inequality of the RMS,
// |d - d_exact| <= (sqrt 3 / 2) step (0.05 mm for a body within 2 m of its root; the
// RMS error of one coordinate is step / sqrt 12); add float rounding, about 1e-6 d.
// The live frame is not quantised. The step follows the table's largest coordinate: a
// table with a stray point metres away (still plausible, under 1 km) gets a coarser
// step for every frame, which the bound above still describes.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/runtime/recogniser.hpp"
#include "engine/tables/tables.hpp"

namespace kata {

class ReferenceDistances {
 public:
  // Which kernel compute() runs: the fastest this CPU has (on x86-64 with AVX-512F an
  // AVX-512 one, else the portable one, itself built for AVX2 + FMA where the CPU has
  // it), or the portable one (for tests that compare the two). Both compute the same
  // definition; they may differ by float rounding only (about 1e-6 d).
  enum class Kernel { kFastest, kPortable };
  // tables must have passed validate_tables. Allocates.
  explicit ReferenceDistances(const Tables& tables, Kernel kernel = Kernel::kFastest);
  bool uses_avx512() const { return avx512_; }

  std::size_t markers() const { return markers_; }
  // Candidates are the primitives flattened over motions, motion-major.
  std::size_t candidates() const { return candidates_.size(); }
  PrimitiveRef candidate(std::size_t c) const { return candidates_[c].ref; }
  // Candidate c's reference frames are [first_frame(c), first_frame(c) + frames(c)) of
  // the flat frame index that distances() uses.
  std::size_t first_frame(std::size_t c) const { return candidates_[c].first_frame; }
  std::size_t frames(std::size_t c) const { return candidates_[c].frames; }
  std::size_t total_frames() const { return total_frames_; }
  // mm; the stored reference coordinates are whole multiples of it (see above).
  double quantisation_step_mm() const { return step_mm_; }

  // Loads the live frame (coordinates[3 m + axis], NaN, non-finite or beyond 1 km = invalid; a
  // span shorter than 3 x markers leaves the rest invalid) and fills distances() for
  // every reference frame: RMS mm, or +infinity for a reference frame that shares no
  // valid marker with the live frame. Returns false, leaving distances() unspecified,
  // when no marker of the live frame is valid. noexcept, no allocation.
  bool compute(std::span<const double> coordinates) noexcept;
  std::span<const float> distances() const { return {distances_.data(), total_frames_}; }
  // The largest finite value of distances() (the recognisers' "worst distance of the
  // frame"), or -1 when every reference frame is infinite; after a compute() that
  // returned true.
  float largest_finite_distance() const { return largest_finite_; }

  // block_weight_row entry of a block of reference frames whose markers are all valid.
  static constexpr std::uint32_t kAllValid = 0xFFFFFFFFu;
  // Reference frames are stored in blocks of this many, one lane per frame (see below).
  static constexpr std::size_t kBlockFrames = 16;

 private:
  struct Candidate {
    PrimitiveRef ref;
    std::size_t first_frame = 0;
    std::size_t frames = 0;
  };

  std::size_t markers_ = 0;
  bool avx512_ = false;
  std::size_t total_frames_ = 0;
  std::size_t blocks_ = 0;  // total_frames_ rounded up to whole blocks
  std::vector<Candidate> candidates_;
  // Frames in the vector lanes: block b holds reference frames [16 b, 16 b + 16) as
  // markers x 3 rows of 16 int16, reference_[((b markers + k) 3 + axis) 16 + lane], in
  // steps of step_mm_ (0 where invalid); per_step_ = 1 / step_mm_ quantises nothing but
  // scales the live frame into the same units. The kernel then broadcasts one live coordinate against 16
  // reference frames at a time: no horizontal sum, no per-frame sqrt/divide in scalar
  // code, no padding of the markers, and a live marker that is occluded is skipped
  // instead of multiplied by 0. A block with an invalid marker in any of its frames
  // (or padding frames past the end) also gets markers rows of 16 validity weights
  // (1 or 0) in weights_, at block_weight_row_[b]; the others kAllValid.
  std::vector<std::int16_t> reference_;
  double step_mm_ = 1.0;
  double per_step_ = 1.0;  // 1 / step_mm_
  std::vector<float> weights_;
  std::vector<std::uint32_t> block_weight_row_;
  // The live frame's valid markers: their indices and their x, y, z (3 per marker).
  std::vector<std::uint16_t> live_markers_;
  std::vector<float> live_;
  float largest_finite_ = -1.0f;
  std::vector<float> distances_;  // blocks_ x 16; the first total_frames_ are distances()
};

}  // namespace kata
