#include "engine/method/found_groups.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/method/body_size_reference.hpp"

namespace kata {

namespace {

// Body proportions, as fractions of standing height (Winter; see the header).
constexpr double kHipHeight = 0.530;
constexpr double kKneeHeight = 0.285;
constexpr double kChinHeight = 0.870;
constexpr double kEyeHeight = 0.936;
constexpr double kAnkleHeight = 0.039;
constexpr double kHandLength = 0.108;
constexpr double kForearmLength = 0.146;
constexpr double kUpperArmLength = 0.186;
// Where a part ends along a chain, a marker on the joint itself belongs to the part
// above it (the knee's marker to the thigh, the elbow's to the upper arm): the limits
// sit below each joint by this share of the joint's own height or distance.
constexpr double kJointMargin = 0.15;
// Two ends of one chain are this far apart along the tree at most (a foot's heel and
// toe); the two feet, or the two hands, are further apart (through the pelvis or the
// shoulders).
constexpr double kOtherLimbPath = 0.5;
// The trunk off the limbs: the head above the middle of chin and eye, the pelvis below
// a quarter of the way from the hips to the chin (the iliac crests), the torso between.
constexpr double kHeadBottom = (kChinHeight + kEyeHeight) / 2;
constexpr double kPelvisTop = kHipHeight + (kChinHeight - kHipHeight) / 4;
// The pose at rest: the first moments of the first take (the method's motions start at
// rest, in their starting pose; short, as a take may start its move within a second).
constexpr double kRestSeconds = 0.2;

constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
constexpr double kUnseenPairSd = 1e9;  // mm: larger than any body's

struct Marker {
  std::size_t index;     // in the layout
  Eigen::Vector3d rest;  // median over the first take's first kRestSeconds, mm
};

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The markers as a tree: every marker joined to its steadiest neighbour, rooted at the
// marker nearest the body's centre.
class BodyTree {
 public:
  // Rooted at the marker nearest the markers' centroid among those not in `not_root`
  // (the ends of the limbs and head), or at `fallback` when every marker is an end.
  BodyTree(std::vector<Marker> markers, Eigen::MatrixXd sd, Eigen::MatrixXd variation,
           const std::vector<std::size_t>& not_root = {}, std::size_t fallback = 0)
      : markers_(std::move(markers)), sd_(std::move(sd)), variation_(std::move(variation)) {
    const std::size_t n = markers_.size();
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Marker& m : markers_) centroid += m.rest;
    centroid /= static_cast<double>(n);
    root_ = kNone;
    for (std::size_t i = 0; i < n; ++i) {
      if (std::find(not_root.begin(), not_root.end(), i) != not_root.end()) continue;
      if (root_ == kNone || (markers_[i].rest - centroid).norm() < (markers_[root_].rest - centroid).norm()) root_ = i;
    }
    if (root_ == kNone) root_ = fallback;
    // Prim's spanning tree from the root; equal steadiness goes to the nearer marker.
    parent_.assign(n, kNone);
    std::vector<char> in(n, 0);
    std::vector<double> best(n, std::numeric_limits<double>::infinity());
    std::vector<std::size_t> from(n, kNone);
    best[root_] = 0;
    for (std::size_t step = 0; step < n; ++step) {
      std::size_t next = kNone;
      for (std::size_t i = 0; i < n; ++i) {
        if (!in[i] && (next == kNone || best[i] < best[next])) next = i;
      }
      in[next] = 1;
      parent_[next] = from[next];
      for (std::size_t i = 0; i < n; ++i) {
        if (in[i]) continue;
        // A pair never seen together still joins, as the least steady of all.
        const double sd = std::min(sd_(static_cast<Eigen::Index>(next), static_cast<Eigen::Index>(i)), kUnseenPairSd);
        const double w = sd + 1e-6 * (markers_[next].rest - markers_[i].rest).norm();
        if (w < best[i]) {
          best[i] = w;
          from[i] = next;
        }
      }
    }
    depth_.assign(n, 0.0);
    order_.clear();
    // Parents before children: repeat until every depth is set (n is small).
    std::vector<char> done(n, 0);
    done[root_] = 1;
    order_.push_back(root_);
    while (order_.size() < n) {
      for (std::size_t i = 0; i < n; ++i) {
        if (done[i] || !done[parent_[i]]) continue;
        depth_[i] = depth_[parent_[i]] + (markers_[i].rest - markers_[parent_[i]].rest).norm();
        done[i] = 1;
        order_.push_back(i);
      }
    }
  }

  std::size_t size() const { return markers_.size(); }
  std::size_t root() const { return root_; }
  std::size_t parent(std::size_t i) const { return parent_[i]; }
  const Marker& marker(std::size_t i) const { return markers_[i]; }
  double sd(std::size_t a, std::size_t b) const {
    return sd_(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
  }
  // sd over mean distance: how steady the pair is for its length.
  double variation(std::size_t a, std::size_t b) const {
    return variation_(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
  }
  bool is_ancestor(std::size_t a, std::size_t of) const {
    for (std::size_t i = of; i != kNone; i = parent_[i]) {
      if (i == a) return true;
    }
    return false;
  }
  // Length of the tree path between two markers, through the rest positions, mm.
  double path_length(std::size_t a, std::size_t b) const {
    std::size_t common = a;
    while (!is_ancestor(common, b)) common = parent_[common];
    return depth_[a] + depth_[b] - 2 * depth_[common];
  }
  double depth(std::size_t i) const { return depth_[i]; }

 private:
  std::vector<Marker> markers_;
  Eigen::MatrixXd sd_, variation_;
  std::size_t root_ = kNone;
  std::vector<std::size_t> parent_;
  std::vector<double> depth_;
  std::vector<std::size_t> order_;
};

// The standard deviation of each pair's distance (mm) and its variation (sd over mean),
// the largest over the takes; a pair never seen together in a take counts as unsteady.
struct PairSteadiness {
  Eigen::MatrixXd sd, variation;
};

PairSteadiness pair_steadiness(const std::vector<const Recording*>& takes, const std::vector<Marker>& markers) {
  const auto n = static_cast<Eigen::Index>(markers.size());
  PairSteadiness out{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n)};
  for (Eigen::Index a = 0; a < n; ++a) {
    for (Eigen::Index b = a + 1; b < n; ++b) {
      double worst_sd = 0, worst_variation = 0;
      const std::size_t ma = markers[static_cast<std::size_t>(a)].index,
                        mb = markers[static_cast<std::size_t>(b)].index;
      for (const Recording* take : takes) {
        double sum = 0, sum2 = 0;
        std::size_t count = 0;
        for (std::size_t f = 0; f < take->frame_count(); ++f) {
          if (!take->valid(f, ma) || !take->valid(f, mb)) continue;
          const double d = (take->position(f, ma).cast<double>() - take->position(f, mb).cast<double>()).norm();
          sum += d;
          sum2 += d * d;
          ++count;
        }
        if (count < 2) {
          worst_sd = worst_variation = std::numeric_limits<double>::infinity();
          continue;
        }
        const double mean = sum / static_cast<double>(count);
        const double sd = std::sqrt(std::max(0.0, sum2 / static_cast<double>(count) - mean * mean));
        worst_sd = std::max(worst_sd, sd);
        worst_variation = std::max(worst_variation, mean > 0 ? sd / mean : std::numeric_limits<double>::infinity());
      }
      out.sd(a, b) = out.sd(b, a) = worst_sd;
      out.variation(a, b) = out.variation(b, a) = worst_variation;
    }
  }
  return out;
}

Eigen::Vector3d horizontal(Eigen::Vector3d v) {
  v.z() = 0;
  return v;
}

struct Ends {
  std::size_t head = kNone, foot_a = kNone, foot_b = kNone, hand_a = kNone, hand_b = kNone;
  double floor_mm = 0, height_mm = 0;  // the lowest marker at rest, and the highest above it
};

// The ends of the head's, the feet's and the hands' chains (see the header). Hands: on
// the tree, the two markers furthest along it from the trunk on different arms; a set
// too sparse for the tree to show its arms (a tracker per body end) takes the two
// upper-body markers whose distance to the head varies most, on different arms (not
// keeping their distance to each other).
Ends find_ends(const BodyTree& tree, const std::vector<const Recording*>& takes) {
  const std::size_t n = tree.size();
  double floor = std::numeric_limits<double>::infinity(), top = -floor;
  for (std::size_t i = 0; i < n; ++i) {
    floor = std::min(floor, tree.marker(i).rest.z());
    top = std::max(top, tree.marker(i).rest.z());
  }
  const double height = top - floor;
  if (!(height > 0)) throw std::invalid_argument("finding body parts: the markers stand at one height at rest");
  const auto h = [&](std::size_t i) { return (tree.marker(i).rest.z() - floor) / height; };
  Ends e;
  e.floor_mm = floor;
  e.height_mm = height;
  // The head's end: the marker highest in most frames of the takes (a hand may be
  // raised at rest, holding a ball; the head is on top the rest of the time).
  std::vector<std::size_t> highest(n, 0);
  for (const Recording* take : takes) {
    for (std::size_t f = 0; f < take->frame_count(); ++f) {
      std::size_t best = kNone;
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t m = tree.marker(i).index;
        if (take->valid(f, m) &&
            (best == kNone || take->position(f, m).z() > take->position(f, tree.marker(best).index).z())) {
          best = i;
        }
      }
      if (best != kNone) ++highest[best];
    }
  }
  e.head = static_cast<std::size_t>(std::max_element(highest.begin(), highest.end()) - highest.begin());
  // Another limb's end: a limb's length away along the tree; in a set too sparse for
  // the tree, a marker that does not keep its distance (a heel and a toe of one foot,
  // the wrist and fingers of one hand, do).
  const auto far_on_tree = [&](std::size_t a, std::size_t b) {
    return tree.path_length(a, b) > kOtherLimbPath * height;
  };
  const auto unsteady = [&](std::size_t a, std::size_t b) { return tree.variation(a, b) > kMaxSizePairVariation; };
  for (std::size_t i = 0; i < n; ++i) {
    if (i != e.head && (e.foot_a == kNone || h(i) < h(e.foot_a))) e.foot_a = i;
  }
  for (const auto& other_limb : {std::function<bool(std::size_t, std::size_t)>(far_on_tree),
                                 std::function<bool(std::size_t, std::size_t)>(unsteady)}) {
    for (std::size_t i = 0; i < n; ++i) {
      if (i == e.head || i == e.foot_a || !other_limb(e.foot_a, i)) continue;
      if (e.foot_b == kNone || h(i) < h(e.foot_b)) e.foot_b = i;
    }
    if (e.foot_b != kNone) break;
  }
  if (e.foot_a == kNone || e.foot_b == kNone) {
    throw std::invalid_argument("finding body parts: no two feet (the lowest markers at rest, on different legs)");
  }
  // On the tree rooted at the centre: the trunk is the path to the head's end.
  const std::size_t root = tree.root();
  std::vector<char> trunk(n, 0);
  for (std::size_t i = e.head; i != kNone; i = tree.parent(i)) trunk[i] = 1;
  const auto branch_of = [&](std::size_t i) {
    std::size_t top_off = kNone;
    for (std::size_t k = i; k != kNone && !trunk[k]; k = tree.parent(k)) top_off = k;
    return top_off;
  };
  const auto reach = [&](std::size_t i) {
    std::size_t k = i;
    while (!trunk[k]) k = tree.parent(k);
    return tree.depth(i) - tree.depth(k);
  };
  const std::size_t leg_a = branch_of(e.foot_a), leg_b = branch_of(e.foot_b);
  const auto hand_candidate = [&](std::size_t i) {
    const std::size_t b = branch_of(i);
    return b != kNone && b != leg_a && b != leg_b && i != root;
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (hand_candidate(i) && (e.hand_a == kNone || reach(i) > reach(e.hand_a))) e.hand_a = i;
  }
  if (e.hand_a != kNone) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!hand_candidate(i) || i == e.hand_a || !far_on_tree(e.hand_a, i)) continue;
      if (e.hand_b == kNone || reach(i) > reach(e.hand_b)) e.hand_b = i;
    }
  }
  if (e.hand_b != kNone) return e;
  e.hand_a = e.hand_b = kNone;
  const auto upper = [&](std::size_t i) {
    return i != e.head && i != e.foot_a && i != e.foot_b && h(i) >= (1 - kJointMargin) * kKneeHeight;
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (upper(i) && (e.hand_a == kNone || tree.sd(i, e.head) > tree.sd(e.hand_a, e.head))) e.hand_a = i;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!upper(i) || i == e.hand_a || e.hand_a == kNone || !unsteady(e.hand_a, i)) continue;
    if (e.hand_b == kNone || tree.sd(i, e.head) > tree.sd(e.hand_b, e.head)) e.hand_b = i;
  }
  if (e.hand_b == kNone) {
    throw std::invalid_argument(
        "finding body parts: no two hands (the markers furthest along the arms from the trunk)");
  }
  return e;
}

}  // namespace

FoundGroups find_groups(const std::vector<const Recording*>& takes) {
  if (takes.empty()) throw std::invalid_argument("finding body parts: no take");
  const MarkerLayout& layout = takes.front()->layout();
  for (const Recording* t : takes) {
    if (t->layout().labels != layout.labels) {
      throw std::invalid_argument("finding body parts: take " + t->source.path + " has other markers than " +
                                  takes.front()->source.path);
    }
  }
  FoundGroups out;
  out.set.name = "found";
  // Markers seen in half of every take's frames, with their pose at rest.
  std::vector<Marker> markers;
  const Recording& first = *takes.front();
  const std::size_t calibration =
      std::min(first.frame_count(),
               std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(kRestSeconds * first.rate_hz()))));
  for (std::size_t m = 0; m < layout.count(); ++m) {
    bool seen = true;
    for (const Recording* t : takes) {
      std::size_t valid = 0;
      for (std::size_t f = 0; f < t->frame_count(); ++f) valid += t->valid(f, m) ? 1 : 0;
      seen = seen && 2 * valid >= t->frame_count() && valid > 0;
    }
    std::vector<double> axis[3];
    for (std::size_t f = 0; f < calibration; ++f) {
      if (!first.valid(f, m)) continue;
      for (int a = 0; a < 3; ++a) axis[a].push_back(first.position(f, m)[a]);
    }
    if (!seen || axis[0].empty()) {
      out.unplaced.push_back(layout.labels[m]);
      continue;
    }
    markers.push_back({m, {median(axis[0]), median(axis[1]), median(axis[2])}});
  }
  if (markers.size() < required_groups().size()) {
    throw std::invalid_argument("finding body parts: " + std::to_string(markers.size()) +
                                " markers seen often enough, at least 5 needed (a head, both hands and both feet)");
  }
  const PairSteadiness steadiness = pair_steadiness(takes, markers);
  // A first tree finds the ends (path lengths do not depend on the root); the tree the
  // chains are read from is rooted off them.
  const BodyTree first_tree(markers, steadiness.sd, steadiness.variation);
  const Ends ends_found = find_ends(first_tree, takes);
  const BodyTree tree(markers, steadiness.sd, steadiness.variation,
                      {ends_found.head, ends_found.foot_a, ends_found.foot_b, ends_found.hand_a, ends_found.hand_b},
                      ends_found.head);
  const std::size_t n = tree.size();
  const std::size_t head_end = ends_found.head;
  const double floor = ends_found.floor_mm, height = ends_found.height_mm;
  const auto h = [&](std::size_t i) { return (tree.marker(i).rest.z() - floor) / height; };

  // The trunk: the path from the centre to the head's end. A marker's branch: the first
  // marker off the trunk on its way to the centre (kNone on the trunk).
  std::vector<char> trunk(n, 0);
  for (std::size_t i = head_end; i != kNone; i = tree.parent(i)) trunk[i] = 1;
  const auto attach_of = [&](std::size_t i) {
    std::size_t k = i;
    while (!trunk[k]) k = tree.parent(k);
    return k;
  };
  const std::size_t foot_a = ends_found.foot_a, foot_b = ends_found.foot_b;
  std::size_t hand_a = ends_found.hand_a, hand_b = ends_found.hand_b;
  // Along each end's chain (its tree path to the centre): how far up the chain a
  // marker sits, mm; a marker on no end's chain takes the place of the chain marker it
  // hangs from.
  const std::size_t ends[] = {foot_a, foot_b, hand_a, hand_b};
  std::vector<std::size_t> end_of(n, kNone);
  std::vector<double> up_chain(n, std::numeric_limits<double>::infinity());
  for (std::size_t e : ends) {
    for (std::size_t i = e; i != kNone; i = tree.parent(i)) {
      const double s = tree.depth(e) - tree.depth(i);
      if (s < up_chain[i]) {
        up_chain[i] = s;
        end_of[i] = e;
      }
    }
  }
  std::vector<char> on_chain(n, 0);
  for (std::size_t i = 0; i < n; ++i) on_chain[i] = end_of[i] != kNone ? 1 : 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (on_chain[i]) continue;
    std::size_t k = i;
    while (!on_chain[k] && k != tree.root()) k = tree.parent(k);
    if (on_chain[k]) {
      end_of[i] = end_of[k];
      up_chain[i] = up_chain[k];
    }
  }
  const auto is_foot = [&](std::size_t e) { return e == foot_a || e == foot_b; };
  const auto straight = [&](std::size_t i, std::size_t j) {
    return (tree.marker(i).rest - tree.marker(j).rest).norm();
  };
  // A leg ends at the hips (legs stand straight at rest). An arm ends at the shoulder,
  // the body's most mobile joint: on the hand's chain, once the chain has covered an
  // arm's length from the hand, the marker across which the distance of its two chain
  // neighbours varies most (the joint turns there; skin markers and joint centres
  // alike); the chain above it is the trunk's.
  const double forearm_reach = (1 - kJointMargin) * (kHandLength + kForearmLength) * height;
  const double arm_length = (1 - kJointMargin) * (kHandLength + kForearmLength + kUpperArmLength) * height;
  std::vector<double> shoulder_up(n, 0);  // per hand end: how far up its chain the arm ends
  for (std::size_t e : {hand_a, hand_b}) {
    double most = -1;
    for (std::size_t below = e, i = tree.parent(e); i != kNone && tree.parent(i) != kNone && !trunk[i];
         below = i, i = tree.parent(i)) {
      const double up_to = tree.depth(e) - tree.depth(i);
      if (up_to < arm_length || h(i) >= kHeadBottom) continue;
      const double mobility = tree.sd(below, tree.parent(i));
      if (mobility > most) {
        most = mobility;
        shoulder_up[e] = up_to;
      }
    }
    if (most < 0) shoulder_up[e] = tree.depth(e) - tree.depth(attach_of(e));  // the whole branch
  }
  const auto limb_of = [&](std::size_t i) -> std::size_t {
    const std::size_t e = end_of[i];
    if (e == kNone || trunk[i]) return kNone;
    if (is_foot(e)) return h(i) < (1 - kJointMargin) * kHipHeight ? e : kNone;
    return up_chain[i] <= shoulder_up[e] ? e : kNone;
  };

  // Left and right. The lateral direction from one foot to the other and one hand to
  // the other (the hands swapped when they point the other way); forward is up x right.
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d feet = horizontal(tree.marker(foot_b).rest - tree.marker(foot_a).rest);
  if (feet.dot(horizontal(tree.marker(hand_b).rest - tree.marker(hand_a).rest)) < 0) std::swap(hand_a, hand_b);
  Eigen::Vector3d right = feet + horizontal(tree.marker(hand_b).rest - tree.marker(hand_a).rest);
  if (right.norm() < 1e-9) throw std::invalid_argument("finding body parts: the feet and hands give no left and right");
  right.normalize();
  Eigen::Vector3d forward = up.cross(right);
  // The toes point ahead of the ankle: in each foot, the highest marker near the floor
  // (the ankle's) against the others. Without such markers, the way the hands and feet
  // reach over the takes: further forward than back.
  const double foot_zone = 2 * kAnkleHeight;
  double sense = 0;
  for (std::size_t foot : {foot_a, foot_b}) {
    std::vector<std::size_t> low;
    for (std::size_t i = 0; i < n; ++i) {
      if (limb_of(i) == foot && h(i) < foot_zone) low.push_back(i);
    }
    if (low.size() < 2) continue;
    const std::size_t ankle =
        *std::max_element(low.begin(), low.end(), [&](std::size_t x, std::size_t y) { return h(x) < h(y); });
    Eigen::Vector3d rest_of_foot = Eigen::Vector3d::Zero();
    for (std::size_t i : low) {
      if (i != ankle) rest_of_foot += tree.marker(i).rest;
    }
    sense += (rest_of_foot / static_cast<double>(low.size() - 1) - tree.marker(ankle).rest).dot(forward);
  }
  if (sense == 0) {
    for (std::size_t end : ends) {
      for (const Recording* take : takes) {
        double ahead = -std::numeric_limits<double>::infinity(), behind = ahead;
        const std::size_t e = tree.marker(end).index, c = tree.marker(tree.root()).index;
        for (std::size_t f = 0; f < take->frame_count(); ++f) {
          if (!take->valid(f, e) || !take->valid(f, c)) continue;
          const double d = (take->position(f, e).cast<double>() - take->position(f, c).cast<double>()).dot(forward);
          ahead = std::max(ahead, d);
          behind = std::max(behind, -d);
        }
        if (std::isfinite(ahead)) sense += ahead - behind;
      }
    }
  }
  if (sense < 0) right = -right;
  const auto left_of = [&](std::size_t a, std::size_t b) {
    return tree.marker(a).rest.dot(right) < tree.marker(b).rest.dot(right);
  };
  const std::size_t left_foot = left_of(foot_a, foot_b) ? foot_a : foot_b;
  const std::size_t left_hand = left_of(hand_a, hand_b) ? hand_a : hand_b;

  // Each marker's part.
  std::vector<std::string> part(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t limb = limb_of(i);
    if (limb == kNone) {
      part[i] = h(i) >= kHeadBottom ? "head" : h(i) >= kPelvisTop ? "torso" : "pelvis";
    } else if (is_foot(limb)) {
      const std::string side = limb == left_foot ? "left_" : "right_";
      if (h(i) >= (1 - kJointMargin) * kKneeHeight) {
        part[i] = side + "thigh";
        continue;
      }
      // Below the knee: a marker near the floor is the foot's when it keeps its
      // distance to another of the foot's (relative to that distance) better than to
      // the knee's marker; the ankle's own marker, as steady to both, stays the shank's.
      std::size_t knee = kNone;
      double foot_steadiness = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < n; ++k) {
        if (k == i || limb_of(k) != limb) continue;
        if (knee == kNone || std::abs(h(k) - kKneeHeight) < std::abs(h(knee) - kKneeHeight)) knee = k;
        if (h(k) < foot_zone) foot_steadiness = std::min(foot_steadiness, tree.variation(i, k));
      }
      const bool foot = i == limb || (h(i) < foot_zone && (knee == kNone || foot_steadiness < tree.variation(i, knee)));
      part[i] = side + (foot ? "foot" : "shank");
    } else {
      const std::string side = limb == left_hand ? "left_" : "right_";
      // Inside the arm, by the straight distance from the hand's end at rest (the arm
      // may be bent: a guard).
      if (straight(i, limb) <= (1 - kJointMargin) * kHandLength * height) {
        part[i] = side + "hand";
      } else if (straight(i, limb) <= forearm_reach) {
        part[i] = side + "forearm";
      } else {
        part[i] = side + "upper_arm";
      }
    }
  }
  for (const std::string& name : standard_group_names()) {
    MarkerGroup g{name, {}};
    for (std::size_t i = 0; i < n; ++i) {
      if (part[i] == name) g.members.push_back(layout.labels[tree.marker(i).index]);
    }
    if (!g.members.empty()) out.set.groups.push_back(std::move(g));
  }
  return out;
}

ResolvedGroups groups_of_takes(const std::vector<const Recording*>& takes, const std::optional<GroupSet>& given,
                               const std::string& what) {
  if (takes.empty()) throw std::invalid_argument(what + ": no take to group");
  const MarkerLayout& layout = takes.front()->layout();
  try {
    if (given) return resolve_groups(*given, layout);
    if (const auto builtin = guess_group_set(layout)) return resolve_groups(*builtin, layout);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(what + ": " + e.what());
  }
  try {
    return resolve_groups(find_groups(takes).set, layout);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(what + ": " + why_no_builtin_fits(layout) + ", and " + e.what() +
                                "; name the parts in the plan's groups table");
  }
}

}  // namespace kata
