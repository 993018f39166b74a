// Per-subject posture estimation (sec. 2): AGEX extrema, primary landmarks
// (T-pose initialisation, then tracking), secondary landmarks, and the capsule
// skeleton fit of eq. (1). One tracker per human blob; the pipeline calls
// Update() once per frame set with that blob's points and its geodesic graph.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "mkpose/geodesic/agex.h"
#include "mkpose/geodesic/graph.h"
#include "mkpose/geodesic/landmarks.h"
#include "mkpose/skeleton/fit.h"
#include "mkpose/skeleton/model.h"

namespace mkpose {

class OptionRegistry;

struct PostureTrackerOptions {
  AgexOptions agex;
  LandmarkOptions landmarks;
  ProportionOptions proportions;
  FitOptions fit;
  // Initialisation: scale upper arm, forearm and hand so that the model's
  // shoulder-to-fingertip length matches the T-pose's (the height alone says
  // little about arm length).
  bool measure_arm_length = true;
  // Initialisation: capsule radii measured as the median distance of the
  // points nearest each capsule axis (sec. 2: "a shape model where each
  // segment is a capsule defined by a radius").
  bool measure_radii = true;
  // Measured radii and arm scale stay within these factors of the proportions.
  double min_measure_factor = 0.6;
  double max_measure_factor = 1.6;
  // Tracking: fewer assigned primary landmarks than this and the frame set is
  // kLostLandmarks (no fit; the previous posture is reported).
  int min_primary_landmarks = 3;
  // Tracking: a secondary landmark (neck, ankles, knees) farther than this from
  // the previous posture's prediction is dropped (a ring that slid onto a
  // touching limb).
  double max_secondary_jump_m = 0.3;
  // The same for the wrist and elbow rings, tighter: they are the ones that
  // slide across a contact (synthetic arms_cross: with the forearms on the
  // chest and each hand on the other arm, the elbow rings run onto the torso
  // and the other arm, 0.27 and 0.34 m from the true elbows, and the fit
  // twists the trunk to reach them). Over 24 seeds of arms_cross (3 s), 0.1 /
  // 0.12 / 0.15 / 0.2 / 0.3 gave a truth median error of 26.6 / 26.9 / 27.4 /
  // 30.1 / 34.4 mm and kept 52.6 / 50.5 / 44.8 / 45.2 / 42.0% of the naive
  // graph's invalid edges; hands lost (p90 > 0.3 m) on 10 of 24 at 0.15, 15 at
  // 0.3. hand_on_hip, tpose, wave, turn, tool and two_workers: within 0.3 mm.
  // At 30 frame sets/s 0.15 m is a wrist at 4.5 m/s. Beyond the paper.
  double max_arm_secondary_jump_m = 0.15;
  // Tracking: an extremum is a hand, foot or head only when its geodesic
  // distance from the body centre is at least this fraction of that label's
  // at the T-pose (meant for the bent elbow that becomes an extremum when the
  // hand touches the hip). Off by default: on the synthetic hand_on_hip the
  // AGEX start vertex moves with the arm, distances shrink for every label and
  // 0.7 lost the right hand too (0.156 m vs 0.023 m median, 28 frame sets lost).
  double min_geodesic_ratio = 0.0;
  // Tracking: an extremity farther from its limb's root in the previous
  // posture (neck, shoulder, hip) than this factor of the limb's length plus
  // landmarks.max_jump_m is not assigned.
  double max_reach_factor = 1.1;
  // Tracking: hand extrema closer than this are one hand seen twice (two AGEX
  // extrema on one hand while the hands touch): only the one nearer its
  // prediction is assigned (geodesic/landmarks.h, DropCoincidentHands). Less
  // than a hand's length (~0.19 m), more than the tips of two hands side by
  // side. Beyond the paper; 0 = off. On seeds 1-24 of synthetic arms_cross
  // (3 s) with the previous blob's truth labels the hands are lost (p90 > 0.3
  // m) on 5 instead of 12 (36 seeds, before max_arm_secondary_jump_m: 11
  // instead of 18; with the posture's labels 24 instead of 23).
  double min_hand_separation_m = 0.12;
  // Tracking: what the MVS labels say of an extremum (beyond the paper, which
  // assigns by nearness alone; needs the MVS on). "off": nearness to the
  // prediction only. "veto": an extremum the vote labelled (the most frequent
  // label on it and its graph neighbours) may take only the landmark whose
  // segment, or the segment it hangs from, that label is (geodesic/landmarks.h,
  // ExtremumLabelMasks): where the hands cross, the nearest extremum to the
  // left hand's prediction is often the right hand's tip, and when a hand lies
  // on the other arm the extremum AGEX finds in its place is the elbow.
  // "mirror": only the facing limb's labels veto (the right arm's for the left
  // hand), so an elbow may still be its hand. Synthetic arms_cross (3 s, seeds
  // 1-72): "veto" halves the all-joint truth p90 (~195 -> ~89 mm) but keeps
  // ~30% of the naive graph's invalid edges instead of ~22% (the tracked arm's
  // capsules reach into the contact and their labels spill;
  // docs/EXPERIMENTS.md); hand_on_hip, tpose, wave, turn, tool and two_workers
  // are unchanged. Off by default for that.
  std::string extremum_labels = "off";
  // Tracking: a label lost for a while searches farther than
  // landmarks.max_jump_m (jump_growth_m); an extremum found only by that
  // farther search must have a geodesic distance from the body centre of at
  // least this fraction of the label's at the T-pose (0: off). Meant for the
  // stump of an arm whose forearm is hidden, which a lost hand's growing search
  // otherwise takes (PostureTracker's occlusion test with the surface term and
  // the wrist pull: the hand ends 49 cm off; with the default fit 7 cm, 1 cm
  // with this gate). Measured at 0.7 against 0 (3 s synthetic sequences):
  // hand_on_hip (seeds 1-24), tpose (1-6), wave, turn, tool and two_workers
  // (1-2) byte-identical; arms_cross (1-72) 21.9 -> 21.7% of the invalid
  // edges kept, all-joint truth p90 194 -> 185 mm (better on 11 seeds, worse
  // on 10). Beyond the paper; 0 = off.
  double lost_min_geodesic_ratio = 0.7;
  // Tracking, beyond the paper (sec. 2 takes a hand's extremum for its tip):
  // where a hand rests its fingers on another part the graph joins them to
  // that part, so they are no geodesic extremum, and the hand's extremum is a
  // point further back on the hand; pulling the model's tip onto it drags the
  // hand back along its axis, and the arm with it (synthetic arms_cross seed
  // 16, frame set 54: the extremum 7 cm from the wrist, the fitted hand 11-13
  // cm off; docs/EXPERIMENTS.md). A hand extremum whose projection on the
  // previous posture's wrist-to-tip line lies less than this fraction of the
  // way from the wrist (HandFraction) pulls the nearest point of the model
  // hand's wrist-to-tip segment instead of the tip (LandmarkTargets::
  // hand_on_axis). 0 = off, the paper's tip. Measured at 0.5 against 0 (3 s
  // synthetic sequences, truth p90s, seeds better / worse; README, "Fitting
  // the blob's surface"): arms_cross (seeds 1-72) the hands 173 / 73 -> 86 /
  // 43 mm (56 / 16, 43 / 26), the all-joint 68 -> 62 mm (54 / 18), 17.3 ->
  // 15.0% of the invalid edges kept (36 / 36, within chance); hand_on_hip
  // (1-24) within chance (the resting hand 69 -> 71 mm, 6 / 8); tpose, wave,
  // turn and tool byte-identical.
  double hand_tip_min_fraction = 0.5;
  // Tracking: a fit that moves the pelvis farther than this between frame sets
  // is a failure (kFitFailed, previous posture kept); ~3 m/s at 8 Hz.
  double max_root_jump_m = 0.4;
  bool Check(std::string* why) const;
  void Register(OptionRegistry* r, const std::string& prefix);
};

// Where `point` projects on the line from `wrist` to `tip`: 0 at the wrist, 1
// at the tip (PostureTrackerOptions::hand_tip_min_fraction). 1 when the two
// coincide.
double HandFraction(const Eigen::Vector3d& wrist, const Eigen::Vector3d& tip,
                    const Eigen::Vector3d& point);

enum class PostureStatus {
  kNotInitialised,  // no T-pose seen yet: no posture
  kInitialised,     // this frame set's T-pose initialised the model and was fitted
  kTracked,         // tracked and fitted
  kFitFailed,       // the fit failed: previous posture reported
  kLostLandmarks,   // too few primary landmarks: previous posture reported
  kNoPoints,        // empty blob (or graph mismatch): nothing done
};
const char* PostureStatusName(PostureStatus s);

struct PostureEstimate {
  PostureStatus status = PostureStatus::kNotInitialised;
  std::string message;  // why not initialised, lost, failed
  // True when joints/capsules hold a posture (this one's or the previous one's).
  bool has_posture = false;
  std::array<Eigen::Vector3d, kNumJoints> joints;  // FORMAT.md order, world, m
  std::array<Capsule, kNumSegments> capsules;      // index = segment - 1
  PostureParams q{};
  std::vector<int> extrema;                       // AGEX vertices, in the order found
  std::array<int, kNumPrimary> primary_vertex{};  // -1: unassigned
  std::array<Eigen::Vector3f, kNumPrimary> primary_position;
  std::array<int, kNumSecondary> secondary_vertex{};  // -1: none
  std::array<Eigen::Vector3f, kNumSecondary> secondary_position;
  // A secondary ring that was found but dropped by the tracking gate
  // (max_secondary_jump_m, max_arm_secondary_jump_m): its secondary_vertex is
  // -1, gated_vertex (else -1) and secondary_position are the dropped ring's.
  std::array<int, kNumSecondary> gated_vertex{-1, -1, -1, -1, -1, -1, -1, -1, -1};
  // Per hand (0 left, 1 right): its extremum was taken for a point of the hand
  // short of its tip (PostureTrackerOptions::hand_tip_min_fraction).
  std::array<bool, 2> hand_on_axis{};
  FitSummary fit;
  double agex_ms = 0, landmarks_ms = 0, fit_ms = 0;  // compute times
};

class PostureTracker {
 public:
  // The default options (out of line: GCC 12 warns -Wmaybe-uninitialized on
  // the options' strings when a caller's `= {}` temporary is inlined).
  PostureTracker();
  // Throws OptionError when the options fail Check().
  explicit PostureTracker(const PostureTrackerOptions& options);
  // `graph` spans exactly `blob_points` (naive or refined). `labels` (optional,
  // one per point, LabelOf() values, the blob's own subject 0): the MVS labels
  // of the blob, which FitOptions::surface_labels lets choose the capsule each
  // labelled sample of the surface term pulls. Deterministic.
  PostureEstimate Update(const std::vector<Eigen::Vector3f>& blob_points,
                         const Graph& graph, const std::vector<int>* labels = nullptr);
  // Forget the subject: the next T-pose initialises again.
  void Reset();
  bool initialised() const { return initialised_; }
  const BodyDimensions& dimensions() const { return dims_; }
  const PostureParams& posture() const { return q_; }
  // Secondary landmark offsets (m) derived from the measured segment lengths.
  std::array<double, kNumSecondary> SecondaryOffsets() const;

 private:
  bool Initialise(const std::vector<Eigen::Vector3f>& points, const Graph& graph,
                  const AgexResult& agex, PostureEstimate* out);
  void Track(const std::vector<Eigen::Vector3f>& points, const Graph& graph,
             const AgexResult& agex, const std::vector<int>* labels,
             PostureEstimate* out);
  void FillPosture(PostureEstimate* out) const;

  PostureTrackerOptions options_;
  bool initialised_ = false;
  BodyDimensions dims_;
  PostureParams q_{};
  std::vector<std::pair<int, int>> pairs_;
  std::array<int, kNumPrimary> missing_{};  // frame sets each label went unassigned
  std::array<float, kNumPrimary> tpose_centre_distance_{};  // geodesic, at initialisation
};

}  // namespace mkpose
