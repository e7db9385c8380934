#include "engine/synth/minimum_jerk_actor.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>

namespace kata {

namespace {

// The figure's joint angles (degrees).
enum Dof : int {
  kTorsoTwist,         // about the vertical axis; positive turns the right shoulder forward
  kRightShoulderFlex,  // arm raised forward from hanging down
  kRightElbowFlex,
  kLeftShoulderFlex,
  kLeftElbowFlex,
  kKneeFlex,  // both knees: the actor sinks a little into the punch
  kDofCount
};

// Guard stance: both fists up in front of the chin.
constexpr std::array<double, kDofCount> kGuard = {0.0, 20.0, 135.0, 20.0, 135.0, 10.0};

// One punch at time t0: the hip turns first, the arm follows 50 ms later, the fist
// stays out for 0.3 s, then everything returns to guard.
constexpr double kRestBefore = 0.6, kPunchTime = 0.3, kHold = 0.3, kReturnTime = 0.4, kRestAfter = 0.6;
constexpr double kCycle = kPunchTime + kHold + kReturnTime + kRestAfter;

using Vec3d = Eigen::Vector3d;

Vec3d lerp(const Vec3d& a, const Vec3d& b, double w) { return a + w * (b - a); }

double radians(double degrees) { return degrees * std::numbers::pi / 180.0; }

// The direction of a limb segment hanging down, raised forward by `flex` degrees in
// the sagittal plane and spread sideways by `spread` (signed: + is to the right).
Vec3d limb_direction(double flex_deg, double spread_deg) {
  const double f = radians(flex_deg), s = radians(spread_deg);
  return Vec3d(std::sin(s), std::sin(f) * std::cos(s), -std::cos(f) * std::cos(s)).normalized();
}

struct Figure {
  std::vector<std::string> labels;
  std::vector<Vec3d> markers;
  void add(const char* label, const Vec3d& p) {
    labels.emplace_back(label);
    markers.push_back(p);
  }
};

// Places the 41 markers for one set of joint angles. Segment lengths are an adult's
// (about 1.75 m tall).
Figure pose_markers(const std::array<double, kDofCount>& q) {
  Figure fig;
  // Ankles 90 mm above the floor, hips 50 mm below the pelvis centre, thigh = shank =
  // 430 mm: bending the knees by q lowers the pelvis to keep the feet planted.
  const Vec3d pelvis(0, 0, 90 + 50 + 860 * std::cos(radians(q[kKneeFlex]) / 2));
  const Eigen::Matrix3d torso = Eigen::AngleAxisd(radians(-q[kTorsoTwist]), Vec3d::UnitZ()).toRotationMatrix();
  const auto on_torso = [&](double x, double y, double z) { return Vec3d(pelvis + torso * Vec3d(x, y, z)); };

  // Head and trunk move with the torso.
  const Vec3d head = on_torso(0, 20, 600);
  fig.add("LFHD", head + torso * Vec3d(-60, 80, 50));
  fig.add("RFHD", head + torso * Vec3d(60, 80, 50));
  fig.add("LBHD", head + torso * Vec3d(-60, -80, 40));
  fig.add("RBHD", head + torso * Vec3d(60, -80, 40));
  fig.add("C7", on_torso(0, -60, 470));
  fig.add("T10", on_torso(0, -90, 250));
  fig.add("CLAV", on_torso(0, 70, 420));
  fig.add("STRN", on_torso(0, 100, 250));
  fig.add("RBAC", on_torso(80, -90, 350));

  // Arms: upper arm 300 mm, forearm 270 mm, hand 80 mm; the elbow bends in the plane
  // of the shoulder flexion.
  const auto arm = [&](bool left, double shoulder_flex, double elbow_flex, const char* sho, const char* upa,
                       const char* elb, const char* frm, const char* wra, const char* wrb, const char* fin) {
    const double side = left ? -1.0 : 1.0;
    const Vec3d shoulder = on_torso(side * 180, 0, 430);
    const Vec3d upper = torso * limb_direction(shoulder_flex, side * 12);
    const Vec3d fore = torso * limb_direction(shoulder_flex + elbow_flex, side * 4);
    const Vec3d elbow = shoulder + 300 * upper;
    const Vec3d wrist = elbow + 270 * fore;
    const Vec3d out = torso * Vec3d(side, 0, 0);
    fig.add(sho, shoulder + torso * Vec3d(0, 0, 40));
    fig.add(upa, lerp(shoulder, elbow, 0.5) + 45 * out);
    fig.add(elb, elbow + 35 * out);
    fig.add(frm, lerp(elbow, wrist, 0.5) + 40 * out);
    fig.add(wra, wrist + 30 * out);
    fig.add(wrb, wrist - 30 * out);
    fig.add(fin, wrist + 80 * fore);
  };
  arm(true, q[kLeftShoulderFlex], q[kLeftElbowFlex], "LSHO", "LUPA", "LELB", "LFRM", "LWRA", "LWRB", "LFIN");
  arm(false, q[kRightShoulderFlex], q[kRightElbowFlex], "RSHO", "RUPA", "RELB", "RFRM", "RWRA", "RWRB", "RFIN");

  // Pelvis markers: the pelvis does not twist.
  fig.add("LFWT", pelvis + Vec3d(-120, 90, 30));
  fig.add("RFWT", pelvis + Vec3d(120, 90, 30));
  fig.add("LBWT", pelvis + Vec3d(-90, -100, 50));
  fig.add("RBWT", pelvis + Vec3d(90, -100, 50));

  // Legs: thigh 430 mm, shank 430 mm; the knees bend forward, the feet stay planted.
  const auto leg = [&](bool left, const char* thi, const char* kne, const char* shn, const char* ank, const char* hee,
                       const char* toe, const char* mt5) {
    const double side = left ? -1.0 : 1.0;
    const Vec3d ankle(side * 90, 0, 90);
    const Vec3d hip = pelvis + Vec3d(side * 90, 0, -50);
    // Knee where the two 430 mm segments meet, pushed forward (+Y).
    const Vec3d mid = lerp(hip, ankle, 0.5);
    const double half = (hip - ankle).norm() / 2;
    const double forward = std::sqrt(std::max(0.0, 430.0 * 430.0 - half * half));
    const Vec3d knee = mid + Vec3d(0, forward, 0);
    const Vec3d out(side, 0, 0);
    fig.add(thi, lerp(hip, knee, 0.5) + 60 * out);
    fig.add(kne, knee + 50 * out);
    fig.add(shn, lerp(knee, ankle, 0.5) + 45 * out);
    fig.add(ank, ankle + 40 * out);
    fig.add(hee, Vec3d(side * 90, -60, 40));
    fig.add(toe, Vec3d(side * 90, 160, 30));
    fig.add(mt5, Vec3d(side * 140, 110, 20));
  };
  leg(true, "LTHI", "LKNE", "LSHN", "LANK", "LHEE", "LTOE", "LMT5");
  leg(false, "RTHI", "RKNE", "RSHN", "RANK", "RHEE", "RTOE", "RMT5");
  return fig;
}

}  // namespace

double minimum_jerk(double tau) {
  if (tau <= 0) return 0;
  if (tau >= 1) return 1;
  return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
}

std::vector<MinimumJerkStroke> punch_strokes(const SynthActorOptions& options) {
  std::vector<MinimumJerkStroke> strokes;
  for (int r = 0; r < options.repetitions; ++r) {
    const double t0 = kRestBefore + r * kCycle;
    const double back = t0 + kPunchTime + kHold;
    strokes.push_back({kTorsoTwist, t0, kPunchTime, 25});
    strokes.push_back({kRightShoulderFlex, t0 + 0.05, kPunchTime - 0.05, 70});
    strokes.push_back({kRightElbowFlex, t0 + 0.05, kPunchTime - 0.05, -132});
    strokes.push_back({kLeftElbowFlex, t0, kPunchTime, 15});  // the guard hand tightens
    strokes.push_back({kKneeFlex, t0, kPunchTime, 8});
    strokes.push_back({kTorsoTwist, back, kReturnTime, -25});
    strokes.push_back({kRightShoulderFlex, back, kReturnTime, -70});
    strokes.push_back({kRightElbowFlex, back, kReturnTime, 132});
    strokes.push_back({kLeftElbowFlex, back, kReturnTime, -15});
    strokes.push_back({kKneeFlex, back, kReturnTime, -8});
  }
  return strokes;
}

double punch_duration_s(const SynthActorOptions& options) { return kRestBefore + options.repetitions * kCycle; }

Recording synthesize_punch_actor(const SynthActorOptions& options) {
  if (!(options.rate_hz > 0) || !std::isfinite(options.rate_hz) || options.rate_hz > 10000) {
    throw std::invalid_argument("synth: the rate must be between 0 and 10000 Hz");
  }
  if (options.repetitions < 1 || options.repetitions > 1000) {
    throw std::invalid_argument("synth: repetitions must be between 1 and 1000");
  }
  const std::vector<MinimumJerkStroke> strokes = punch_strokes(options);
  const auto frames = static_cast<std::size_t>(std::floor(punch_duration_s(options) * options.rate_hz)) + 1;
  MarkerLayout layout;
  layout.labels = pose_markers(kGuard).labels;
  Recording recording(layout, options.rate_hz);
  recording.source.format = "synth";
  recording.source.path = "(generated: minimum-jerk punch)";
  recording.source.units = "mm";
  recording.source.up_axis = UpAxis::Z;
  recording.source.notes =
      "synthetic actor, right straight punch x" + std::to_string(options.repetitions) + ", 41 CMU-protocol markers";
  recording.reserve_frames(frames);
  std::vector<Vec3f> positions(layout.count());
  const std::vector<bool> valid(layout.count(), true);
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = static_cast<double>(f) / options.rate_hz;
    std::array<double, kDofCount> q = kGuard;
    for (const MinimumJerkStroke& s : strokes)
      q[static_cast<std::size_t>(s.dof)] += s.delta_deg * minimum_jerk((t - s.start_s) / s.duration_s);
    const Figure fig = pose_markers(q);
    for (std::size_t m = 0; m < fig.markers.size(); ++m) positions[m] = fig.markers[m].cast<float>();
    recording.append_frame(positions, valid);
  }
  return recording;
}

}  // namespace kata
