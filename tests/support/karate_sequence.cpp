#include "tests/support/karate_sequence.hpp"

#include <string>

#include "engine/core/resample.hpp"
#include "engine/io/asf_amc.hpp"
#include "tools/train/plan.hpp"

namespace kata::test {

namespace {

// Where a piece runs to its clip's end.
constexpr std::size_t kToClipEnd = static_cast<std::size_t>(-1);

// The pieces after the training parts, cut between repetitions (at lulls of the marker
// speeds), alternating: kick, punch, side kick, kick, punch, side kick, punch, side kick.
constexpr KaratePiece kPieces[] = {{0, 120, 250}, {1, 150, 295}, {2, 190, 300},        {0, 250, kToClipEnd},
                                   {1, 295, 395}, {2, 300, 440}, {1, 395, kToClipEnd}, {2, 440, kToClipEnd}};

double fastest_marker_speed_mm_per_s(const Recording& clip, std::size_t frame) {
  double fastest = 0.0;
  for (std::size_t m = 0; m < clip.marker_count(); ++m) {
    if (!clip.valid(frame, m) || !clip.valid(frame - 1, m)) continue;
    const double speed =
        static_cast<double>((clip.position(frame, m) - clip.position(frame - 1, m)).norm()) * clip.rate_hz();
    if (speed > fastest) fastest = speed;
  }
  return fastest;
}

}  // namespace

std::string karate_plan_path() { return std::string(KATA_TEST_PLANS_DIR) + "/cmu135_karate.toml"; }

std::size_t end_of_last_rest(const Recording& clip) {
  std::size_t end = clip.frame_count();
  while (end > 1 && fastest_marker_speed_mm_per_s(clip, end - 1) > kRestSpeedMmPerS) --end;
  return end;
}

KarateSequence::KarateSequence() {
  const AsfSkeleton skeleton = read_asf(mocap_file("asfamc/cmu135/135.asf"));
  for (int m = 0; m < kKarateMotions; ++m) {
    const std::string amc = mocap_file(std::string("asfamc/cmu135/135_") + kKarateTrials[m] + ".amc");
    clips_.push_back(resample(read_amc(amc, skeleton, kDefaultAmcRateHz), 30.0));
  }
  const cli::Plan plan = cli::read_plan(karate_plan_path(), mocap_dir());
  params_ = plan.params;
  tables_ = cli::train_plan(plan).tables;
}

std::vector<KaratePiece> KarateSequence::pieces(ClipEnd end) const {
  std::vector<KaratePiece> out;
  for (KaratePiece piece : kPieces) {
    const Recording& clip = clips_[static_cast<std::size_t>(piece.motion)];
    if (piece.last == kToClipEnd) piece.last = end == ClipEnd::kLastRest ? end_of_last_rest(clip) : clip.frame_count();
    out.push_back(piece);
  }
  return out;
}

}  // namespace kata::test
