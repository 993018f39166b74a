#include "mkpose/geodesic/landmarks.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "mkpose/geodesic/dijkstra.h"
#include "mkpose/util/check.h"
#include "mkpose/util/options.h"

namespace mkpose {

namespace {
constexpr const char* kPrimaryNames[kNumPrimary] = {"Head", "LHand", "RHand", "LFoot",
                                                    "RFoot"};
constexpr const char* kSecondaryNames[kNumSecondary] = {
    "Neck", "LWrist", "LElbow", "RWrist", "RElbow", "LAnkle", "LKnee", "RAnkle", "RKnee"};
constexpr int kPrimaryOf[kNumSecondary] = {kLmHead,  kLmLHand, kLmLHand,
                                           kLmRHand, kLmRHand, kLmLFoot,
                                           kLmLFoot, kLmRFoot, kLmRFoot};

Eigen::Vector3f Horizontal(const Eigen::Vector3f& v) { return {v.x(), v.y(), 0.f}; }
}  // namespace

const char* PrimaryName(int l) {
  return l >= 0 && l < kNumPrimary ? kPrimaryNames[l] : "?";
}
const char* SecondaryName(int l) {
  return l >= 0 && l < kNumSecondary ? kSecondaryNames[l] : "?";
}
int PrimaryOfSecondary(int s) { return kPrimaryOf[s]; }
int PrimarySegment(int p) {
  constexpr int kSegment[kNumPrimary] = {kHead, kLHand, kRHand, kLFoot, kRFoot};
  return kSegment[p];
}
int SecondaryJoint(int s) {
  constexpr int kJoint[kNumSecondary] = {kJNeck,   kJLWrist, kJLElbow, kJRWrist, kJRElbow,
                                         kJLAnkle, kJLKnee,  kJRAnkle, kJRKnee};
  return kJoint[s];
}

bool TPoseOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION_GT(min_height_m, 0.0);
  MKPOSE_CHECK_OPTION_GT(min_hand_height_ratio, 0.0);
  MKPOSE_CHECK_OPTION_GT(max_hand_height_ratio, min_hand_height_ratio);
  MKPOSE_CHECK_OPTION_GT(max_hand_height_difference_ratio, 0.0);
  MKPOSE_CHECK_OPTION_GT(min_arm_span_ratio, 0.0);
  MKPOSE_CHECK_OPTION_GT(max_foot_height_ratio, 0.0);
  MKPOSE_CHECK_OPTION_GE(min_forward_offset_m, 0.0);
  return true;
}

void TPoseOptions::Register(OptionRegistry* r, const std::string& p) {
  r->Add(p + "min_height_m", &min_height_m, "shortest body accepted for a T-pose, m");
  r->Add(p + "min_hand_height_ratio", &min_hand_height_ratio,
         "T-pose: hands at least this fraction of the height above the floor");
  r->Add(p + "max_hand_height_ratio", &max_hand_height_ratio,
         "T-pose: hands at most this fraction of the height above the floor");
  r->Add(p + "max_hand_height_difference_ratio", &max_hand_height_difference_ratio,
         "T-pose: hands' height difference at most this fraction of the height");
  r->Add(p + "min_arm_span_ratio", &min_arm_span_ratio,
         "T-pose: horizontal hand distance at least this fraction of the height");
  r->Add(p + "max_foot_height_ratio", &max_foot_height_ratio,
         "T-pose: feet at most this fraction of the height above the floor");
  r->Add(p + "min_forward_offset_m", &min_forward_offset_m,
         "T-pose: forward offset of hands + feet needed for left/right, m");
}

bool LandmarkOptions::Check(std::string* why) const {
  if (!tpose.Check(why)) return false;
  MKPOSE_CHECK_OPTION_GT(max_jump_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(jump_growth_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(max_search_m, max_jump_m);
  MKPOSE_CHECK_OPTION_GT(ring_width_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(min_ring_points, 1);
  return true;
}

void LandmarkOptions::Register(OptionRegistry* r, const std::string& p) {
  tpose.Register(r, p + "tpose.");
  r->Add(p + "max_jump_m", &max_jump_m,
         "tracking: farthest an extremum may be from a label's prediction, m");
  r->Add(p + "jump_growth_m", &jump_growth_m,
         "tracking: a lost label searches this much farther per frame set, m");
  r->Add(p + "max_search_m", &max_search_m,
         "tracking: farthest a lost label searches, m");
  r->Add(p + "ring_width_m", &ring_width_m,
         "secondary landmarks: width of the geodesic ring, m (sec. 2)");
  r->Add(p + "min_ring_points", &min_ring_points,
         "secondary landmarks: fewest ring points for a landmark");
  r->Add(p + "chain_arm_rings", &chain_arm_rings,
         "secondary landmarks: elbow rings measured from the wrist rings");
  r->Add(p + "restrict_ring_to_limb", &restrict_ring_to_limb,
         "secondary landmarks: keep the ring piece on the path to the body centre");
}

bool LabelTPose(const std::vector<Eigen::Vector3f>& points,
                const std::vector<int>& extrema, const TPoseOptions& o,
                TPoseLabelling* out, std::string* why_not) {
  auto fail = [&](const std::string& s) {
    if (why_not) *why_not = s;
    return false;
  };
  if (extrema.size() != kNumPrimary) return fail("fewer than five extrema");
  // Head: the highest extremum; feet: the two lowest; hands: the other two.
  std::array<int, kNumPrimary> order;
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return points[extrema[a]].z() > points[extrema[b]].z();
  });
  const Eigen::Vector3f head = points[extrema[order[0]]];
  Eigen::Vector3f hand[2] = {points[extrema[order[1]]], points[extrema[order[2]]]};
  Eigen::Vector3f foot[2] = {points[extrema[order[3]]], points[extrema[order[4]]]};
  float floor_z = std::numeric_limits<float>::infinity();
  for (const auto& p : points) floor_z = std::min(floor_z, p.z());
  const double h = head.z() - floor_z;
  if (h < o.min_height_m) return fail("blob lower than tpose.min_height_m");
  for (const auto& p : hand) {
    const double r = (p.z() - floor_z) / h;
    if (r < o.min_hand_height_ratio || r > o.max_hand_height_ratio)
      return fail("hands not at shoulder height");
  }
  if (std::abs(hand[0].z() - hand[1].z()) > o.max_hand_height_difference_ratio * h)
    return fail("hands at different heights");
  for (const auto& p : foot)
    if (p.z() - floor_z > o.max_foot_height_ratio * h)
      return fail("feet not on the floor");
  const Eigen::Vector3f span = Horizontal(hand[1] - hand[0]);
  if (span.norm() < o.min_arm_span_ratio * h) return fail("arms not out to the side");

  // Trunk axis: horizontal centroid of the points between hip and chest height,
  // where arms held out are absent.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& p : points) {
    const double r = (p.z() - floor_z) / h;
    if (r >= 0.45 && r <= 0.7) {
      c += p.cast<double>();
      ++n;
    }
  }
  if (n == 0) return fail("no trunk points");
  Eigen::Vector3f trunk = Horizontal((c / n).cast<float>());
  const Eigen::Vector3f lateral = span.normalized();
  Eigen::Vector3f fwd = Horizontal(0.5f * (hand[0] + hand[1]) - trunk) +
                        Horizontal(0.5f * (foot[0] + foot[1]) - trunk);
  fwd -= fwd.dot(lateral) * lateral;
  if (fwd.norm() < o.min_forward_offset_m)
    return fail("hands and feet not offset to the front: left and right ambiguous");
  fwd.normalize();
  // The subject's left is up x forward (z up, right-handed world).
  const Eigen::Vector3f left = Eigen::Vector3f::UnitZ().cross(fwd);
  const int lh = hand[0].dot(left) > hand[1].dot(left) ? 1 : 2;
  const int lf = foot[0].dot(left) > foot[1].dot(left) ? 3 : 4;
  out->vertex[kLmHead] = extrema[order[0]];
  out->vertex[kLmLHand] = extrema[order[lh]];
  out->vertex[kLmRHand] = extrema[order[3 - lh]];
  out->vertex[kLmLFoot] = extrema[order[lf]];
  out->vertex[kLmRFoot] = extrema[order[7 - lf]];
  out->forward = fwd;
  out->trunk_centre = trunk;
  out->floor_z_m = floor_z;
  out->height_m = h;
  out->arm_span_m = (hand[1] - hand[0]).norm();
  return true;
}

std::array<int, kNumPrimary> LabelByTracking(
    const std::vector<Eigen::Vector3f>& points, const std::vector<int>& extrema,
    const std::array<Eigen::Vector3f, kNumPrimary>& predicted, double max_jump_m) {
  std::array<double, kNumPrimary> caps;
  caps.fill(max_jump_m);
  return LabelByTracking(points, extrema, predicted, caps);
}

std::array<int, kNumPrimary> LabelByTracking(
    const std::vector<Eigen::Vector3f>& points, const std::vector<int>& extrema,
    const std::array<Eigen::Vector3f, kNumPrimary>& predicted,
    const std::array<double, kNumPrimary>& max_jump_m,
    const std::vector<uint32_t>* allowed) {
  if (allowed != nullptr && allowed->size() != extrema.size())
    throw std::invalid_argument("LabelByTracking: one allowed mask per extremum");
  const int m = std::min<int>(static_cast<int>(extrema.size()), kNumPrimary);
  // d[l][e]: distance from label l's prediction to extremum e (e >= m or a
  // vetoed pairing: beyond the cap, i.e. none).
  double d[kNumPrimary][kNumPrimary];
  for (int l = 0; l < kNumPrimary; ++l)
    for (int e = 0; e < kNumPrimary; ++e)
      d[l][e] = e < m && (allowed == nullptr || ((*allowed)[e] >> l & 1u))
                    ? (points[extrema[e]] - predicted[l]).norm()
                    : max_jump_m[l] * 2;
  std::array<int, kNumPrimary> perm, best_perm;
  std::iota(perm.begin(), perm.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double cost = 0;
    for (int l = 0; l < kNumPrimary; ++l) cost += std::min(d[l][perm[l]], max_jump_m[l]);
    if (cost < best - 1e-9) {
      best = cost;
      best_perm = perm;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  std::array<int, kNumPrimary> label;
  for (int l = 0; l < kNumPrimary; ++l) {
    const int e = best_perm[l];
    label[l] = e < m && d[l][e] <= max_jump_m[l] ? extrema[e] : -1;
  }
  return label;
}

namespace {
// The limb a segment belongs to: 0 left arm, 1 right arm, 2 left leg, 3 right
// leg, -1 head, trunk or none.
int LimbOf(int segment) {
  return segment >= kLUpperArm && segment <= kRFoot ? (segment - kLUpperArm) / 3 : -1;
}
}  // namespace

std::vector<uint32_t> ExtremumLabelMasks(const Graph& graph,
                                         const std::vector<int>& extrema,
                                         const std::vector<int>& labels,
                                         ExtremumVeto veto) {
  if (static_cast<int>(labels.size()) != graph.num_vertices)
    throw std::invalid_argument("ExtremumLabelMasks: one label per graph vertex");
  static constexpr std::array<int, kNumPrimary> kOwn = {kHead, kLHand, kRHand, kLFoot,
                                                        kRFoot};
  std::vector<uint32_t> masks;
  masks.reserve(extrema.size());
  for (int v : extrema) {
    // Only the blob's own subject's labels (subject 0) count.
    std::array<int, kNumSegments + 1> count{};
    auto add = [&](int label) {
      if (label > 0 && SubjectOfLabel(label) == 0) ++count[SegmentOfLabel(label)];
    };
    add(labels[v]);
    for (int k = graph.offsets[v]; k < graph.offsets[v + 1]; ++k)
      add(labels[graph.targets[k]]);
    int label = kNoSegment;
    for (int s = 1; s <= kNumSegments; ++s)
      if (count[s] > (label == kNoSegment ? 0 : count[label])) label = s;
    uint32_t mask = 0;
    for (int l = 0; l < kNumPrimary; ++l) {
      bool allowed = label == kNoSegment;
      if (veto == ExtremumVeto::kOwnSegment)
        allowed = allowed || label == kOwn[l] || label == ParentSegment(kOwn[l]);
      else  // kMirroredLimb: the limb facing it across the body, the left for the right
        allowed = allowed || LimbOf(label) < 0 || LimbOf(kOwn[l]) < 0 ||
                  LimbOf(label) != (LimbOf(kOwn[l]) ^ 1);
      if (allowed) mask |= 1u << l;
    }
    masks.push_back(mask);
  }
  return masks;
}

void DropCoincidentHands(const std::vector<Eigen::Vector3f>& points,
                         const std::array<Eigen::Vector3f, kNumPrimary>& predicted,
                         double min_separation_m, std::array<int, kNumPrimary>* label) {
  std::array<int, kNumPrimary>& v = *label;
  if (min_separation_m <= 0 || v[kLmLHand] < 0 || v[kLmRHand] < 0) return;
  const Eigen::Vector3f& l = points[v[kLmLHand]];
  const Eigen::Vector3f& r = points[v[kLmRHand]];
  if ((l - r).norm() >= min_separation_m) return;
  // A tie keeps the left hand's, so that the outcome is deterministic.
  if ((l - predicted[kLmLHand]).norm() <= (r - predicted[kLmRHand]).norm())
    v[kLmRHand] = -1;
  else
    v[kLmLHand] = -1;
}

namespace {
// The ring |d - offset| <= half of a distance field, restricted (optionally) to
// the connected piece crossed by the shortest path from the field's sources to
// the body centre (`centre`: distances from it; `path_m`: the sources' own
// distance to it). Sorted vertex indices.
class RingFinder {
 public:
  explicit RingFinder(const Graph& g)
      : g_(g), in_ring_(g.num_vertices, 0), seen_(g.num_vertices, 0) {}
  std::vector<int> Find(const std::vector<float>& dist, const std::vector<float>& centre,
                        float path_m, float offset, float half, bool restrict,
                        int min_points) {
    std::vector<int> ring;
    const float lo = offset - half, hi = offset + half;
    for (int v = 0; v < g_.num_vertices; ++v)
      if (dist[v] >= lo && dist[v] <= hi) ring.push_back(v);
    if (!restrict || ring.empty()) return ring;
    // Seed: the ring vertex on the shortest path to the centre (the least
    // d + d_centre), when that path reaches the ring; grow within the ring.
    int seed = -1;
    if (path_m >= lo) {
      float best = std::numeric_limits<float>::infinity();
      for (int v : ring)
        if (dist[v] + centre[v] < best) {
          best = dist[v] + centre[v];
          seed = v;
        }
    }
    for (int v : ring) in_ring_[v] = 1;
    std::vector<int> piece;
    if (seed >= 0) Grow(seed, &piece);
    if (static_cast<int>(piece.size()) < min_points) {
      // The body centre is nearer than the offset, or the path crosses the
      // ring on a sliver (a limb touching the trunk in the naive graph): keep
      // the largest piece, the limb's full section.
      piece.clear();
      for (int v : ring) seen_[v] = 0;
      std::vector<int> other;
      for (int v : ring) {
        if (seen_[v]) continue;
        other.clear();
        Grow(v, &other);
        if (other.size() > piece.size()) piece.swap(other);
      }
    }
    for (int v : ring) in_ring_[v] = seen_[v] = 0;
    std::sort(piece.begin(), piece.end());
    return piece;
  }

 private:
  void Grow(int seed, std::vector<int>* piece) {
    seen_[seed] = 1;
    std::vector<int> stack(1, seed);
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      piece->push_back(v);
      for (int k = g_.offsets[v]; k < g_.offsets[v + 1]; ++k) {
        const int t = g_.targets[k];
        if (in_ring_[t] && !seen_[t]) {
          seen_[t] = 1;
          stack.push_back(t);
        }
      }
    }
  }
  const Graph& g_;
  std::vector<char> in_ring_, seen_;
};
}  // namespace

SecondaryLandmarks ComputeSecondaryLandmarks(
    const std::vector<Eigen::Vector3f>& points, const Graph& graph,
    const std::array<int, kNumPrimary>& primary_vertex,
    const std::array<double, kNumSecondary>& offset_m,
    const std::vector<float>& centre_distance_m, const LandmarkOptions& options) {
  SecondaryLandmarks out;
  out.vertex.fill(-1);
  for (auto& p : out.position) p.setZero();
  std::vector<float> dist;
  const std::vector<float>& centre = centre_distance_m;
  RingFinder finder(graph);
  const float half = static_cast<float>(options.ring_width_m / 2);
  std::array<std::vector<int>, kNumSecondary> rings;
  for (int p = 0; p < kNumPrimary; ++p) {
    if (primary_vertex[p] < 0) continue;
    bool primary_field = false;
    float path_m = 0;   // sources' distance to the centre
    int previous = -1;  // the distal secondary of the same limb, already found
    float reach = 0;    // the farthest ring measured from the primary itself
    for (int s = 0; s < kNumSecondary; ++s)
      if (kPrimaryOf[s] == p) reach = std::max(reach, static_cast<float>(offset_m[s]));
    // kPrimaryOf lists each limb's secondaries distal first (wrist, elbow).
    for (int s = 0; s < kNumSecondary; ++s) {
      if (kPrimaryOf[s] != p) continue;
      double offset = offset_m[s];
      const bool wrist = previous == kLmLWrist || previous == kLmRWrist;
      if (options.chain_arm_rings && wrist && out.valid[previous] &&
          offset_m[s] > offset_m[previous]) {
        // From the distal ring's points, as sources at distance zero.
        offset -= offset_m[previous];
        Dijkstra(graph, rings[previous], &dist, nullptr,
                 static_cast<float>(offset) + half);
        primary_field = false;
        path_m = std::numeric_limits<float>::infinity();
        for (int v : rings[previous]) path_m = std::min(path_m, centre[v]);
      } else if (!primary_field) {
        Dijkstra(graph, {primary_vertex[p]}, &dist, nullptr, reach + half);
        primary_field = true;
        path_m = centre[primary_vertex[p]];
      }
      previous = s;
      std::vector<int> ring =
          finder.Find(dist, centre, path_m, static_cast<float>(offset), half,
                      options.restrict_ring_to_limb, options.min_ring_points);
      if (static_cast<int>(ring.size()) < options.min_ring_points) continue;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int v : ring) c += points[v].cast<double>();
      const Eigen::Vector3f cf = (c / ring.size()).cast<float>();
      float best = std::numeric_limits<float>::infinity();
      for (int v : ring) {
        const float e = (points[v] - cf).squaredNorm();
        if (e < best) {
          best = e;
          out.vertex[s] = v;
        }
      }
      out.valid[s] = true;
      out.position[s] = cf;
      out.ring_points[s] = static_cast<int>(ring.size());
      rings[s] = std::move(ring);
    }
  }
  return out;
}

}  // namespace mkpose
