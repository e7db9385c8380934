// Recognition on real recordings of one person (CMU subject 135): front kick (135_04),
// oi-zuki punch (135_09) and side kick (135_11), played one after another
// (tests/support/karate_sequence.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/runtime/recogniser.hpp"
#include "engine/runtime/recognition_metrics.hpp"
#include "engine/synth/ordered_draws.hpp"
#include "tests/support/karate_sequence.hpp"
#include "tests/support/mocap_data.hpp"

namespace kata {
namespace {

using test::ClipEnd;
using test::KaratePiece;

struct RecognitionRun {
  std::vector<int> recognised;  // per frame, the recognised motion (-1: no decision)
  RecognitionScore score;
};

struct Runs {
  RecognitionRun instant, one_pass_dp, smoothed;
};

class RecognitionSequence : public test::RealData {
 protected:
  void SetUp() override {
    RealData::SetUp();
    if (HasFatalFailure()) return;
    sequence_ = std::make_unique<test::KarateSequence>();
    const Tables& tables = sequence_->tables();
    for (std::size_t k = 0; k < tables.user_root_markers.size(); ++k) root_.push_back(tables.user_root_markers[k]);
  }

  const Tables& tables() const { return sequence_->tables(); }

  // Root-relative coordinates of every frame of the pieces, with Gaussian noise of
  // noise_mm (standard deviation per coordinate) on the marker positions.
  std::vector<std::vector<double>> coordinates(const std::vector<KaratePiece>& pieces, double noise_mm,
                                               std::vector<int>* truth) const {
    std::mt19937 rng(135);
    std::normal_distribution<float> noise(0.0f, static_cast<float>(noise_mm));
    std::vector<std::vector<double>> out;
    for (const KaratePiece& piece : pieces) {
      const Recording& clip = sequence_->clips()[static_cast<std::size_t>(piece.motion)];
      Recording noisy(clip.layout(), clip.rate_hz());
      for (std::size_t f = piece.first; f < piece.last && f < clip.frame_count(); ++f) {
        std::vector<Vec3f> p;
        std::vector<bool> v;
        for (std::size_t m = 0; m < clip.marker_count(); ++m) {
          Vec3f x = clip.position(f, m);
          if (noise_mm > 0) x += draw_vector3<Vec3f>(noise, rng);
          p.push_back(x);
          v.push_back(clip.valid(f, m));
        }
        noisy.append_frame(p, v);
      }
      Eigen::VectorXd row(static_cast<Eigen::Index>(3 * clip.marker_count()));
      for (std::size_t f = 0; f < noisy.frame_count(); ++f) {
        root_relative_coordinates(noisy, f, root_, row);
        out.emplace_back(row.data(), row.data() + row.size());
        if (truth) truth->push_back(piece.motion);
      }
    }
    return out;
  }

  // One recogniser over the frames of a sequence, scored against its truth.
  RecognitionRun run(const std::vector<std::vector<double>>& frames, const RecognitionTruth& truth, RecogniserKind kind,
                     float margin_mm = 0.0f, bool print_runs = false) const {
    RecogniserParams params;
    params.kind = kind;
    params.smoothed_switch_margin_mm = margin_mm;
    auto recogniser = make_recogniser(tables(), params);
    RecognitionRun out;
    for (const auto& frame : frames) {
      const Recognition r = recogniser->step(frame);
      out.recognised.push_back(r.valid ? r.primitive.motion : -1);
    }
    if (print_runs) {
      // Runs of the recognised motion: motion x frames @ first frame.
      std::printf("  runs %s:", std::string(to_string(params.kind)).c_str());
      for (std::size_t f = 0, first = 0; f < out.recognised.size(); ++f) {
        if (f + 1 == out.recognised.size() || out.recognised[f + 1] != out.recognised[f]) {
          std::printf(" %dx%zu@%zu", out.recognised[f], f + 1 - first, first);
          first = f + 1;
        }
      }
      std::printf("\n");
    }
    out.score = score_recognition(truth, out.recognised);
    return out;
  }

  // The three recognisers over the same frames (the runs printed when noisy).
  Runs runs(const std::vector<std::vector<double>>& frames, const RecognitionTruth& truth, bool print_runs) const {
    return {run(frames, truth, RecogniserKind::kInstant, 0.0f, print_runs),
            run(frames, truth, RecogniserKind::kOnePassDp, 0.0f, print_runs),
            run(frames, truth, RecogniserKind::kSmoothed, 0.0f, print_runs)};
  }

  static void print_header(const std::vector<KaratePiece>& pieces) {
    std::printf("  pieces (motion clip-frames):");
    for (const KaratePiece& p : pieces) std::printf(" %d %zu-%zu", p.motion, p.first, p.last);
    std::printf("\n  | condition      | recogniser  | accuracy | median delay | max delay | spurious | missed |\n");
  }

  static void print(const char* condition, const char* name, const RecognitionScore& s) {
    std::printf("  | %-14s | %-11s | %8.3f | %12.1f | %9.0f | %8zu | %6zu |  delays:", condition, name, s.accuracy,
                s.median_delay_frames, s.max_delay_frames, s.spurious_switches, s.missed_switches);
    for (std::size_t d : s.delays) std::printf(" %zu", d);
    std::printf("\n");
  }

  static void print_all(const Runs& clean, const Runs& noisy) {
    print("no noise", "instant", clean.instant.score);
    print("no noise", "one_pass_dp", clean.one_pass_dp.score);
    print("no noise", "smoothed", clean.smoothed.score);
    print("30 mm noise", "instant", noisy.instant.score);
    print("30 mm noise", "one_pass_dp", noisy.one_pass_dp.score);
    print("30 mm noise", "smoothed", noisy.smoothed.score);
  }

  std::unique_ptr<test::KarateSequence> sequence_;
  std::vector<std::size_t> root_;
};

TEST_F(RecognitionSequence, InstantIsFasterThanOnePassDpAndSmoothedIgnoresNoise) {
  std::printf("  tables: %zu motions, primitives:", tables().motions.size());
  for (const MotionTable& m : tables().motions) std::printf(" %zu", m.primitives.size());
  std::printf("; user markers %zu\n", tables().user_markers.size());
  // Every piece begins and ends at rest (ClipEnd::kLastRest).
  const std::vector<KaratePiece> pieces = sequence_->pieces(ClipEnd::kLastRest);
  std::vector<int> true_motion;
  const std::vector<std::vector<double>> clean_frames = coordinates(pieces, 0.0, &true_motion);
  const RecognitionTruth truth_of_pieces = recognition_truth(true_motion, clean_frames);
  const std::vector<std::vector<double>> noisy_frames = coordinates(pieces, 30.0, nullptr);
  const Runs clean = runs(clean_frames, truth_of_pieces, false);
  const Runs noisy = runs(noisy_frames, truth_of_pieces, true);
  print_header(pieces);
  print_all(clean, noisy);
  const RecognitionScore margin_clean = run(clean_frames, truth_of_pieces, RecogniserKind::kSmoothed, 15.0f).score;
  const RecognitionScore margin_noisy = run(noisy_frames, truth_of_pieces, RecogniserKind::kSmoothed, 15.0f).score;
  print("no noise", "smoothed+15", margin_clean);
  print("30 mm noise", "smoothed+15", margin_noisy);
  std::printf("  switches (ambiguous_from-frame-onset):");
  for (const SwitchWindow& w : truth_of_pieces.switches)
    std::printf(" %zu-%zu-%zu", w.ambiguous_from, w.frame, w.onset);
  std::printf("\n");

  ASSERT_GE(clean.instant.score.switches, 6u);
  // The paper's comparison: the instant matcher sees a switch at once (0 frames), One
  // Pass DP after its trace-back lag (3 frames), at a frame accuracy of at least 0.9.
  EXPECT_GE(clean.instant.score.accuracy, 0.9);
  EXPECT_GE(clean.one_pass_dp.score.accuracy, 0.9);
  EXPECT_LT(clean.instant.score.median_delay_frames, clean.one_pass_dp.score.median_delay_frames);
  EXPECT_EQ(clean.instant.score.median_delay_frames, 0.0);
  EXPECT_EQ(clean.one_pass_dp.score.median_delay_frames, 3.0);
  // The instant matcher's weakness: noise multiplies its spurious switches, where One
  // Pass DP makes none.
  EXPECT_GE(noisy.instant.score.spurious_switches, clean.instant.score.spurious_switches + 10);
  EXPECT_EQ(noisy.one_pass_dp.score.spurious_switches, 0u);
  // Recogniser (3): no spurious switch with 30 mm of noise, median delay at most 1.
  EXPECT_EQ(noisy.smoothed.score.spurious_switches, 0u);
  EXPECT_EQ(clean.smoothed.score.spurious_switches, 0u);
  EXPECT_LE(noisy.smoothed.score.median_delay_frames, 1.0);
  EXPECT_GE(noisy.smoothed.score.accuracy, 0.9);
  EXPECT_EQ(noisy.smoothed.score.missed_switches, 0u);
  // Why the default switch margin is 0: 15 mm of hysteresis misses the switch into the
  // second front-kick piece altogether (it begins in a stance close to the side kick's).
  EXPECT_EQ(margin_noisy.missed_switches, 1u);
}

// The same sequence with the cut-off repetitions at the ends of 135_04 and 135_11
// played too (ClipEnd::kLastFrame). The front-kick clip's last 0.7 s are a step-in (the
// left foot slides 256 mm forward, never above 65 mm) that the front kick's tables,
// trained on a kick whose rear foot swings straight up, do not hold and the side
// kick's cross-step resembles: every path recogniser shows the side kick for its last
// frames, with or without noise. Pinned as measured: that one switch, and nothing else.
TEST_F(RecognitionSequence, TheCutOffStepInAtTheFrontKickClipsEndIsTheOneSwitchNoiseDoesNotCause) {
  const std::vector<KaratePiece> pieces = sequence_->pieces(ClipEnd::kLastFrame);
  std::vector<int> true_motion;
  const std::vector<std::vector<double>> clean_frames = coordinates(pieces, 0.0, &true_motion);
  const RecognitionTruth truth_of_pieces = recognition_truth(true_motion, clean_frames);
  const Runs clean = runs(clean_frames, truth_of_pieces, false);
  const Runs noisy = runs(coordinates(pieces, 30.0, nullptr), truth_of_pieces, true);
  print_header(pieces);
  print_all(clean, noisy);
  EXPECT_EQ(clean.smoothed.score.spurious_switches, 1u);
  EXPECT_EQ(noisy.smoothed.score.spurious_switches, 1u);
  EXPECT_LE(noisy.smoothed.score.median_delay_frames, 1.0);
  EXPECT_EQ(noisy.smoothed.score.missed_switches, 0u);
  // The run of the wrong motion lies in the front-kick piece's cut-off step-in: frames
  // of that piece from its last rest on.
  const RecognitionRun& smoothed = noisy.smoothed;
  // pieces[3] is the second front-kick piece, the one that runs to 135_04's end.
  std::size_t piece_start = 0;
  for (std::size_t k = 0; k < 3; ++k) piece_start += pieces[k].last - pieces[k].first;
  const KaratePiece& kick = pieces[3];
  ASSERT_EQ(kick.motion, 0);
  const std::size_t step_in_begin = piece_start + (test::end_of_last_rest(sequence_->clips()[0]) - kick.first);
  const std::size_t step_in_end = piece_start + (kick.last - kick.first);
  ASSERT_LT(step_in_begin, step_in_end);
  std::size_t wrong_in_step_in = 0, wrong_elsewhere = 0;
  for (std::size_t f = 0; f < smoothed.recognised.size(); ++f) {
    if (smoothed.recognised[f] == truth_of_pieces.motion[f]) continue;
    // A switch's own delay is not a wrong motion shown spuriously.
    bool in_delay = false;
    for (std::size_t k = 0; k < truth_of_pieces.switches.size(); ++k) {
      const SwitchWindow& w = truth_of_pieces.switches[k];
      if (f >= w.ambiguous_from && f < w.onset + smoothed.score.delays[k]) in_delay = true;
    }
    if (in_delay) continue;
    ++(f >= step_in_begin && f < step_in_end ? wrong_in_step_in : wrong_elsewhere);
  }
  std::printf(
      "  smoothed, 30 mm: %zu frames of another motion in the step-in (sequence frames %zu-%zu), %zu elsewhere\n",
      wrong_in_step_in, step_in_begin, step_in_end, wrong_elsewhere);
  EXPECT_GT(wrong_in_step_in, 0u);
  EXPECT_EQ(wrong_elsewhere, 0u);
}

}  // namespace
}  // namespace kata
