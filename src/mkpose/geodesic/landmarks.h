// Landmarks (sec. 2): the five geodesic extrema labelled as primary landmarks
// (head, hands, feet), initialised from a T-pose and then tracked; secondary
// landmarks (neck, wrists, elbows, ankles, knees) as the centroid of the ring of
// points at a pre-determined geodesic offset from their primary landmark.
// World frame of FORMAT.md: z is up.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mkpose/geodesic/graph.h"
#include "mkpose/geometry/body.h"

namespace mkpose {

class OptionRegistry;

enum PrimaryLandmark : int { kLmHead = 0, kLmLHand, kLmRHand, kLmLFoot, kLmRFoot };
constexpr int kNumPrimary = 5;
enum SecondaryLandmark : int {
  kLmNeck = 0,
  kLmLWrist,
  kLmLElbow,
  kLmRWrist,
  kLmRElbow,
  kLmLAnkle,
  kLmLKnee,
  kLmRAnkle,
  kLmRKnee,
};
constexpr int kNumSecondary = 9;
const char* PrimaryName(int l);    // "Head", "LHand", ...
const char* SecondaryName(int l);  // "Neck", "LWrist", ...
// The primary landmark a secondary one is measured from (Neck: Head, ...).
int PrimaryOfSecondary(int secondary);
// What a landmark stands for in the truth (landmarks.csv): the body segment
// whose end a primary landmark is (kHead, kLHand, ...) and the joint a
// secondary landmark's ring centres on (kJNeck, kJLWrist, ...).
int PrimarySegment(int primary);
int SecondaryJoint(int secondary);

// T-pose recognition (sec. 2: "arms are out the side and slightly offset to the
// front for left-right side disambiguation"). Ratios are of the height H =
// highest extremum - lowest blob point.
struct TPoseOptions {
  // Shortest body accepted (children included, a chair-high blob is not).
  double min_height_m = 1.0;
  // Hands: both at shoulder height, i.e. within [min, max] * H above the floor.
  double min_hand_height_ratio = 0.6;
  double max_hand_height_ratio = 0.97;
  // Hands at the same height: |z_left - z_right| <= ratio * H.
  double max_hand_height_difference_ratio = 0.12;
  // Arms out: horizontal hand-to-hand distance >= ratio * H (span ~ H).
  double min_arm_span_ratio = 0.7;
  // Feet near the floor: <= ratio * H above the lowest point.
  double max_foot_height_ratio = 0.2;
  // Forward offset of the hands and feet from the trunk axis, summed, needed
  // to tell left from right (arms slightly to the front, toes forward).
  double min_forward_offset_m = 0.04;
  bool Check(std::string* why) const;
  void Register(OptionRegistry* r, const std::string& prefix);
};

struct LandmarkOptions {
  TPoseOptions tpose;
  // Tracking: an extremum farther than this from a label's prediction (the
  // previous posture) is not assigned to it; the label is then left to the
  // model. The paper is silent; ~ a hand's travel between frame sets at 8 Hz.
  double max_jump_m = 0.35;
  // A label left unassigned searches farther each frame set by this much (the
  // model cannot bring a limb back without its landmark), up to max_search_m.
  double jump_growth_m = 0.1;
  double max_search_m = 1.0;
  // Ring half-width: points with |d - offset| <= ring_width_m / 2 (sec. 2:
  // "the ring of points ... at a pre-determined geodesic distance offset").
  // About two voxel leaves so that a 3 cm grid gives a closed ring.
  double ring_width_m = 0.06;
  // Rings with fewer points give no secondary landmark.
  int min_ring_points = 3;
  // Keep only the ring's connected piece crossed by the shortest path from the
  // primary landmark to the AGEX start vertex (the body centre; the ring vertex
  // minimising d_primary + d_centre lies on it): the limb's own
  // cross-section, not a piece of a touching limb at the same distance. When
  // that path misses the ring or crosses it on a sliver (contact), the largest
  // piece.
  bool restrict_ring_to_limb = true;
  // Elbow rings at (elbow - wrist offset) from the wrist ring's points instead
  // of at the elbow offset from the hand tip, so that the hand's shape and
  // bend do not bias them. Not for knees: the ankle ring is slanted over the
  // instep. Off: the paper's literal "offset from the respective primary".
  bool chain_arm_rings = true;
  bool Check(std::string* why) const;
  void Register(OptionRegistry* r, const std::string& prefix);
};

// The outcome of the T-pose labelling, with what the skeleton initialisation
// measures from it.
struct TPoseLabelling {
  std::array<int, kNumPrimary> vertex{};                   // extremum vertex per label
  Eigen::Vector3f forward = Eigen::Vector3f::UnitX();      // horizontal unit
  Eigen::Vector3f trunk_centre = Eigen::Vector3f::Zero();  // horizontal at floor
  double floor_z_m = 0;
  double height_m = 0;    // head top - floor
  double arm_span_m = 0;  // hand tip to hand tip
};

// Labels the extrema when they form a T-pose. Returns false with `why_not` set
// when they do not (fewer than five extrema, arms not out, ...).
bool LabelTPose(const std::vector<Eigen::Vector3f>& points,
                const std::vector<int>& extrema, const TPoseOptions& options,
                TPoseLabelling* out, std::string* why_not);

// Tracking: the assignment of extrema to labels minimising the summed distance
// to `predicted` (each term capped at max_jump_m; a label whose extremum is
// farther gets -1). All 5! assignments are tried; the first minimum in
// lexicographic order wins, so the result is deterministic.
std::array<int, kNumPrimary> LabelByTracking(
    const std::vector<Eigen::Vector3f>& points, const std::vector<int>& extrema,
    const std::array<Eigen::Vector3f, kNumPrimary>& predicted, double max_jump_m);
// The same with a cap per label (a label lost for a while searches farther),
// and optionally a veto: bit l of (*allowed)[e] clear means extrema[e] may not
// take label l (as if it were beyond label l's cap). `allowed` has one mask per
// extremum (std::invalid_argument otherwise); nullptr: every pairing allowed.
std::array<int, kNumPrimary> LabelByTracking(
    const std::vector<Eigen::Vector3f>& points, const std::vector<int>& extrema,
    const std::array<Eigen::Vector3f, kNumPrimary>& predicted,
    const std::array<double, kNumPrimary>& max_jump_m,
    const std::vector<uint32_t>* allowed = nullptr);

// Tracking with the MVS labels (beyond the paper): which primary labels an
// extremum may take, as LabelByTracking's `allowed` masks. An extremum's label
// is the most frequent segment among the labelled points of it and its graph
// neighbours (ties: the lower segment); `labels` holds LabelOf() values, one
// per graph vertex, the blob's own subject 0 (other subjects' labels do not
// count; std::invalid_argument when the sizes differ). An extremum with a label
// may take only the primary labels whose own segment (Head, LHand, RHand,
// LFoot, RFoot) or its parent (torso, forearm, shank) that label is: a tip the
// vote calls the right forearm is not the left hand, an elbow the vote calls
// the left upper arm is no hand at all. An extremum with no labelled point
// near it may take any.
// kMirroredLimb vetoes less: only the label of the limb facing the primary's
// across the body (the right arm's segments for the left hand, the left leg's
// for the right foot), so an elbow labelled as its own upper arm may still be
// the hand.
enum class ExtremumVeto { kOwnSegment, kMirroredLimb };
std::vector<uint32_t> ExtremumLabelMasks(const Graph& graph,
                                         const std::vector<int>& extrema,
                                         const std::vector<int>& labels,
                                         ExtremumVeto veto = ExtremumVeto::kOwnSegment);

// Tracking: the two hand labels given extrema closer than min_separation_m
// are one hand seen twice, not two hands: when the hands touch, AGEX can put
// two extrema on one of them and leave the other's tip without one (synthetic
// arms_cross, where the fingertips cross). Nearness to the prediction then
// hands the wrong tip to one label, and the model swaps the hands. Only the
// label nearer its prediction keeps its extremum; the other gets -1 and is left
// to the model for that frame set. min_separation_m <= 0 does nothing.
void DropCoincidentHands(const std::vector<Eigen::Vector3f>& points,
                         const std::array<Eigen::Vector3f, kNumPrimary>& predicted,
                         double min_separation_m, std::array<int, kNumPrimary>* label);

struct SecondaryLandmarks {
  std::array<bool, kNumSecondary> valid{};
  std::array<Eigen::Vector3f, kNumSecondary> position;  // ring centroid
  std::array<int, kNumSecondary> vertex{};  // ring vertex nearest the centroid, -1
  std::array<int, kNumSecondary> ring_points{};
};

// Secondary landmarks from primary vertices (-1: skipped), geodesic offsets in
// metres per secondary landmark, and the geodesic distance of every vertex from
// the body centre (AgexResult::centre_distance_m, for the limb restriction).
// One Dijkstra per valid primary landmark, one more per chained ring
// (options.chain_arm_rings), each stopped just beyond its farthest ring.
SecondaryLandmarks ComputeSecondaryLandmarks(
    const std::vector<Eigen::Vector3f>& points, const Graph& graph,
    const std::array<int, kNumPrimary>& primary_vertex,
    const std::array<double, kNumSecondary>& offset_m,
    const std::vector<float>& centre_distance_m, const LandmarkOptions& options);

}  // namespace mkpose
