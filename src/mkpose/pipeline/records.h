// What the evaluation keeps of one frame set: the per-frame-set record that
// frames.csv, graph.csv and labels.csv print a row of, independent of the
// pipeline's own types (docs/RESULTS.md). It lives here, below eval, because
// the processor fills its scores against the truth (LabelTruth, SegmentTruth,
// VoteTruth) directly; it depends on geometry only.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "mkpose/geometry/body.h"

namespace mkpose {

// A blob's labels against its truth labels (mvs/refine.h CompareBlobLabels):
// the points with a truth label, those labelled with their segment, and the
// same at the self-contacts (ContactVertices) with the labels there of a
// segment neither theirs nor adjacent. -1 throughout: not scored (no truth).
struct LabelTruth {
  int64_t known = -1, correct = -1;
  int64_t contact_points = -1, contact_correct = -1, contact_incompatible = -1;
  bool scored() const { return known >= 0; }
};

// The same per truth segment (index segment - 1), for segments.csv: the
// segment's points, the points labelled with it (of those with a truth
// label), those both, and how far the labelled points' centroid lies from the
// segment's (NaN: either set empty, or not scored). All zero: not scored.
struct SegmentTruth {
  std::array<int64_t, kNumSegments> known{}, labelled{}, correct{};
  std::array<double, kNumSegments> offset_m;
  SegmentTruth() { offset_m.fill(std::numeric_limits<double>::quiet_NaN()); }
};

// The vote's single-camera votes against the truth (mvs/refine.h
// AttributeVoteErrors): the votes for points with a truth label, those for a
// segment neither the point's nor adjacent, and of those the ones taken from
// a wrongly labelled previous point of the point's own part (inherited) or
// from a rightly labelled one of another part (spilled). -1 throughout: not
// scored (no truth for this blob or the previous one).
struct VoteTruth {
  int64_t votes = -1, incompatible = -1, inherited = -1, spilled = -1;
  bool scored() const { return votes >= 0; }
};

// The pipeline's stages in data-flow order (Fig. 1), as latency.csv lists them.
enum Stage : int {
  kStageDecode = 0,
  kStageBackground,
  kStageForeground,
  kStageVoxel,
  kStageCluster,
  kStageBlobs,
  kStageGraph,
  kStageAgex,
  kStageLandmarks,
  kStageFit,
  kStageLabel,
  kStageFlow,
  kStageVote,
  kStageRefine,
  kNumStages,
};
const char* StageName(int stage);  // "decode", ..., "refine"

// The tracker's landmarks in one frame set (landmarks.csv), primaries then
// secondaries in geodesic/landmarks.h's orders. A landmark is used (a target
// of the fit), gated (a secondary ring found but dropped by the tracking gate,
// posture.max_secondary_jump_m / max_arm_secondary_jump_m), none (not found),
// or not sought (no T-pose seen yet, empty blob).
constexpr int kRecordPrimaries = 5, kRecordSecondaries = 9;
enum class LandmarkState : int8_t { kNotSought = -1, kNone = 0, kGated = 1, kUsed = 2 };
const char* LandmarkStateName(LandmarkState s);  // "", "none", "gated", "used"
using LandmarkStates = std::array<LandmarkState, kRecordPrimaries + kRecordSecondaries>;
inline LandmarkStates NotSoughtLandmarks() {
  LandmarkStates s;
  s.fill(LandmarkState::kNotSought);
  return s;
}
struct LandmarkRecord {
  LandmarkStates state = NotSoughtLandmarks();
  // A used or gated ring's centroid to the truth joint it stands for
  // (truth/joints.csv), m; NaN without truth or ring.
  std::array<double, kRecordSecondaries> secondary_truth_m;
  // A used primary: 1 when its point's truth label is its own subject's limb
  // end (Head, LHand, ...), 0 when another part or subject, -1 not known.
  std::array<int8_t, kRecordPrimaries> primary_on_truth;
  // A used hand (0 left, 1 right): 1 when its extremum lay short of the tip
  // and pulled the hand's axis (posture.hand_tip_min_fraction), 0 when it
  // pulled the tip; -1 when the hand is not used.
  std::array<int8_t, 2> hand_on_axis{-1, -1};
  LandmarkRecord() {
    secondary_truth_m.fill(std::numeric_limits<double>::quiet_NaN());
    primary_on_truth.fill(-1);
  }
};

struct SubjectRecord {
  std::string subject;     // Vicon subject name, or "track<id>"
  int subject_index = -1;  // index in the sequence's subjects, -1 unmatched
  int track = -1;
  std::string status;  // docs/RESULTS.md: not_initialised, initialised, tracked, ...
  int blob_points = 0;
  int fit_iterations = 0;
  double fit_cost = std::numeric_limits<double>::quiet_NaN();
  bool counted = false;  // errors enter joints.csv (posture present, not initialisation)
  std::array<double, kNumJoints> error_vicon_m;  // NaN: not evaluated
  std::array<double, kNumJoints> error_truth_m;
  // The posture reported (postures.csv): the model's joints in the world
  // frame (m), FORMAT.md's joint order; meaningful only with has_posture.
  bool has_posture = false;
  std::array<std::array<double, 3>, kNumJoints> joints_m{};
  // Graph statistics; -1 where not computed.
  int64_t naive_edges = -1, refined_edges = -1;
  int64_t rejected_a = -1, rejected_b = -1, rejected_c = -1;
  int64_t contact_removed = -1;  // mvs.refine.contact_fraction
  int64_t invalid_naive = -1, invalid_refined = -1, valid_naive = -1, valid_refined = -1;
  // The invalid edges by the contact they cross (geometry/body.h ContactIndex).
  ContactCounts invalid_naive_by_contact{}, invalid_refined_by_contact{};
  // MVS labelling statistics; -1 where not computed.
  int64_t label_points = -1, unambiguous = -1, tie = -1, fallback_3d = -1,
          unlabelled = -1;
  // The vote's labels against the truth labels, and per truth segment (all
  // zero without truth).
  LabelTruth vote_truth;
  SegmentTruth vote_segments;
  // The previous blob's labels, before the vote, against that blob's truth
  // (not scored without truth or previous posture).
  LabelTruth previous_truth;
  SegmentTruth previous_segments;
  // Where the vote's wrong votes came from (not scored without truth).
  VoteTruth vote_sources;
  LandmarkRecord landmarks;

  SubjectRecord() {
    error_vicon_m.fill(std::numeric_limits<double>::quiet_NaN());
    error_truth_m.fill(std::numeric_limits<double>::quiet_NaN());
  }
};

struct FrameRecord {
  int frame_set = 0;
  double time_s = 0;  // host time minus the first frame set's
  double host_time_s = 0;
  double time_spread_s = 0;
  int views = 0;
  int64_t foreground_points = 0;
  int64_t cloud_points = 0;
  int clusters = 0;
  int humans = 0;
  std::vector<SubjectRecord> subjects;
  std::array<double, kNumStages> stage_ms{};  // compute time per stage
  double total_ms = 0;
};

}  // namespace mkpose
