#pragma once
// Pairing user frames with actor frames (method section 6): the training pairs of the
// regression. Two protocols:
//  - sync: the user imitated the actor animation while it played, so the clocks agree
//    up to a reaction lag, which align_sync estimates;
//  - dtw: independent recordings, aligned by dynamic time warping.
// Both compare frames by features that do not depend on body size or facing direction
// (see AlignmentFeatures). Offline: allocation is fine here, but the DTW is iterative
// over arrays sized once per call.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/method/marker_groups.hpp"
#include "engine/method/segmentation.hpp"

namespace kata {

// The motion check: do two recordings show the same motion? Two dimensionless pieces of
// evidence, neither of which depends on body size, range of motion or tempo
// (docs/method.md, "The motion check", gives the figures):
//  1. Energy agreement: which body parts move, and how much. For every segment of
//     AlignmentFeatures, its share of the recording's motion energy: the mean over frames
//     of (segment length x |du/dt|)^2, the squared speed of the segment's far end about
//     its near end. The agreement is the cosine between the user's and the actor's
//     shares (1: the same parts move in the same proportions; 0: no part in common). A
//     kick puts its energy into one leg, a throw into both arms, whoever performs them
//     and however high or fast. Measured on HDM05 at 30 Hz (bd, bk, dg; every ordered
//     pair of takes by different people, kicks and throws, 270 pairs): 0.80-0.99; a
//     kick against a throw, either way (324 pairs): 0.10-0.58. Leaving one
//     person out, the midpoint between the other two people's lowest same-motion and
//     highest other-motion agreement is 0.62-0.70, and each classifies every pair of
//     the person left out correctly. The limit is the midpoint over all three, 0.69.
//  2. Path disagreement: how much of the two motions the best alignment leaves
//     unexplained: the sum over pairs of feature_distance over the sum of the two
//     frames' own change magnitudes (the same weighted terms against zero), 0 for the
//     same motion, about 0.71 for two unrelated (orthogonal) motions of equal size, 1
//     for opposite ones. Measured: genuine pairs across people 0.25-0.72, a kick
//     against a throw 0.48-0.90: it cannot tell the two apart alone (people imitate
//     loosely), so its limit, 0.85, refuses only a path worse than unrelated motions;
//     it catches what the energy cannot, the same parts moved another way.
inline constexpr double kMinEnergyAgreement = 0.69;
inline constexpr double kMaxPathDisagreement = 0.85;

// Fewer frames than this (in either recording, or in the overlap of sync) cannot be
// aligned meaningfully: a third of a second at the paper's 30 Hz.
inline constexpr std::size_t kMinAlignmentFrames = 10;

// Thrown when two recordings cannot be aligned: too short, the groups the features need
// are missing, or the best alignment is too poor (they show different motions).
// kind() tells a refusal by the motion check from recordings that cannot be compared.
class AlignmentError : public std::runtime_error {
 public:
  enum class Kind { kCannotAlign, kDifferentMotion };
  explicit AlignmentError(const std::string& what, Kind kind = Kind::kCannotAlign)
      : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

struct AlignmentCriteria {
  // Weight (s) of the segment directions' rate of change (1/s) against the directions
  // themselves: 0.02 s makes a segment turning at 5 rad/s (a brisk kick) count like a
  // direction difference of 0.1 (about 6 degrees). It tells the outward stroke from the
  // return through the same poses: on a synthetic user with 30 % tempo change it cuts
  // the worst DTW error from 17 to 4 frames; on HDM05 it hardly changes how well same
  // and different motions separate (0.05 s separates slightly worse).
  double velocity_weight_s = 0.02;
  // The motion check (see kMinEnergyAgreement): the alignment fails (AlignmentError)
  // when the energy agreement is below min_energy_agreement or the path disagreement
  // above max_path_disagreement. 0 and 1 (or more) turn either off, to measure any
  // pair of recordings.
  double min_energy_agreement = kMinEnergyAgreement;
  double max_path_disagreement = kMaxPathDisagreement;
};

// What the DTW path pairs (DtwParams::path): frames that look alike, or the same phase
// of the motion. The motion check scores the path on the direction features either way.
enum class DtwPath {
  // Frames whose poses are alike: every group centre both recordings have, relative to
  // the pelvis (else their mean), turned so that the body faces +Y as it stood in its
  // first frames (kPoseHeadingSeconds), over the body's height in its first frame
  // (highest minus lowest group centre); Euclidean distance. A user who kicks lower
  // than the actor is paired at their top with the actor frame whose leg is as high.
  kPose,
  // Frames at the same phase of the motion: the direction features below
  // (feature_distance), with match_amplitude. A user's top is paired with the actor's
  // top, however high each kicks.
  kPhase,
};
// The first frames whose facing the pose path turns by: a sixth of a second, at rest
// before the motion (the facing during a throw turns with it).
inline constexpr double kPoseHeadingSeconds = 1.0 / 6.0;

struct DtwParams {
  // kPhase by default (the motion check's calibration, and the synthetic users whose
  // truth is the phase); training pairs by pose (training_dtw_defaults).
  DtwPath path = DtwPath::kPhase;
  // Half-width of the Sakoe-Chiba band around the diagonal that joins the first and
  // the last frames, as a fraction of the longer recording (at least one frame, and
  // at least the diagonal's slope so that the band stays connected).
  double band_fraction = 0.25;
  AlignmentCriteria criteria;
  // The path is found after scaling the user's changes and rates so that their
  // weighted RMS over the recording equals the actor's (clamped to a factor 1/3 to 3):
  // a user who imitates with a smaller range of motion (a kick that reaches 60 % of the
  // actor's height) is then matched by the phase of the motion rather than by equal
  // direction changes, which would pair the way out too early and the way back too
  // late. The costs (and the refusal) are those of the unscaled features along that
  // path, so the motion check sees what the user did.
  bool match_amplitude = false;
};

// Body-size-independent features of one recording. For every body segment between two
// group centres (group_segment_tree(): pelvis->torso, torso->head, torso->upper arms,
// upper arm->forearm, forearm->hand, pelvis->thighs, thigh->shank, shank->foot; those
// whose groups exist) the unit direction u(t) from the parent's centre to the child's.
// A unit direction does not change when the segments are longer or shorter, so a tall
// and a short person doing the same motion get the same features.
//
// Frames are compared by the change of each direction since the first frame,
// u(t) - u(0), and by its rate du/dt (1/s, central differences). Subtracting the
// starting pose removes what differs between two people before they move (arms held
// in a guard or hanging, a wider stance): measured on HDM05, such constant differences
// otherwise weigh as much as the motion itself. Both recordings are taken to start
// at rest, in their starting pose, as the method's motions do.
//
// Facing direction: the vectors are rotated about the vertical so that the recording's
// heading points along +Y (its right along +X). The heading is one yaw for the whole
// recording: the circular median, over frames, of the horizontal direction from the
// left to the right thigh and upper-arm centres (a sparse set without them: the feet and
// hands). One yaw rather than one per frame,
// because group centres carry no pelvis orientation of their own and the limb centres
// swing with the motion (in a front kick the knee line turns by up to 60 degrees);
// the median over frames is the pose held most of the time. A user who turns during
// the motion therefore still differs from one who does not, as they should.
struct AlignmentFeatures {
  double rate_hz = 0;
  double heading_rad = 0;  // yaw of the recording's right direction from +X
  std::vector<GroupSegment> segments;
  std::vector<Eigen::Vector3d> change;    // [frame * segments.size() + segment]: u(t) - u(0)
  std::vector<Eigen::Vector3d> velocity;  // same indexing: du/dt, 1/s
  std::vector<double> length_share;       // per segment: its length / all segments' lengths (first frame)
  std::vector<double> motion;             // per segment: mean |u(t) - mean u|^2 over the frames
  std::size_t frames() const { return segments.empty() ? 0 : change.size() / segments.size(); }
};

// The body segments between the groups both series have: group_segment_tree() contracted
// to those groups (present_segment_tree), so a sparse set compares, say, head->hand
// where a full one compares the arm's three segments.
std::vector<GroupSegment> shared_segments(const GroupSeries& a, const GroupSeries& b);

// Throws AlignmentError when a segment's group is missing, when no left/right pair of
// thigh, upper-arm, foot or hand groups gives a heading, or when a segment has zero length.
AlignmentFeatures alignment_features(const GroupSeries& series, const std::vector<GroupSegment>& segments);

// How much each segment counts when a user is compared with an actor: its share of the
// body's length (mean of the two; a short segment such as wrist->hand points less
// reliably) times how much it moves in either recording (kMotionFloor + both motions).
// A segment that neither person moves (the standing leg, an idle arm) then does not
// dilute the distance; one that only one of them moves counts fully. Sums to 1.
// Measured on the HDM05 kicks and throws of the calibration below (velocity term off,
// each at its best threshold, sum of the two error rates): absolute directions with
// equal weights 0.53, start-relative changes with equal weights 0.35, with these
// weights 0.16.
inline constexpr double kMotionFloor = 0.02;  // a direction variance (squared chord)
std::vector<double> segment_weights(const AlignmentFeatures& user, const AlignmentFeatures& actor);

// Distance between frame fa of a and frame fb of b (same segments): the weighted mean
// over segments of |change difference| + velocity_weight_s * |velocity difference|.
// Units: chord length on the unit sphere (dimensionless, 0 to 2 per segment; 0.1 is
// about 5.7 degrees between two directions), the velocity term in the same unit.
double feature_distance(const AlignmentFeatures& a, std::size_t fa, const AlignmentFeatures& b, std::size_t fb,
                        const std::vector<double>& weights, double velocity_weight_s);

// Per segment, its share of the recording's motion energy (see kMinEnergyAgreement);
// sums to 1, all zero for a recording that never moves.
std::vector<double> energy_shares(const AlignmentFeatures& features);

// The evidence of the motion check for one alignment.
struct MotionEvidence {
  double energy_agreement = 0;                    // cosine of the energy shares, 0..1
  double path_disagreement = 0;                   // 0..1, over every pair
  std::vector<double> user_energy, actor_energy;  // energy_shares, per segment of `segments`
  std::vector<GroupSegment> segments;
  // The third of a second of user frames (at least 3 frames) whose pairs disagree most,
  // and the actor frames they are paired with.
  std::size_t worst_user_first = 0, worst_user_last = 0, worst_actor_first = 0, worst_actor_last = 0;
  double worst_path_disagreement = 0;
};

struct FramePairs {
  std::vector<std::size_t> user_frame, actor_frame;  // pairs, user frames ascending
  std::vector<double> pair_cost;                     // feature_distance of each pair
  double mean_cost = 0;                              // mean of pair_cost (units of feature_distance)
  MotionEvidence evidence;                           // what the motion check decided on
  double lag_frames = 0;  // sync only: estimated user delay (frames, sub-frame refined); 0 for dtw
  std::size_t size() const { return user_frame.size(); }
};

// Sync protocol: the user lags the actor by 0..max_lag_frames frames. The lag is the
// one minimising the mean feature distance over the overlap (which must cover at least
// half of the shorter recording); user frame t is paired with actor frame t - lag for
// every t where that actor frame exists (user frames during the lag, before the actor
// started, get no pair). Both series must have the same rate (std::invalid_argument).
// Throws AlignmentError as described above.
FramePairs align_sync(const GroupSeries& user, const GroupSeries& actor, int max_lag_frames,
                      const AlignmentCriteria& criteria = {});

// Dtw protocol: classic DTW (steps (1,0), (0,1), (1,1), each adding the distance of the
// cell entered; first frames paired, last frames paired) inside the Sakoe-Chiba band.
// Every user frame gets exactly one actor frame: the middle of the run of actor frames
// the path pairs it with, so the pairs are monotone. The rates may differ (the
// velocities are per second). Throws AlignmentError as described above.
FramePairs align_dtw(const GroupSeries& user, const GroupSeries& actor, const DtwParams& params = {});

// The band align_dtw searches: row i (user frame, i < n) covers actor frames
// [lo[i], hi[i]] around the diagonal from (0, 0) to (n-1, m-1), whose actor frame at
// row i is c = i (m-1) / (n-1): lo = max(0, floor(c) - w), hi = min(m-1, ceil(c) + w),
// with the half-width w = max(1, ceil((m-1) / (n-1)), ceil(band_fraction max(n, m)))
// frames. Exact (integer arithmetic): the cost arrays are sized from these limits, so
// a rounding that differed between the sizing and the use would write past their end.
// n, m >= 2 and band_fraction > 0 (std::invalid_argument otherwise).
struct DtwBand {
  std::vector<std::size_t> lo, hi;
};
DtwBand dtw_band(std::size_t n, std::size_t m, double band_fraction);

}  // namespace kata
