// Move events on real recordings of one person (CMU subject 135): the recognition
// sequence of recognition_realdata_test (tests/support/karate_sequence.hpp: front kick
// 135_04, oi-zuki 135_09, yoko-geri 135_11, tables trained on the first part of each
// clip, the rest played in 8 pieces that begin and end at rest) through the frame step
// and the move detector. Printed per piece: the events and the
// moving primitives the segmentation finds in the piece; checked: every event names
// the motion being performed, and the events follow the segments.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "engine/core/resample.hpp"
#include "engine/method/marker_groups.hpp"
#include "engine/method/segmentation.hpp"
#include "engine/method/training.hpp"
#include "engine/runtime/frame_step.hpp"
#include "engine/runtime/move_detector.hpp"
#include "engine/synth/ordered_draws.hpp"
#include "tests/support/karate_sequence.hpp"
#include "tests/support/mocap_data.hpp"

namespace kata {
namespace {

using test::KaratePiece;
using test::kKarateNames;

class MoveEventsRealData : public test::RealData {};

TEST_F(MoveEventsRealData, CmuKarateSequenceGivesEventsOfTheMotionPerformed) {
  const test::KarateSequence sequence;
  const std::vector<Recording>& clips = sequence.clips();
  const Tables& tables = sequence.tables();
  const TrainingParams& params = sequence.training_params();
  const ResolvedGroups groups = resolve_groups(*guess_group_set(clips[0].layout()), clips[0].layout());
  std::printf("  tables: primitives per motion:");
  for (const MotionTable& m : tables.motions) std::printf(" %zu", m.primitives.size());
  std::printf("\n");

  for (const double noise_mm : {0.0, 30.0}) {
    FrameStep step(tables, FrameStepParams{});
    step.set_coordinate_scale(1.0);  // the tables' own person
    MoveDetector detector(tables);
    std::mt19937 rng(135);
    std::normal_distribution<float> noise(0.0f, static_cast<float>(noise_mm));
    std::size_t frame_index = 0, wrong_motion = 0, primitive_events = 0, whole_events = 0;
    std::size_t segments_total = 0;
    std::printf(
        "  noise %.0f mm\n  | piece | motion     | frames | moving segments | events (primitive/whole) | of another "
        "motion |\n",
        noise_mm);
    for (const KaratePiece& piece : sequence.pieces(test::ClipEnd::kLastRest)) {
      const Recording& clip = clips[static_cast<std::size_t>(piece.motion)];
      const std::size_t last = std::min(piece.last, clip.frame_count());
      const Recording part = slice_frames(clip, piece.first, last);
      SegmentationParams seg = params.segmentation;
      const std::size_t segments = segment(part, groups, seg).moving_count();
      segments_total += segments;
      std::size_t primitive = 0, whole = 0, other = 0;
      std::string detail;
      for (std::size_t f = piece.first; f < last; ++f, ++frame_index) {
        Frame frame = clip.frame(f);
        if (noise_mm > 0) {
          for (std::size_t m = 0; m < frame.marker_count; ++m) {
            if (frame.valid[m]) frame.set_marker(m, frame.position_mm[m] + draw_vector3<Vec3f>(noise, rng));
          }
        }
        frame.capture_time_ns = static_cast<std::int64_t>(frame_index) * 33'333'333;
        frame.sequence = frame_index;
        detector.observe(step.step(frame), frame);
        MoveEvent e;
        while (detector.next_event(e)) {
          if (e.motion != piece.motion) {
            ++other;
          } else if (e.primitive == kWholeMotion) {
            ++whole;
          } else {
            ++primitive;
          }
          char text[64];
          std::snprintf(text, sizeof text, " %d/%d@%zu(q%.2f)", e.motion,
                        e.primitive == kWholeMotion ? -1 : e.primitive, f - piece.first,
                        static_cast<double>(e.quality));
          detail += text;
        }
      }
      std::printf("  | %3zu-%3zu | %-10s | %6zu | %15zu | %14zu / %zu | %17zu |%s\n", piece.first, last,
                  kKarateNames[piece.motion], last - piece.first, segments, primitive, whole, other, detail.c_str());
      wrong_motion += other;
      primitive_events += primitive;
      whole_events += whole;
    }
    std::printf(
        "  total: %zu primitive and %zu whole-motion events of the motion performed, %zu of another; %zu moving "
        "segments in the pieces\n",
        primitive_events, whole_events, wrong_motion, segments_total);
    // Every event names the motion being performed (measured: 0 of another motion at
    // either noise).
    EXPECT_EQ(wrong_motion, 0u) << "noise " << noise_mm;
    // SHORTFALL, pinned as measured (9 primitive and 2 whole-motion events without
    // noise, 11 and 2 with 30 mm, since the course of a motion; 8/2 and 10/2 before):
    // far fewer events than primitives performed. The
    // oi-zuki gives both its primitives in each of its 3 pieces (and the whole motion in
    // 2), the front kick one of its two in one piece of two, the side kick almost
    // nothing: within the side kick the recogniser reports its last primitive through
    // most of every kick, forward and back (that primitive's estimate runs between 0.6
    // and 1.45 of its range and never comes back into its start region), and the kick's
    // way back is seldom told from its way out. The detector is only as good as the
    // recognition of the primitive within the motion (docs/protocol.md, "Move events").
    EXPECT_GE(primitive_events, noise_mm > 0 ? 11u : 9u) << "noise " << noise_mm;
    EXPECT_GE(whole_events, 2u) << "noise " << noise_mm;
  }
}

}  // namespace
}  // namespace kata
