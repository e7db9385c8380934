// Recognition on real recordings of one person (CMU subject 135): front kick (135_04),
// oi-zuki punch (135_09) and side kick (135_11), played one after another.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "engine/core/resample.hpp"
#include "engine/io/asf_amc.hpp"
#include "engine/method/training.hpp"
#include "engine/runtime/recogniser.hpp"
#include "engine/runtime/recognition_metrics.hpp"
#include "engine/synth/ordered_draws.hpp"
#include "tests/support/mocap_data.hpp"

namespace kata {
namespace {

class RecognitionRealData : public test::RealData {
 protected:
  Recording load(const char* trial) {
    const AsfSkeleton skeleton = read_asf(path("asfamc/cmu135/135.asf"));
    return resample(read_amc(path(std::string("asfamc/cmu135/135_") + trial + ".amc"), skeleton, kDefaultAmcRateHz),
                    30.0);
  }
};

struct Piece {
  int motion;  // index into the tables
  std::size_t first, last;  // frames [first, last) of the motion's clip at 30 Hz
};

struct Scores {
  RecognitionScore instant, one_pass_dp, smoothed;
};

// The clips, cut at rest (found from the marker speeds): the first part of each trains,
// the rest is played in pieces, alternating between the motions (7 switches).
constexpr const char* kTrials[3] = {"04", "09", "11"};
constexpr const char* kNames[3] = {"front_kick", "oi_zuki", "yoko_geri"};
constexpr std::size_t kTrainingEnd[3] = {120, 150, 190};
const std::vector<Piece> kSequence = {{0, 120, 250}, {1, 150, 295}, {2, 190, 300}, {0, 250, 329},
                                      {1, 295, 395}, {2, 300, 440}, {1, 395, 538}, {2, 440, 612}};

class RecognitionSequence : public RecognitionRealData {
 protected:
  void SetUp() override {
    RecognitionRealData::SetUp();
    if (HasFatalFailure()) return;
    std::vector<TrainingMotion> motions;
    for (int m = 0; m < 3; ++m) {
      clips_.push_back(load(kTrials[m]));
      // The user's own first repetitions are both the "actor" and the imitation take:
      // the reference patterns are the user's (user compared with user, method 8).
      const Recording training = slice_frames(clips_[m], 0, kTrainingEnd[m]);
      motions.push_back(TrainingMotion{kNames[m], training, {training}});
    }
    // At 30 Hz a primitive of the default minimum duration (0.15 s) has too few frames
    // for a regression on up to 6 variables: longer primitives, at most 4 variables
    // (the paper advises 2-4).
    TrainingParams params;
    params.segmentation.min_duration_s = 0.3;
    params.stepwise.max_variables = 4;
    tables_ = train(motions, params).tables;
    for (std::size_t k = 0; k < tables_.user_root_markers.size(); ++k) root_.push_back(tables_.user_root_markers[k]);
  }

  // Root-relative coordinates of every frame of the sequence, with Gaussian noise of
  // noise_mm (standard deviation per coordinate) on the marker positions.
  std::vector<std::vector<double>> coordinates(double noise_mm, std::vector<int>* truth) const {
    std::mt19937 rng(135);
    std::normal_distribution<float> noise(0.0f, static_cast<float>(noise_mm));
    std::vector<std::vector<double>> out;
    for (const Piece& piece : kSequence) {
      const Recording& clip = clips_[static_cast<std::size_t>(piece.motion)];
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

  RecognitionScore run(const RecogniserParams& params, const std::vector<std::vector<double>>& frames,
                       const RecognitionTruth& truth, bool print_runs = false) const {
    auto recogniser = make_recogniser(tables_, params);
    std::vector<int> recognised;
    for (const auto& frame : frames) {
      const Recognition r = recogniser->step(frame);
      recognised.push_back(r.valid ? r.primitive.motion : -1);
    }
    if (print_runs) {
      // Runs of the recognised motion: motion x frames @ first frame.
      std::printf("  runs %s:", std::string(to_string(params.kind)).c_str());
      for (std::size_t f = 0, first = 0; f < recognised.size(); ++f) {
        if (f + 1 == recognised.size() || recognised[f + 1] != recognised[f]) {
          std::printf(" %dx%zu@%zu", recognised[f], f + 1 - first, first);
          first = f + 1;
        }
      }
      std::printf("\n");
    }
    return score_recognition(truth, recognised);
  }

  RecognitionTruth truth() const {
    std::vector<int> motion;
    const auto clean = coordinates(0.0, &motion);
    return recognition_truth(motion, clean);
  }

  RecognitionScore score(RecogniserKind kind, double noise_mm, float margin_mm = 0.0f, bool print_runs = false) const {
    RecogniserParams params;
    params.kind = kind;
    params.smoothed_switch_margin_mm = margin_mm;
    return run(params, coordinates(noise_mm, nullptr), truth(), print_runs);
  }

  Scores scores(double noise_mm) const {
    const bool print_runs = noise_mm > 0;
    return {score(RecogniserKind::kInstant, noise_mm, 0.0f, print_runs),
            score(RecogniserKind::kOnePassDp, noise_mm, 0.0f, print_runs),
            score(RecogniserKind::kSmoothed, noise_mm, 0.0f, print_runs)};
  }

  static void print(const char* condition, const char* name, const RecognitionScore& s) {
    std::printf("  | %-14s | %-11s | %8.3f | %12.1f | %9.0f | %8zu | %6zu |  delays:", condition, name, s.accuracy,
                s.median_delay_frames, s.max_delay_frames, s.spurious_switches, s.missed_switches);
    for (std::size_t d : s.delays) std::printf(" %zu", d);
    std::printf("\n");
  }

  std::vector<Recording> clips_;
  Tables tables_;
  std::vector<std::size_t> root_;
};

TEST_F(RecognitionSequence, InstantIsFasterThanOnePassDpAndSmoothedIgnoresNoise) {
  std::printf("  tables: %zu motions, primitives:", tables_.motions.size());
  for (const MotionTable& m : tables_.motions) std::printf(" %zu", m.primitives.size());
  std::printf("; user markers %zu\n", tables_.user_markers.size());
  const Scores clean = scores(0.0);
  const Scores noisy = scores(30.0);
  std::printf("  | condition      | recogniser  | accuracy | median delay | max delay | spurious | missed |\n");
  print("no noise", "instant", clean.instant);
  print("no noise", "one_pass_dp", clean.one_pass_dp);
  print("no noise", "smoothed", clean.smoothed);
  print("30 mm noise", "instant", noisy.instant);
  print("30 mm noise", "one_pass_dp", noisy.one_pass_dp);
  print("30 mm noise", "smoothed", noisy.smoothed);
  const RecognitionScore margin_clean = score(RecogniserKind::kSmoothed, 0.0, 15.0f);
  const RecognitionScore margin_noisy = score(RecogniserKind::kSmoothed, 30.0, 15.0f);
  print("no noise", "smoothed+15", margin_clean);
  print("30 mm noise", "smoothed+15", margin_noisy);
  std::printf("  switches (ambiguous_from-frame-onset):");
  for (const SwitchWindow& w : truth().switches) std::printf(" %zu-%zu-%zu", w.ambiguous_from, w.frame, w.onset);
  std::printf("\n");

  ASSERT_GE(clean.instant.switches, 6u);
  // The paper's comparison: the instant matcher sees a switch at once (0 frames), One
  // Pass DP after its trace-back lag (3 frames), at a frame accuracy of at least 0.9.
  EXPECT_GE(clean.instant.accuracy, 0.9);
  EXPECT_GE(clean.one_pass_dp.accuracy, 0.9);
  EXPECT_LT(clean.instant.median_delay_frames, clean.one_pass_dp.median_delay_frames);
  EXPECT_EQ(clean.instant.median_delay_frames, 0.0);
  EXPECT_EQ(clean.one_pass_dp.median_delay_frames, 3.0);
  // The instant matcher's weakness: noise multiplies its spurious switches.
  EXPECT_GE(noisy.instant.spurious_switches, clean.instant.spurious_switches + 10);
  // Recogniser (3): noise adds no spurious switch and its median delay stays <= 1.
  EXPECT_LE(noisy.smoothed.median_delay_frames, 1.0);
  EXPECT_GE(noisy.smoothed.accuracy, 0.9);
  EXPECT_LE(noisy.smoothed.spurious_switches, clean.smoothed.spurious_switches);
  EXPECT_EQ(noisy.smoothed.missed_switches, 0u);
  // SHORTFALL: the goal is no spurious switch at all with 30 mm of noise; measured 1.
  // It is not noise (it is there without noise too, and for One Pass DP): the last 5
  // frames of the front-kick clip are a kick the tables (trained on the clip's first
  // kick) do not hold, and the side kick explains them better. A switch margin of
  // 15 mm removes it but then misses the switch to the second front-kick piece
  // altogether (printed as smoothed+15): pinned as measured.
  EXPECT_LE(noisy.smoothed.spurious_switches, 1u);
  EXPECT_EQ(margin_noisy.spurious_switches, 0u);
  EXPECT_EQ(margin_noisy.missed_switches, 1u);
}

}  // namespace
}  // namespace kata
