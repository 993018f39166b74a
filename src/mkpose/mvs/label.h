// Labelling the previous blob with the previous posture's shape model
// (sec. 2.1): each point gets the segment of the capsule that contains it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mkpose/geometry/body.h"
#include "mkpose/geometry/distance.h"

namespace mkpose {

class OptionRegistry;

// One subject's fitted shape model: its capsules (Capsule::segment 1..15) and
// its subject index (sequence.yml's order), so labels are LabelOf(subject, segment).
struct SubjectCapsules {
  int subject = 0;
  std::vector<Capsule> capsules;
};

struct LabelOptions {
  // Grows every capsule's radius by this much when testing containment. sec. 2.1
  // uses the shape model as it is ("some points may remain unlabelled because the
  // shape model is a coarse approximation"), hence 0.
  double capsule_margin_m = 0.0;
  // Grows every capsule's radius by this factor too (after the margin is
  // added). The fitted radii are the median distance of the points nearest each
  // axis, so at 1 (the shape model as it is) 54% of the previous blob stayed
  // unlabelled and the vote gave those regions the label of the nearest
  // labelled part in the image (synthetic hand_on_hip at contact onset: the
  // hip's front labelled LHand, a spur that became the hand extremum). 1.5
  // with "relative" below and the vote gates (vote.h) on: invalid edges kept
  // 81.7% -> 72.4% (hand_on_hip), 71.1% -> 60.7% (arms_cross); 1.3 and 1.8 did
  // not help (sensitive), so the default stays the paper's shape model.
  double capsule_scale = 1.0;
  // "axis": among the capsules containing a point the one with the nearest axis
  // (sec. 2.1's "closest segment"); "relative": the least axis distance /
  // grown radius, so a thin hand capsule does not take the surface of the
  // thick thigh it touches. "hips_relative": the nearest axis, but where that
  // is the pelvis's or a thigh's, the one of the subject's pelvis and thighs
  // that holds the point deepest (the least axis distance / radius), so the
  // thighs do not take the side of the fat pelvis capsule where a hand rests.
  // Against "axis" (synthetic, mkpose run --threads 1, before
  // posture.fit.head_sphere_at_centre; invalid edges kept, means, seeds
  // fewer / more): hand_on_hip 3 s (seeds 1-48) 7.43% -> 6.98%
  // (21 / 16; seed 3 20.8% -> 3.4%), 4 s (1-37) 9.97% -> 9.54% (21 / 11; two
  // seeds above 20% either way), arms_cross 3 s (1-48) 10.23% -> 10.25%; the
  // resting arm's elbow worse at 3 s (16 / 25), better at 4 s (21 / 12); no
  // contact (tpose, wave, turn, tool, two_workers): all-joint medians within
  // 0.2 mm. Within chance on the seeds it was not tried on first
  // (docs/EXPERIMENTS.md, "The pelvis and the thighs by depth"), so off.
  std::string contested = "axis";
  // The previous blob is the blob the MVS labelled one frame set earlier, so
  // each of its points also has the label the vote gave it then (sec. 2.1 is
  // silent on using it). "off": the shape model only, as sec. 2.1 has it.
  // "fill": a point inside no capsule takes its previous MVS label instead of
  // staying unlabelled (the fitted radii are median distances, so about half
  // of the blob is outside every capsule and the vote then gives those regions
  // the label of the nearest labelled part in the image, across a contact).
  // "fill_and_keep" (default): also a point whose capsule label is neither the
  // same nor an adjacent segment of its previous MVS label keeps the MVS label:
  // near a contact the touching limb's capsule, a few cm off with a fitted
  // posture, swallows the touched part's surface (and the fat pelvis capsule
  // the palm), while the labels carried along by the flow from before the
  // contact still separate them; between adjacent segments the capsules
  // correct the labels, so the labelling cannot drift along a limb. Measured on
  // synthetic hand_on_hip / arms_cross (3 s, seeds 1-3) with
  // max_depth_difference_m 0.05: invalid edges kept 84-87% -> 48-64%
  // (hand_on_hip), 76-83% -> 62-71% (arms_cross), valid edges kept 97.9-98.6%
  // -> 98.5-99.5%; "fill" alone: 71% on hand_on_hip seed 1.
  std::string previous_votes = "fill_and_keep";
  // fill_and_keep at a hand (mkpose's addition): a carried label of an arm
  // segment (upper arm, forearm or hand) on a point that a hand's capsule
  // labels is kept only when the point lies within this distance of the
  // carried segment's own capsule (surface distance, m; negative: always
  // kept, the rule above). At a true contact the point is on its own limb's
  // surface, which the limb's capsule reaches within a couple of centimetres;
  // a carried arm label farther away came over a contact by a wrong vote, and
  // without this it stays there for good: on arms_cross seed 4 the left hand
  // resting on the right upper arm kept the RUpperArm label for the whole
  // hold while the fitted hand was 3 cm from the truth. Synthetic arms_cross
  // (3 s, seeds 1-48): invalid edges kept 27.0% -> 20.8% (fewer on 29 seeds,
  // more on 10), both hands within 20 cm at p90 on 21 seeds instead of 11;
  // hand_on_hip unchanged. Not against the trunk's and legs' capsules
  // (carried arm labels against any capsule: hand_on_hip 8.0% -> 12.8%,
  // arms_cross 28.8%), nor for every carried label against a hand's capsule
  // (hand_on_hip 10.6%, the resting hand's p90 5.8 -> 7.7 cm): the pelvis's
  // and the thighs' capsules are too coarse for their surface to be within
  // 2 cm.
  double hand_keep_margin_m = 0.02;
  // Where the previous blob's labels come from. "posture" (sec. 2.1): the
  // previous posture's shape model, as above. "truth": the previous blob's
  // truth labels (synthetic sequences with truth/ label images only), a
  // diagnostic that takes the fitted posture out of the feedback loop and
  // measures the voting and the refinement alone: what they can do given
  // right labels one frame set earlier. "truth_at_contacts": the posture's
  // labels, except at the previous blob's self-contact points (the ends of
  // its naive graph's invalid edges, FORMAT.md), which get their truth
  // labels; "truth_outside_contacts": the converse. Diagnostics too: they
  // split the gap between "posture" and "truth" into what the contact points'
  // labels cost (about 5% of a blob's points) and what the rest costs.
  // "truth_skeleton": sec. 2.1's labelling as in "posture", but with the
  // shape model put on the truth joint centres (truth/joints.csv) instead of
  // the fitted posture (skeleton/model.h CapsulesFromJoints, the fitted
  // radii): a diagnostic that splits the gap into what the fit's errors cost
  // and what the capsule shape model itself does.
  std::string previous_source = "posture";
  // With previous_source = truth_skeleton only (a diagnostic, like it): the
  // truth joints are displaced before the capsules are put on them, to
  // measure how exact a posture must be for the vote and the refinement to
  // work, and what kind of error hurts them. skeleton_offset_m: each joint
  // gets one fixed random offset for the whole run, N(0, sigma^2) per axis (a
  // posture wrong by the same amount in every frame set); skeleton_jitter_m:
  // a fresh one in every frame set (a posture that shakes). Both may be set;
  // the displacements add. Drawn from skeleton_noise_seed, the track and the
  // joint (and the frame set, for the jitter): the same in every run and
  // whatever the thread count. skeleton_noise_joints: the joints displaced,
  // FORMAT.md's names or the groups all, trunk (Head, Neck, Torso, Pelvis),
  // arms (shoulders to hands) and legs (hips to feet), joined by '+'
  // ("arms+Head"; '+', so that a sweep's comma-separated grid can vary it).
  double skeleton_offset_m = 0.0;
  double skeleton_jitter_m = 0.0;
  int skeleton_noise_seed = 1;
  std::string skeleton_noise_joints = "all";
  // Which of the vote's labels previous_votes carries to the next frame set.
  // "all": every label the vote gave. "confident" (default): only those it
  // was sure of (mvs/vote.h ConfidentLabels: no tie, no 3D fallback, no
  // camera voting for a segment neither the same nor adjacent). With "all" a
  // hand point at the contact that the majority gave to the pelvis kept that
  // label frame set after frame set through fill / fill_and_keep, even where
  // the hand's capsule contained it, and the errors piled up until the fit
  // followed them. Synthetic hand_on_hip / arms_cross (3 s, seeds 1-3):
  // invalid edges kept 58.6-63.0% -> 48.4-49.5% (hand_on_hip), 59.8-75.9% ->
  // 55.4-73.3% (arms_cross), every sequence lower; valid edges kept >= 98.3%;
  // extremity medians within 0.5 mm of "all" and below the naive graph's.
  std::string carried_votes = "confident";
  // mkpose's addition to sec. 2.1: each hand's capsule is lengthened past its
  // fingertip end by this much (m) in the shape model the MVS puts on the
  // previous posture (the labelling above and the vote's closest-segment
  // fallback; the fit's own capsules are not changed). Why: a hand resting on
  // the body is a ratchet. Its extremum is the farthest point labelled as the
  // hand, the fit puts the model's fingertip there, and the next labelling
  // gives the hand only what the model's capsule contains, while the fingertips
  // beyond it, against the pelvis or the other arm, take the touched part's
  // label and stay with it (fill_and_keep). So the hand's labels, its
  // extremum and the fitted hand can only recede up the arm, never come back:
  // on synthetic hand_on_hip (4 s, seed 1) the hand's labels crept 3 -> 10 cm
  // up the forearm through the hold. A few centimetres past the tip let the
  // labels follow the hand's surface where it goes on, and they end where the
  // hand ends. 0: the paper's shape model. Applied to whatever capsules
  // previous_source gives (truth_skeleton's too). Synthetic, 3 s, against 0:
  // invalid edges kept on arms_cross (seeds 1-72) 11.1% -> 10.4%, seeds above
  // 20% 3 -> 0 (seeds 73-144: 1 -> 0), hand_on_hip (1-24) 8.8% -> 8.0%; that
  // 4 s sequence 27.4% -> 11.3%; the joints within chance at 3 s, but on 4 s
  // hand_on_hip seeds 14-37 the head's and the all-joint medians 0.2-0.3 mm
  // worse (beyond chance; README, "The hands' capsules a little longer for
  // the labels"); no change without a contact.
  double hand_tip_extension_m = 0.02;
  void Register(OptionRegistry* registry, const std::string& prefix);
  bool Check(std::string* why) const;
};

struct LabelStats {
  int points = 0;
  int labelled = 0;    // inside at least one capsule
  int contested = 0;   // inside several capsules ("we choose the closest segment")
  int unlabelled = 0;  // inside none and no previous MVS label: label 0
  // Labels taken from the previous MVS labels (LabelOptions::previous_votes):
  int filled = 0;  // inside no capsule
  int kept = 0;    // the capsule's label was incompatible with the MVS label
  // Carried arm labels that a hand's capsule took back (hand_keep_margin_m).
  int released = 0;
};

// The distance used wherever the paper says "closest segment": first the distance
// to the capsule's surface clamped at 0 (0 inside), then the distance to its
// axis, so that among capsules that contain a point the one whose axis is
// nearest wins. Compared lexicographically.
struct SegmentDistance {
  double surface_m = 0;  // max(0, axis distance - radius)
  double axis_m = 0;
  bool operator<(const SegmentDistance& o) const {
    return surface_m != o.surface_m ? surface_m < o.surface_m : axis_m < o.axis_m;
  }
};

// sec. 2.1: label of the capsule containing p, the one with the nearest axis
// when several do (ties: the lower label); 0 when none does. `previous_votes`
// (optional: empty, or one LabelOf() value per point, 0 none) are the labels
// the MVS gave these points one frame set earlier, used as
// LabelOptions::previous_votes says. `stats.labelled` counts the capsule labels.
std::vector<int> LabelPreviousPoints(const std::vector<Eigen::Vector3f>& points,
                                     const std::vector<SubjectCapsules>& posture,
                                     const LabelOptions& options,
                                     LabelStats* stats = nullptr,
                                     const std::vector<int>& previous_votes = {});

// LabelOptions::hand_tip_extension_m: each hand capsule (LHand, RHand) of
// `posture` has its axis lengthened by `extension_m` past its fingertip end
// (Capsule::b; the wrist is a), in place. Nothing else changes; nothing at 0
// or for a capsule of zero length.
void LengthenHands(double extension_m, std::vector<SubjectCapsules>* posture);

// LabelOptions::previous_source = truth_at_contacts (`at_contacts`) or
// truth_outside_contacts: `labels` with each point's truth label where
// contact[i] is set (at_contacts), or where it is not. The three vectors are
// one entry per point (std::invalid_argument otherwise).
std::vector<int> SubstituteTruthLabels(std::vector<int> labels,
                                       const std::vector<int>& truth,
                                       const std::vector<uint8_t>& contact,
                                       bool at_contacts);

// LabelOptions::previous_source = truth_skeleton: `joints` (one subject's,
// FORMAT.md order) displaced as options.skeleton_offset_m, skeleton_jitter_m,
// skeleton_noise_seed and skeleton_noise_joints say, for `track` at
// `frame_set` (the frame set whose truth the joints are). Unchanged when both
// sigmas are 0. Throws OptionError on bad options (LabelOptions::Check).
std::array<Eigen::Vector3d, kNumJoints> PerturbSkeleton(
    const std::array<Eigen::Vector3d, kNumJoints>& joints, const LabelOptions& options,
    int track, int64_t frame_set);

// The closest segment in 3D (sec. 2.1's tie-break and no-vote fallback) among
// the labels in `candidates` (empty: among all), as a LabelOf() value; 0 when
// there is no candidate capsule. `distance` (optional) gets its distance.
int ClosestSegment(const Eigen::Vector3f& p, const std::vector<SubjectCapsules>& posture,
                   const std::vector<int>& candidates = {},
                   SegmentDistance* distance = nullptr);

}  // namespace mkpose
