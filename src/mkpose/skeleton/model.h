// The kinematic and shape model of sec. 2: 15 segments of fixed lengths, 32
// degrees of freedom, one capsule (axis segment + radius) per segment.
//
// Body frame: x forward, y to the subject's left, z up; its origin is the
// Pelvis joint. The rest pose (all joint angles zero) is a T-pose with the arms
// straight out along +-y, legs straight down, feet pointing along +x.
//
// DOF layout (q[0..31]); ball joints are angle-axis vectors (3), hinges one
// angle (rad) about a fixed axis of the parent's frame:
//   0- 2 root translation: world position of the Pelvis joint (m)
//   3- 5 root rotation world_from_body (angle-axis)
//   6- 8 spine: torso relative to pelvis, about the Torso joint
//   9-11 neck: head relative to torso, about the Neck joint
//  12-14 left shoulder   15 left elbow (hinge about z)   16 left wrist (hinge about x)
//  17-19 right shoulder  20 right elbow (hinge about z)  21 right wrist (hinge about x)
//  22-24 left hip        25 left knee (hinge about y)    26 left ankle (hinge about y)
//  27-29 right hip       30 right knee (hinge about y)   31 right ankle (hinge about y)
// = 6 + 3 + 3 + 2 * (3 + 1 + 1) + 2 * (3 + 1 + 1) = 32.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "mkpose/geometry/body.h"
#include "mkpose/geometry/distance.h"

namespace mkpose {

class OptionRegistry;

enum Dof : int {
  kDofRootTx = 0,
  kDofRootRx = 3,
  kDofSpine = 6,
  kDofNeck = 9,
  kDofLShoulder = 12,
  kDofLElbow = 15,
  kDofLWrist = 16,
  kDofRShoulder = 17,
  kDofRElbow = 20,
  kDofRWrist = 21,
  kDofLHip = 22,
  kDofLKnee = 25,
  kDofLAnkle = 26,
  kDofRHip = 27,
  kDofRKnee = 30,
  kDofRAnkle = 31,
};
constexpr int kNumDof = 32;
using PostureParams = std::array<double, kNumDof>;
// Length scales the T-pose initialisation fits (sec. 2: segment lengths
// measured at initialisation): [0] thigh and shank, [1] pelvis-to-torso and
// torso-to-neck, [2] upper arm and forearm.
constexpr int kNumLengthScales = 3;
using LengthScales = std::array<double, kNumLengthScales>;

// Landmarks the fit matches (sec. 2): the five primary landmarks (surface
// extremities) then the nine secondary ones (joint centres), in the orders of
// geodesic/landmarks.h (PrimaryLandmark, SecondaryLandmark).
constexpr int kNumModelLandmarks = 14;

// Segment lengths (m) and capsule radii (m) of one subject. Terminal segments
// (head, hands, feet) are given by their tip: the capsule axis ends one radius
// short of it, so that the capsule's surface reaches the tip. Defaults: a 1.75 m
// body with the default ProportionOptions.
struct BodyDimensions {
  double ankle_height = 0.07;          // floor to ankle joint at rest
  double shank = 0.43;                 // knee - ankle
  double thigh = 0.43;                 // hip - knee
  double hip_drop = 0.05;              // Pelvis joint to hip joints, down
  double hip_half_width = 0.09;        // Pelvis joint to each hip, sideways
  double pelvis_to_torso = 0.26;       // Pelvis joint to Torso joint, up
  double torso_to_neck = 0.21;         // Torso joint to Neck joint, up
  double neck_to_head_top = 0.3;       // Neck joint to the top of the head
  double shoulder_half_width = 0.175;  // Neck axis to each shoulder joint
  double shoulder_drop = 0.035;        // Neck joint to shoulder joints, down
  double upper_arm = 0.325;
  double forearm = 0.255;
  double hand = 0.19;          // wrist to fingertip
  double foot_forward = 0.21;  // ankle to toe tip, forward
  double foot_drop = 0.055;    // ankle to toe tip, down
  // The Head joint below the top of the head, along the head's axis (m): the
  // head's centre. At least one head radius: a smaller value (0 included)
  // puts it at the head capsule's axis end, the centre of its top sphere.
  double head_centre_below_top = 0.114;
  // Capsule radius per Segment id (index 0 unused).
  std::array<double, kNumSegments + 1> radius{0,     0.095, 0.16,  0.13,  0.05, 0.04,
                                              0.035, 0.05,  0.04,  0.035, 0.07, 0.052,
                                              0.045, 0.07,  0.052, 0.045};
  // FitOptions::trunk_half_flat_m's surface radii of the flat torso and pelvis
  // (m), measured at the T-pose for the fit's half-width.
  std::array<double, 2> flat_radius{0.10, 0.09};
};

// Typical proportions of the body height H (Drillis and Contini 1966, as in
// Winter's Biomechanics, Fig. 4.1), used to scale a model to a measured height
// before the T-pose measures what it can.
struct ProportionOptions {
  double ankle_height = 0.039;   // ankle height / H
  double shank = 0.246;          // (knee 0.285 - ankle 0.039) H
  double thigh = 0.245;          // (hip 0.530 - knee 0.285) H
  double hip_drop = 0.03;        // pelvis joint above the hips
  double hip_half_width = 0.05;  // hip joint centres ~ 0.1 H apart
  // The Torso joint (where the spine bends) at 55% of the pelvis-to-neck span,
  // the neck base ~ 0.83 H.
  double pelvis_to_torso = 0.15;
  double torso_to_neck = 0.12;
  double neck_to_head_top = 0.17;
  double shoulder_half_width = 0.1;  // joint centres inside the 0.259 H biacromial width
  double shoulder_drop = 0.02;
  double upper_arm = 0.186;
  double forearm = 0.146;
  double hand = 0.108;
  double foot_forward = 0.12;  // of the 0.152 H foot, ~0.03 H is behind the ankle
  double foot_drop = 0.029;    // toe tip ~ 0.01 H above the floor
  // The Head joint, the head's centre, half the 0.130 H chin-to-crown head
  // height below the top of the head. 0: one head radius below it, the centre
  // of the head capsule's top sphere (mkpose before 2026-12-25). A head is
  // taller than it is wide or deep, so a radius (measured sideways at the
  // T-pose) puts the joint 2-3 cm above the head's centre.
  double head_centre_below_top = 0.065;
  // Capsule radii before they are measured: head, torso, pelvis, upper arm,
  // forearm, hand, thigh, shank, foot.
  double head_radius = 0.054, torso_radius = 0.09, pelvis_radius = 0.075;
  double upper_arm_radius = 0.028, forearm_radius = 0.023, hand_radius = 0.02;
  double thigh_radius = 0.04, shank_radius = 0.03, foot_radius = 0.025;
  bool Check(std::string* why) const;
  void Register(OptionRegistry* r, const std::string& prefix);
};

BodyDimensions DimensionsFromHeight(double height_m, const ProportionOptions& p);
// The dimensions with the scaled lengths multiplied out.
BodyDimensions ApplyLengthScales(const BodyDimensions& dims, const LengthScales& scales);

// What forward kinematics gives for one posture.
struct ModelPose {
  std::array<Eigen::Vector3d, kNumJoints> joints;  // FORMAT.md's 20, world, m
  // Head: head centre (head capsule's axis end); Hand: midway wrist - fingertip;
  // Foot: the ball of the foot, 2/3 of the way from the ankle to the toe tip
  // (the metatarsal heads, where a Vicon toe marker sits).
  std::array<Capsule, kNumSegments> capsules;                 // index = segment - 1
  std::array<Eigen::Vector3d, kNumModelLandmarks> landmarks;  // model points
};

ModelPose ForwardKinematics(const BodyDimensions& dims, const PostureParams& q);

// The capsules of a posture given by its 20 joint centres (as
// ModelPose::joints) instead of its parameters, with `radius` per Segment id:
// each axis between the joints ForwardKinematics puts it on, the pelvis's
// between the hips' lateral offsets from the Pelvis joint, and the head's,
// hands' and feet's ending where those joints imply (the Head joint, or
// head_axis_beyond_joint past it along the neck's line; one
// radius short of the fingertip twice as far from the wrist as the Hand
// joint, and of the toe tip 1.5 times as far from the ankle as the Foot
// joint). For ForwardKinematics' own joints these are its capsules; for
// another body's joints (mvs.label.previous_source = truth_skeleton), the
// model's shape on that skeleton.
// `head_axis_beyond_joint` (m): the head's axis goes on past the Head joint
// by this much (ForwardKinematics' own joints: HeadAxisBeyondJoint).
std::array<Capsule, kNumSegments> CapsulesFromJoints(
    const std::array<Eigen::Vector3d, kNumJoints>& joints,
    const std::array<double, kNumSegments + 1>& radius,
    double head_axis_beyond_joint = 0);
// How far ForwardKinematics' head axis ends beyond its Head joint (m): the
// joint's depth below the head's top less the head's radius, at least 0.
double HeadAxisBeyondJoint(const BodyDimensions& dims);

// The capsule (index = segment - 1) whose axis is nearest p, and that
// distance.
int NearestCapsuleAxis(const ModelPose& pose, const Eigen::Vector3d& p, double* distance);
// The distance of p to the flat segment [a, b] (FitOptions::trunk_half_flat_m):
// to the rectangle axis +- half_width * lateral, `lateral` a unit normal to
// the axis; *t and *s (optional): the nearest point's place along the axis
// (0..1) and across it (m).
double FlatSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                           const Eigen::Vector3d& b, const Eigen::Vector3d& lateral,
                           double half_width, double* t = nullptr, double* s = nullptr);
// The lateral unit of the flat torso (f = 0: the shoulders' line) or pelvis
// (f = 1: the hips' line), made normal to the segment's axis; the flat
// segment is the set of points within BodyDimensions::flat_radius[f] of its
// rectangle.
Eigen::Vector3d FlatTrunkLateral(const ModelPose& pose, int f);
// The T-pose's measure of flat_radius: per flat segment, the median distance
// to its rectangle of the points whose nearest capsule axis is the segment's
// (as the capsule radii are measured), kept between a third of the capsule's
// radius and all of it; a segment with fewer than 3 such points keeps
// `dims`'s value.
std::array<double, 2> MeasureFlatTrunkRadii(const BodyDimensions& dims,
                                            const ModelPose& pose, double half_width,
                                            const std::vector<Eigen::Vector3f>& points);

// The rest posture at a world position (Pelvis joint) facing `yaw_rad` about z.
PostureParams RestPosture(const Eigen::Vector3d& pelvis, double yaw_rad);

// Pairs of segments whose capsules the intersection term of eq. (1) considers:
// every pair except adjacent ones (they always touch at their joint), and
// except pairs that already intersect in `reference` (the T-pose at
// initialisation: such pairs, e.g. thighs and torso of a stout subject, touch
// by build, not by posture).
std::vector<std::pair<int, int>> IntersectionPairs(const BodyDimensions& dims,
                                                   const PostureParams& reference);

}  // namespace mkpose
