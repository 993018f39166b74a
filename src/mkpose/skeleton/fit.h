// Levenberg-Marquardt posture fit (sec. 2, eq. (1), Ceres [15]):
//   e(q) = sum_l |p_l - f_l(q)|^2 + sum_{i != j} c_ij(q)^2,
//   c_ij = r_i + r_j - d_ij(q) when capsules i and j intersect, else 0,
// with d_ij the distance between the capsule axes; automatic derivatives. The
// pairs of two arm segments are left out by default
// (FitOptions::intersection_between_arms).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "mkpose/skeleton/model.h"

namespace mkpose {

class OptionRegistry;

struct FitOptions {
  // Ceres Levenberg-Marquardt stopping rules (Ceres' defaults but fewer
  // iterations: the fit starts from the previous posture).
  int max_iterations = 50;
  double function_tolerance = 1e-6;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  // Weights of eq. (1)'s terms (the paper's: 1 each).
  double primary_weight = 1.0;
  double secondary_weight = 1.0;
  double intersection_weight = 1.0;
  // Eq. (1)'s intersection term between two arm segments (a left and a right
  // upper arm, forearm or hand). true: the paper, every non-adjacent pair.
  // false (mkpose's default): those pairs are left out, and the term keeps
  // the arms out of the trunk and the legs only. The capsules are fatter than
  // the limbs where they touch (median radii; a hand or a forearm is flat),
  // so crossed arms resting on each other intersect as capsules, and eq. (1)
  // pushes them apart off their landmarks, 3 cm at each hand in
  // Fit.CrossedArmsRestingOnEachOtherKeepTheirLandmarks. Synthetic arms_cross
  // (3 s, seeds 1-72; docs/EXPERIMENTS.md, "The arms' intersection pairs"):
  // invalid edges kept 15.0% -> 13.3% (fewer on 45 seeds, more on 27), both
  // hands' truth medians better (p < 0.005), the all-joint median 24.0 ->
  // 23.3 mm (better on 55 seeds, worse on 16); every other scenario
  // byte-identical (no arm touches the other).
  bool intersection_between_arms = false;
  // Beyond eq. (1): a weak pull of every joint angle (not the root position)
  // toward the start posture, rad^-1 per unit of landmark metres. It fixes the
  // directions no landmark observes (spine and head twist, wrist roll, pelvis
  // tilt against hip angles) so they do not drift; 0 gives the paper's cost.
  double temporal_weight = 0.02;
  // Beyond eq. (1): a pull of the spine (torso relative to pelvis) toward
  // straight. Between the neck and the knees sec. 2 has no landmark, so
  // "pelvis forward, torso leaning back" costs the landmarks almost nothing;
  // a real bend (0.5 rad) moves the neck by ~0.2 m and still wins. 0 = paper.
  double spine_straight_weight = 0.1;
  // Beyond eq. (1): a further pull of the trunk's rotation (the root rotation
  // and the spine, 6 angles) toward the start posture, rad^-1 per unit of
  // landmark metres, on top of temporal_weight. A capsule torso is round
  // about its axis and no landmark lies between the neck and the knees, so
  // the trunk's turn is observed only through the limbs, and one elbow ring
  // off turns it: on synthetic hand_on_hip the kept resting arm turns it by
  // about 33 degrees (docs/EXPERIMENTS.md, "The trunk under hand_on_hip's
  // resting hand"). At 0.3 the shoulders' truth medians are better on nearly
  // every seed of hand_on_hip, arms_cross and tpose, but the resting hand's
  // median is worse on 21 of 24 hand_on_hip seeds and issue 6's edge figures
  // are within chance (the table: README, "Fitting the blob's surface"). Off
  // by default: the hand in contact is what the MVS is for. 0 = off.
  double trunk_temporal_weight = 0.0;
  // Beyond eq. (1): how much of a bent elbow's ring pull along its arm is
  // kept. The elbow ring's residual is (n - ring) + share * (elbow - n), n
  // the nearest point of its arm's axes (upper arm or forearm): 1 pulls the
  // elbow joint onto the ring (the paper), 0 only the arm. At a bent elbow
  // the geodesic cuts the inside of the bend and the ring lands a few
  // centimetres up the upper arm (docs/EXPERIMENTS.md, "The trunk under
  // hand_on_hip's resting hand"); pulling the elbow onto it turns the trunk.
  // On the arm, the ring still tells which way the elbow points; where along
  // the arm it is, the hand's landmark and the lengths decide. The T-pose
  // initialisation uses 1 (its rings split the arms' lengths). Measured at 0
  // (README, "Fitting the blob's surface"): the trunk and the all-joint
  // error better on nearly every seed, but the resting hand of hand_on_hip
  // no better, so not the default.
  double elbow_ring_along_share = 1.0;
  // Beyond eq. (1): the weight of a bent elbow's ring, times secondary_weight
  // (1 = paper). The same inside-the-bend cut puts the ring of an elbow bent
  // at a contact up its upper arm, a median 9 cm from the true elbow on
  // synthetic arms_cross's right arm; at the paper's weight the fit turns
  // the trunk to carry the shoulder away from it (arms_cross seed 2, frame
  // set 72: the trunk turned about 30 degrees, the shoulders 8 and 10 cm off,
  // the hips and the legs with them). A lighter ring still tells where the
  // arm points. Measured at 0.3 against 1 (3 s synthetic sequences, `mkpose
  // run --threads 1`, seeds better / worse; README, "Fitting the blob's
  // surface"): arms_cross (seeds 1-72, then 73-144, not used to choose it)
  // the all-joint truth median better on 55 / 11 and 59 / 10 seeds, the
  // shoulders, hips and feet better, 13.3 -> 11.4% and 13.7 -> 11.2% of the
  // invalid edges kept (43 / 29 on each set, p = 0.02 over both; 8 -> 1 and
  // 4 -> 1 seeds above 20%); hand_on_hip (1-24) the all-joint median better
  // on 20 / 2 and the shoulders 59.8 / 51.1 -> 44.4 / 38.6 mm, its resting
  // hand and its edges within chance; tpose byte-identical.
  double bent_elbow_ring_weight = 0.3;
  // ... elbow_ring_along_share and bent_elbow_ring_weight only for the elbows
  // bent more than this (rad) in the start posture: a straight arm's ring is
  // where its elbow is (with 0, tpose's hands are 1 mm worse; with 0.5, its
  // tables are the same to the byte).
  double elbow_ring_min_bend_rad = 0.5;
  // The defaults of the wrist pull and of the surface term (surface_weight,
  // surface_rule, surface_labels), with mvs.refine.contact_fraction 0.08, are
  // the fit that brings issue 6's figure under 20% on the synthetic
  // arms_cross (3 s, seeds 1-72, `mkpose run --threads 1`, sign tests against
  // eq. (1) with its two small pulls alone, README "Fitting the blob's
  // surface"): 21.7% -> 17.3% of the naive graph's invalid edges kept (mean;
  // 31 -> 18 seeds above 20%), every seed keeping at least 95.3% of the valid
  // ones, the all-joint truth p90 185 -> 68 mm; hand_on_hip (seeds 1-24)
  // 8.0% -> 7.8%, all-joint truth p90 72 -> 67 mm, but the resting hand's
  // p90 58 -> 67 mm (worse on 16 of 24 seeds: the pull straightens its bent
  // wrist). wrist_straight_weight 0, surface_weight 0 give eq. (1) with the
  // temporal and spine pulls, as before 2026-12-24.
  //
  // Beyond eq. (1): a pull of each wrist (its one flexion angle) toward
  // straight. Where a forearm lies on another limb the wrist and elbow rings
  // are lost or gated for many frame sets, and the hand's tip alone lets the
  // model fold the hand about it, so the forearm's far end strays (synthetic
  // arms_cross seed 4 with the surface term: the fitted left wrist 10-17 cm off
  // while the hand's tip is within 4-9 cm). At 1 a wrist bent 0.1 rad costs
  // what a landmark 10 cm off does. The synthetic bodies do bend their wrists
  // (arms_cross turns each hand across the other arm), so there the pull works
  // against the truth; measured in docs/EXPERIMENTS.md ("Fitting the blob's
  // surface"). With surface_weight 2 it costs the resting wrist of hand_on_hip
  // (p90 60 -> 87 mm at 0.5), and it loses the right hand in PostureTracker's
  // occlusion test (48 cm off at the end, 4 cm without the pull; since
  // posture.lost_min_geodesic_ratio, 1 cm). 0 = paper.
  double wrist_straight_weight = 0.5;
  // The wrist pull only where the fit has no wrist landmark (its ring lost or
  // gated): a found wrist ring with the hand's tip fixes the wrist's angle, so
  // the pull there only works against a bent wrist (the resting hand of
  // hand_on_hip); without the ring the hand folds about its tip, which is what
  // the pull is for. false: the pull on both wrists always. Measured with
  // surface_weight 2 (`surface`), the pull at 0.5 and contact_fraction 0.07
  // (arms_cross seeds 1-72, 3 s): 20.4% of the naive graph's invalid edges kept
  // instead of 16.9% with the pull everywhere, so the pull's gain there is not
  // only where the ring is lost (docs/EXPERIMENTS.md).
  bool wrist_straight_without_ring_only = false;
  // Beyond eq. (1): the blob's surface. Eq. (1) sees the body only through its
  // 14 landmarks, and between the neck and the knees there is none, so the
  // trunk can twist and slide under the limbs at little cost. Each of
  // surface_samples blob points (every n/surface_samples-th) outside every
  // capsule pulls the surface of one capsule (surface_rule: the one whose
  // axis, or whose surface, is nearest): residual
  // surface_weight * (axis distance - radius) / sqrt(surface_samples), so the
  // term is the weight squared times the mean squared gap, whatever the sample
  // count. The tracker passes the blob to its tracking fits only (not to the
  // T-pose initialisation, whose radii are measured after it); 0 = paper.
  // Measured in docs/EXPERIMENTS.md ("Fitting the blob's surface"): 10 with
  // landmark_loss_m 0.1 halves the all-joint p90 error on the contact
  // scenarios, but the naive graph then does as well as the MVS on
  // arms_cross, and the resting hand of hand_on_hip does worse.
  double surface_weight = 2.0;
  int surface_samples = 300;
  // Which capsule a sample outside every capsule pulls. "axis": the one with
  // the nearest axis, so a hand on the fat pelvis keeps its own points; but
  // then the chest's points beside a forearm lying on it pull the thin forearm
  // into the chest. "surface": the one with the nearest surface (axis distance
  // minus radius), so each sample's residual is the signed distance to the
  // union of the capsules (the default). Synthetic, 3 s, surface_weight 10 with
  // landmark_loss_m 0.1, `mkpose compare` of the two rules
  // (docs/EXPERIMENTS.md, "Fitting the blob's surface"): arms_cross (seeds
  // 1-48) all-joint truth p90 83 -> 60 mm, better on 38 seeds, worse on 2;
  // hand_on_hip (seeds 1-24) 58 -> 55 mm, but the resting arm's elbow p90 66 ->
  // 103 mm.
  std::string surface_rule = "surface";
  // Beyond eq. (1) and the paper's capsules: the surface term's torso and
  // pelvis are flat, each the set of points within
  // BodyDimensions::flat_radius of a rectangle of this half-width (m) spanned
  // by the capsule's axis and the line of its shoulders (hips), so that the
  // blob's chest and back observe the trunk's turn, which a capsule round
  // about its axis does not. The landmarks, the intersection term and the
  // MVS's labels keep the capsules. The tracker measures flat_radius at the
  // T-pose (MeasureFlatTrunkRadii). Measured at 0.08 (README, "Fitting the
  // blob's surface"): hand_on_hip's shoulders a few millimetres better, the
  // rest within chance. 0 = the capsules.
  double trunk_half_flat_m = 0.0;
  // Beyond eq. (1) and sec. 2.1 (whose labels trim the graph only): with the
  // surface term on and the MVS running, a sample the MVS labelled with one of
  // the blob's own segments pulls that segment's capsule onto it unless it lies
  // inside it, whatever other capsule contains it (a left forearm point inside
  // the right upper arm's capsule still pulls the left forearm); unlabelled
  // samples follow surface_rule. Synthetic arms_cross, 3 s, surface_weight 2
  // with the "surface" rule and mvs.refine.contact_fraction 0.08
  // (docs/EXPERIMENTS.md, "The setting to use for the posture"): all-joint
  // truth p90 101 -> 72 mm on seeds 1-48 (better on 22, worse on 8), 105 -> 81
  // mm on seeds 49-72, both elbows' p90 better (p < 0.02), the edge figures the
  // same.
  bool surface_labels = true;
  // Beyond eq. (1): a Cauchy loss on each landmark's residual, with this
  // scale (m): a landmark this far off costs log 2 times its square, one
  // 0.35 m off (a head extremum on the chest) about a fifth of its square, and
  // pulls with a twelfth of the force, so that the surface term can outvote
  // it. 0 = the paper's squares.
  double landmark_loss_m = 0.0;
  // Beyond eq. (1): the head's extremum pulls the nearest point of the head's
  // sphere (the head capsule's top: its axis end, its radius) instead of the
  // head's top. The extremum is the head's point geodesically farthest from
  // the rest of the body, which need not be the crown: when the refined graph
  // lengthens the paths up the front of the trunk (crossed forearms cover the
  // chest, their edges to it trimmed) it moves to the front of the head
  // (synthetic arms_cross seed 1, 4 s, frame set 87: 8 cm ahead of the
  // crown), and pulling the top onto it tilts the head forward (the head 6 cm
  // off there, 3 cm with the naive graph). On the sphere such a point puts
  // the head's centre a radius behind it; an extremum on the head's axis
  // pulls as before. Measured against false (3 s synthetic sequences, `mkpose
  // run --threads 1`, means of each seed's truth median, seeds better /
  // worse, the Head joint then at the capsule's axis end; README, "The
  // head's extremum on its sphere"): the head 34.9 ->
  // 28.9 mm on arms_cross seeds 1-72 (72 / 0), 34.7 -> 27.9 on seeds 73-144
  // (72 / 0), 38.7 -> 30.5 on hand_on_hip (24 / 0), 36.7 -> 29.3 on tpose
  // (6 / 0), and on wave, turn, tool and two_workers; the neck 0.3 mm worse,
  // the feet 0.1 mm worse; the edge figures within chance. false = paper.
  bool head_on_sphere = true;
  // With head_on_sphere: the sphere centred at the Head joint (the head's
  // centre, ProportionOptions::head_centre_below_top below its top, 11.4 cm
  // at 1.75 m) with that distance as its radius, instead of the head
  // capsule's top sphere (its axis end, the capsule's radius: the median
  // sideways distance of the head's points, 8-9 cm). The extremum lies on the
  // top of the head but seldom at the crown (synthetic tpose seed 1, frame
  // set 40: 3.9 cm behind and 2.3 cm beside the axis, 12.0 cm from the truth
  // Head joint), and the top of a head is about half its height from its
  // centre all round, farther than the capsule's sphere reaches there: that
  // sphere is drawn toward the extremum (the fitted head 1.5 cm behind the
  // truth's at that frame set, 1.1 cm about the centre). The crown lies on
  // both. Measured against false (3 s synthetic sequences, `mkpose run
  // --threads 1`, means of each seed's truth median, seeds better / worse;
  // README, "The head's sphere about its centre"): the head 19.5 -> 18.1 mm
  // on arms_cross seeds 1-60 (57 / 3), 22.0 -> 20.2 on hand_on_hip 1-48
  // (47 / 1), 17.5 -> 15.5 on tpose 1-6 (6 / 0), better or the same on
  // wave, turn, tool and two_workers, with the naive graph too; all joints
  // 0.1 mm better (38 / 11, 31 / 6), the neck 0-0.2 mm worse (16 / 28, 18 /
  // 24), the edge figures within chance.
  bool head_sphere_at_centre = true;
  // Beyond eq. (1) and sec. 2.1 (whose labels trim the graph only): with the
  // MVS's labels of the blob, a pull of the Head joint onto the centroid of
  // the points labelled head, across the head's axis (the component along it
  // is left to the extremum and the neck's ring: the labelled points reach
  // down the neck and the chin is hidden, so the centroid lies 1.5-2 cm below
  // the head's centre). Per unit of landmark metres. The head's extremum is
  // one point whose place on the head the graph decides (on the face where
  // the refined graph lengthens the paths up the chest, synthetic arms_cross
  // seed 1, 4 s: the fitted head 3-4 cm ahead of the truth's in the hold);
  // the head's points are all round it where the views are (the paper's four
  // Kinects stand around the cell; from one side only the centroid is pulled
  // toward the cameras). Measured at 1 against 0 (3 s synthetic sequences,
  // `mkpose run --threads 1`, means of each seed's truth median, seeds better
  // / worse; README, "The points labelled head"): the head 18.0 -> 10.4 mm
  // on arms_cross seeds 1-48 (48 / 0), 20.2 -> 10.7 on hand_on_hip 1-48 (48 /
  // 0), 15.4 -> 8.4 on tpose 1-6 (6 / 0); the all-joint median 0.2-0.7 mm
  // better (44 / 1, 47 / 0, 6 / 0); the feet 0.1-0.2 mm worse; the edge
  // figures within chance. Without the MVS (no labels) the term is absent.
  // 0 = paper.
  double head_centroid_weight = 1.0;
  // head_centroid_weight's term only with at least this many points labelled
  // head (fewer: the head is mostly hidden, and its centroid is that of what
  // shows).
  int head_centroid_min_points = 10;
  // Beyond eq. (1): a foot's extremum pulls the point of the foot capsule's
  // toe sphere (its axis end, its radius) this angle from the foot's axis
  // toward the foot's top (at right angles to the foot, toward the shank),
  // instead of the toe tip. The sole is hidden against the floor and the
  // floor's band is background, so the visible foot ends at the top front of
  // the toes: the extremum lies 5-8 cm above the floor where the model's
  // toe tip is 1.7 cm (synthetic tpose seed 1, frame set 40), and pulled
  // onto the tip it lifts the foot's front (the Foot joint 3.6-5.4 cm above
  // the truth's). 90 puts the foot lowest but pulls the ankle forward (the
  // extremum is ahead of the sphere's top). Against 0 (README, "The toe's
  // extremum on the toe sphere"): the feet 17 mm better on every seed of
  // arms_cross, hand_on_hip and tpose, the hips and pelvis 0.1-0.3 mm
  // worse; 60 and 90 in docs/EXPERIMENTS.md. 0 = paper (the toe tip).
  double toe_angle_deg = 45;
  // Elbows and knees bend one way only (with 0.15 rad of hyperextension).
  bool joint_limits = false;
  // Length-scale fit (initialisation): the prior pulling each scale to 1,
  // per unit of landmark metres (a 5% scale costs like 1.5 cm off a landmark),
  // and the scales' bounds.
  double length_prior_weight = 0.3;
  double min_length_scale = 0.8;
  double max_length_scale = 1.25;
  bool Check(std::string* why) const;
  void Register(OptionRegistry* r, const std::string& prefix);
};

// The landmark fit: eq. (1), every intersection pair included, every ring
// at its weight and the head's top on its extremum, with its temporal and
// spine pulls, without the wrist pull, the surface term and the head's
// centroid (FitOptions' defaults before 2026-12-24).
// The tests of the landmark fit's own properties and the benchmarks that
// keep its figures comparable start from it.
FitOptions LandmarkFitOptions();

// Target positions of the 14 model landmarks (model.h order: head top, hand
// tips, toe tips, then neck, wrists, elbows, ankles, knees); invalid ones are
// left out of the cost.
struct LandmarkTargets {
  std::array<Eigen::Vector3d, kNumModelLandmarks> position;
  std::array<bool, kNumModelLandmarks> valid{};
  // Per hand (0 left, 1 right): its primary target is a point of the hand,
  // not its tip (PostureTrackerOptions::hand_tip_min_fraction), so it pulls
  // the nearest point of the model's wrist-to-tip segment instead of the tip.
  std::array<bool, 2> hand_on_axis{};
};

// The pairs of `pairs` that eq. (1)'s intersection term sums under `options`
// (FitOptions::intersection_between_arms).
std::vector<std::pair<int, int>> IntersectionTermPairs(
    const std::vector<std::pair<int, int>>& pairs, const FitOptions& options);

// How a fit ended (pessimistic until the solver ran, as ceres::Solver::Summary).
struct FitSummary {
  enum class Termination { kConverged, kNoConvergence, kFailure };
  Termination termination = Termination::kFailure;
  std::string message = "FitPosture was not called.";
  int iterations = 0;
  double initial_cost = 0;  // eq. (1) / 2, Ceres' convention
  double final_cost = 0;
  int num_landmarks = 0;           // valid targets used
  int num_pairs = 0;               // capsule pairs considered
  int num_intersecting_pairs = 0;  // at the solution
  bool usable() const { return termination != Termination::kFailure; }
  std::string BriefReport() const;
};
const char* TerminationName(FitSummary::Termination t);

// Fits `q` in place, starting from its value. With `scales` (the T-pose
// initialisation), the length scales are fitted too, starting from their value.
// `surface` (the blob's points) feeds FitOptions::surface_weight's term;
// without it, or at weight 0, that term is absent. `surface_labels` (one per
// surface point, LabelOf() values; std::invalid_argument otherwise): the
// labels FitOptions::surface_labels uses when on.
FitSummary FitPosture(const BodyDimensions& dims,
                      const std::vector<std::pair<int, int>>& pairs,
                      const LandmarkTargets& targets, const FitOptions& options,
                      PostureParams* q, LengthScales* scales = nullptr,
                      const std::vector<Eigen::Vector3f>* surface = nullptr,
                      const std::vector<int>* surface_labels = nullptr);

// The residuals of the fit at q (double), for tests and diagnostics: 3 per
// valid landmark, one per pair, then the temporal term against `start`, the
// trunk's temporal term, the straight-spine term, the straight-wrist term,
// the head's centroid term (3, with labels) and the surface term's samples of
// `surface`.
std::vector<double> FitResiduals(const BodyDimensions& dims,
                                 const std::vector<std::pair<int, int>>& pairs,
                                 const LandmarkTargets& targets,
                                 const FitOptions& options, const PostureParams& start,
                                 const PostureParams& q,
                                 const std::vector<Eigen::Vector3f>* surface = nullptr,
                                 const std::vector<int>* surface_labels = nullptr);

}  // namespace mkpose
