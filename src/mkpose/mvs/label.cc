#include "mkpose/mvs/label.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>

#include "mkpose/geometry/body.h"
#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"
#include "mkpose/util/random.h"

namespace mkpose {

namespace {

// skeleton_noise_joints as a mask over FORMAT.md's joints: '+'-separated
// joint names or groups (all, trunk, arms, legs); nullopt (and `why`) when a
// name is neither.
std::optional<std::array<bool, kNumJoints>> NoiseJointMask(const std::string& list,
                                                           std::string* why) {
  std::array<bool, kNumJoints> mask{};
  size_t begin = 0;
  while (begin <= list.size()) {
    size_t end = list.find('+', begin);
    if (end == std::string::npos) end = list.size();
    const std::string name = list.substr(begin, end - begin);
    int first = -1, last = -1;  // the joints [first, last] the name stands for
    if (name == "all") first = 0, last = kNumJoints - 1;
    if (name == "trunk") first = kJHead, last = kJPelvis;
    if (name == "arms") first = kJLShoulder, last = kJRHand;
    if (name == "legs") first = kJLHip, last = kJRFoot;
    for (int j = 0; j < kNumJoints && first < 0; ++j)
      if (name == JointName(j)) first = last = j;
    if (first < 0) {
      std::string names;
      for (int j = 0; j < kNumJoints; ++j) names += std::string(", ") + JointName(j);
      *why = "\"" + name + "\" is neither a joint nor a group (all, trunk, arms, legs" +
             names + "; several joined by '+')";
      return std::nullopt;
    }
    for (int j = first; j <= last; ++j) mask[j] = true;
    begin = end + 1;
  }
  return mask;
}

}  // namespace

void LabelOptions::Register(OptionRegistry* r, const std::string& prefix) {
  r->Add(prefix + ".capsule_margin_m", &capsule_margin_m,
         "grow capsules by this much when labelling previous points (sec. 2.1: 0)");
  r->Add(prefix + ".capsule_scale", &capsule_scale,
         "and scale their radii by this factor (1: the shape model as it is)");
  r->Add(prefix + ".contested", &contested,
         "a point in several capsules: the nearest axis, or the least axis distance / "
         "radius (relative), or that only among the pelvis and the thighs "
         "(hips_relative)",
         {"axis", "relative", "hips_relative"});
  r->Add(prefix + ".previous_votes", &previous_votes,
         "previous points' MVS labels: off (shape model only, sec. 2.1), fill (where "
         "no capsule contains a point), fill_and_keep (also where the capsule's segment "
         "is not the same or adjacent)",
         {"off", "fill", "fill_and_keep"});
  r->Add(prefix + ".previous_source", &previous_source,
         "previous points' labels: posture (the previous posture's capsules, sec. 2.1) "
         "or truth (their truth labels: a diagnostic of the voting alone, synthetic "
         "sequences only); truth_at_contacts / truth_outside_contacts: the truth at "
         "the self-contact points only / everywhere else, the posture's elsewhere; "
         "truth_skeleton: the capsules on the truth joints instead of the fitted ones "
         "(truth/joints.csv)",
         {"posture", "truth", "truth_at_contacts", "truth_outside_contacts",
          "truth_skeleton"});
  r->Add(prefix + ".hand_keep_margin_m", &hand_keep_margin_m,
         "fill_and_keep: a carried upper-arm, forearm or hand label inside a hand's "
         "capsule is kept only within this distance of its own segment's capsule (m; "
         "negative: always kept)");
  r->Add(prefix + ".hand_tip_extension_m", &hand_tip_extension_m,
         "the hands' capsules lengthened past the fingertip by this much in the "
         "previous posture's shape model the MVS labels and votes with (m, 0 to 0.1; "
         "0: the paper's shape model)");
  r->Add(prefix + ".skeleton_offset_m", &skeleton_offset_m,
         "previous_source = truth_skeleton only: each truth joint displaced by one fixed "
         "random offset for the whole run, sigma per axis (m; 0: none)");
  r->Add(prefix + ".skeleton_jitter_m", &skeleton_jitter_m,
         "previous_source = truth_skeleton only: each truth joint displaced anew in "
         "every frame set, sigma per axis (m; 0: none)");
  r->Add(prefix + ".skeleton_noise_seed", &skeleton_noise_seed,
         "the seed of skeleton_offset_m's and skeleton_jitter_m's draws");
  r->Add(prefix + ".skeleton_noise_joints", &skeleton_noise_joints,
         "the joints skeleton_offset_m and skeleton_jitter_m displace: FORMAT.md's "
         "joint names or the groups all, trunk (Head to Pelvis), arms (shoulders to "
         "hands), legs (hips to feet), joined by '+' (arms+Head)");
  r->Add(prefix + ".carried_votes", &carried_votes,
         "the vote's labels that previous_votes carries: all, or confident (no tie, no "
         "3D fallback, no camera voting for a non-adjacent segment)",
         {"all", "confident"});
}

bool LabelOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION_GE(capsule_margin_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(capsule_scale, 1.0);
  MKPOSE_CHECK_OPTION(
      contested == "axis" || contested == "relative" || contested == "hips_relative",
      contested, "axis, relative or hips_relative");
  MKPOSE_CHECK_OPTION(previous_votes == "off" || previous_votes == "fill" ||
                          previous_votes == "fill_and_keep",
                      previous_votes, "off, fill or fill_and_keep");
  MKPOSE_CHECK_OPTION(previous_source == "posture" || previous_source == "truth" ||
                          previous_source == "truth_at_contacts" ||
                          previous_source == "truth_outside_contacts" ||
                          previous_source == "truth_skeleton",
                      previous_source,
                      "posture, truth, truth_at_contacts, truth_outside_contacts or "
                      "truth_skeleton");
  MKPOSE_CHECK_OPTION(carried_votes == "all" || carried_votes == "confident", carried_votes,
                      "all or confident");
  MKPOSE_CHECK_OPTION(std::isfinite(hand_keep_margin_m), hand_keep_margin_m,
                      "a finite distance (negative: always keep)");
  MKPOSE_CHECK_OPTION(hand_tip_extension_m >= 0 && hand_tip_extension_m <= 0.1,
                      hand_tip_extension_m, "between 0 and 0.1 m");
  MKPOSE_CHECK_OPTION_GE(skeleton_offset_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(skeleton_jitter_m, 0.0);
  // They displace the truth skeleton's joints; there is nothing else to displace.
  const bool on_truth_skeleton = previous_source == "truth_skeleton";
  MKPOSE_CHECK_OPTION(skeleton_offset_m == 0 || on_truth_skeleton, skeleton_offset_m,
                      "0 unless previous_source is truth_skeleton");
  MKPOSE_CHECK_OPTION(skeleton_jitter_m == 0 || on_truth_skeleton, skeleton_jitter_m,
                      "0 unless previous_source is truth_skeleton");
  std::string bad;
  if (!NoiseJointMask(skeleton_noise_joints, &bad)) {
    *why = "skeleton_noise_joints = \"" + skeleton_noise_joints + "\": " + bad;
    return false;
  }
  return true;
}

namespace {
bool IsHand(int segment) { return segment == kLHand || segment == kRHand; }
// LabelOptions::contested = hips_relative: the segments of its relative contest.
bool HipSegment(int segment) {
  return segment == kPelvis || segment == kLThigh || segment == kRThigh;
}
// The distance from p to the surface of the capsule labelled `label`
// (negative inside); -inf when the posture has none (the label is kept).
double SurfaceDistance(const Eigen::Vector3d& p,
                       const std::vector<SubjectCapsules>& posture, int label) {
  for (const SubjectCapsules& subject : posture)
    for (const Capsule& c : subject.capsules)
      if (LabelOf(subject.subject, c.segment) == label) return c.SignedDistance(p);
  return -std::numeric_limits<double>::infinity();
}
}  // namespace

std::vector<int> LabelPreviousPoints(const std::vector<Eigen::Vector3f>& points,
                                     const std::vector<SubjectCapsules>& posture,
                                     const LabelOptions& options, LabelStats* stats,
                                     const std::vector<int>& previous_votes) {
  std::string why;
  if (!options.Check(&why)) throw OptionError(why);
  if (!previous_votes.empty() && previous_votes.size() != points.size())
    throw std::invalid_argument("LabelPreviousPoints: " +
                                std::to_string(previous_votes.size()) +
                                " previous MVS labels for " +
                                std::to_string(points.size()) + " points");
  const bool fill = options.previous_votes != "off" && !previous_votes.empty();
  const bool keep = fill && options.previous_votes == "fill_and_keep";
  LabelStats s;
  s.points = static_cast<int>(points.size());
  std::vector<int> labels(points.size(), 0);
  const bool relative = options.contested == "relative";
  const bool hips_relative = options.contested == "hips_relative";
  // hips_relative: the containing pelvis and thigh capsules of a point, as
  // (axis distance / radius, label); reused from point to point.
  std::vector<std::pair<double, int>> hips;
  // A point farther than half the axis plus the radius from a capsule's
  // centre is outside it (axis distance >= centre distance - half axis), so
  // most capsules are passed over without the point-segment distance. The
  // bound is widened by 1e-9 relative (and 1e-18 m^2) so that no point the
  // distance would put inside, to the last bit, is passed over: the labels
  // are the full scan's (LabelPreviousPoints.SkippingFarCapsulesChangesNoLabel).
  struct Reach {
    double radius;  // grown by the margin and the scale
    Eigen::Vector3d centre;
    double squared;  // negative: no point is inside
  };
  std::vector<Reach> reach;
  for (const SubjectCapsules& subject : posture)
    for (const Capsule& c : subject.capsules) {
      const double radius = (c.radius + options.capsule_margin_m) * options.capsule_scale;
      const double r = 0.5 * (c.b - c.a).norm() + radius;
      reach.push_back(
          {radius, 0.5 * (c.a + c.b), r >= 0 ? r * r * (1 + 1e-9) + 1e-18 : -1.0});
    }
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = points[i].cast<double>();
    double best_axis = std::numeric_limits<double>::infinity();
    int best = 0, inside = 0;
    hips.clear();
    size_t k = 0;
    for (const SubjectCapsules& subject : posture)
      for (const Capsule& c : subject.capsules) {
        const Reach& bound = reach[k++];
        if ((p - bound.centre).squaredNorm() > bound.squared) continue;  // outside
        const double axis = PointSegmentDistance(p, c.a, c.b);
        const double radius = bound.radius;
        if (!(axis <= radius)) continue;  // NaN: outside
        ++inside;
        const int label = LabelOf(subject.subject, c.segment);
        // sec. 2.1: "we choose the closest segment".
        const double depth = radius > 0 ? axis / radius : axis;  // relative's key
        const double key = relative ? depth : axis;
        if (key < best_axis || (key == best_axis && label < best)) {
          best_axis = key;
          best = label;
        }
        if (hips_relative && HipSegment(c.segment)) hips.push_back({depth, label});
      }
    // hips_relative: where the nearest axis is the pelvis's or a thigh's, the
    // one of that subject's pelvis and thighs that holds the point deepest
    // (the least axis distance / radius; ties: the lower label) takes it.
    if (!hips.empty() && best != 0 && HipSegment(SegmentOfLabel(best))) {
      std::pair<double, int> deepest{std::numeric_limits<double>::infinity(), 0};
      for (const std::pair<double, int>& h : hips)
        if (SubjectOfLabel(h.second) == SubjectOfLabel(best))
          deepest = std::min(deepest, h);
      best = deepest.second;
    }
    labels[i] = best;
    if (inside > 0) ++s.labelled;
    if (inside > 1) ++s.contested;
    if (fill && previous_votes[i] != 0) {
      if (best == 0) {
        labels[i] = previous_votes[i];
        ++s.filled;
      } else if (keep && EdgeInvalid(best, previous_votes[i])) {
        // A capsule across a contact: the label carried by the flow stays,
        // unless a hand's capsule has a carried arm label far from its own
        // limb (LabelOptions::hand_keep_margin_m).
        if (options.hand_keep_margin_m >= 0 && IsHand(SegmentOfLabel(best)) &&
            IsArmSegment(SegmentOfLabel(previous_votes[i])) &&
            SurfaceDistance(p, posture, previous_votes[i]) > options.hand_keep_margin_m) {
          ++s.released;
        } else {
          labels[i] = previous_votes[i];
          ++s.kept;
        }
      }
    }
  }
  s.unlabelled = s.points - s.labelled - s.filled;
  if (stats != nullptr) *stats = s;
  return labels;
}

void LengthenHands(double extension_m, std::vector<SubjectCapsules>* posture) {
  if (extension_m == 0) return;
  for (SubjectCapsules& subject : *posture)
    for (Capsule& c : subject.capsules) {
      const double length = (c.b - c.a).norm();
      if (IsHand(c.segment) && length > 0) c.b += (c.b - c.a) * (extension_m / length);
    }
}

std::array<Eigen::Vector3d, kNumJoints> PerturbSkeleton(
    const std::array<Eigen::Vector3d, kNumJoints>& joints, const LabelOptions& options,
    int track, int64_t frame_set) {
  std::string why;
  if (!options.Check(&why)) throw OptionError(why);
  if (options.skeleton_offset_m == 0 && options.skeleton_jitter_m == 0) return joints;
  const std::array<bool, kNumJoints> mask =
      *NoiseJointMask(options.skeleton_noise_joints, &why);
  // One stream per (seed, track, joint) for the fixed offset, and one per
  // (seed, track, joint, frame set) for the jitter: a joint's draws do not
  // depend on which other joints are displaced.
  const uint64_t base = HashCombine(static_cast<uint64_t>(options.skeleton_noise_seed),
                                    static_cast<uint64_t>(track));
  std::array<Eigen::Vector3d, kNumJoints> out = joints;
  for (int j = 0; j < kNumJoints; ++j) {
    if (!mask[j]) continue;
    const uint64_t joint_seed = HashCombine(base, static_cast<uint64_t>(j));
    Rng offset(joint_seed);
    Rng jitter(HashCombine(joint_seed, static_cast<uint64_t>(frame_set) + 1));
    for (int a = 0; a < 3; ++a)
      out[j][a] += options.skeleton_offset_m * offset.Normal() +
                   options.skeleton_jitter_m * jitter.Normal();
  }
  return out;
}

std::vector<int> SubstituteTruthLabels(std::vector<int> labels,
                                       const std::vector<int>& truth,
                                       const std::vector<uint8_t>& contact,
                                       bool at_contacts) {
  if (truth.size() != labels.size() || contact.size() != labels.size())
    throw std::invalid_argument(
        "SubstituteTruthLabels: " + std::to_string(labels.size()) + " labels, " +
        std::to_string(truth.size()) + " truth labels and " +
        std::to_string(contact.size()) + " contact flags");
  for (size_t i = 0; i < labels.size(); ++i)
    if ((contact[i] != 0) == at_contacts) labels[i] = truth[i];
  return labels;
}

int ClosestSegment(const Eigen::Vector3f& point,
                   const std::vector<SubjectCapsules>& posture,
                   const std::vector<int>& candidates, SegmentDistance* distance) {
  const Eigen::Vector3d p = point.cast<double>();
  const double inf = std::numeric_limits<double>::infinity();
  SegmentDistance best{inf, inf};
  int best_label = 0;
  for (const SubjectCapsules& subject : posture)
    for (const Capsule& c : subject.capsules) {
      const int label = LabelOf(subject.subject, c.segment);
      if (!candidates.empty() &&
          std::find(candidates.begin(), candidates.end(), label) == candidates.end())
        continue;
      const double axis = PointSegmentDistance(p, c.a, c.b);
      if (!std::isfinite(axis)) continue;  // NaN point: no segment
      const SegmentDistance d{std::max(0.0, axis - c.radius), axis};
      if (d < best || (!(best < d) && best_label != 0 && label < best_label)) {
        best = d;
        best_label = label;
      }
    }
  if (distance != nullptr) *distance = best;
  return best_label;
}

}  // namespace mkpose
