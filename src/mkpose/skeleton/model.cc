#include "mkpose/skeleton/model.h"

#include <algorithm>
#include <limits>

#include "mkpose/skeleton/kinematics_impl.h"
#include "mkpose/util/check.h"
#include "mkpose/util/options.h"

namespace mkpose {

bool ProportionOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION_GT(ankle_height, 0.0);
  MKPOSE_CHECK_OPTION_GT(shank, 0.0);
  MKPOSE_CHECK_OPTION_GT(thigh, 0.0);
  MKPOSE_CHECK_OPTION_GE(hip_drop, 0.0);
  MKPOSE_CHECK_OPTION_GT(hip_half_width, 0.0);
  MKPOSE_CHECK_OPTION_GT(pelvis_to_torso, 0.0);
  MKPOSE_CHECK_OPTION_GT(torso_to_neck, 0.0);
  MKPOSE_CHECK_OPTION_GT(neck_to_head_top, head_radius);
  MKPOSE_CHECK_OPTION(
      head_centre_below_top >= 0 && head_centre_below_top < neck_to_head_top,
      head_centre_below_top, "in [0, neck_to_head_top)");
  MKPOSE_CHECK_OPTION_GT(shoulder_half_width, 0.0);
  MKPOSE_CHECK_OPTION_GE(shoulder_drop, 0.0);
  MKPOSE_CHECK_OPTION_GT(upper_arm, 0.0);
  MKPOSE_CHECK_OPTION_GT(forearm, 0.0);
  MKPOSE_CHECK_OPTION_GT(hand, hand_radius);
  MKPOSE_CHECK_OPTION_GT(foot_forward, foot_radius);
  MKPOSE_CHECK_OPTION_GE(foot_drop, 0.0);
  MKPOSE_CHECK_OPTION_GT(head_radius, 0.0);
  MKPOSE_CHECK_OPTION_GT(torso_radius, 0.0);
  MKPOSE_CHECK_OPTION_GT(pelvis_radius, 0.0);
  MKPOSE_CHECK_OPTION_GT(upper_arm_radius, 0.0);
  MKPOSE_CHECK_OPTION_GT(forearm_radius, 0.0);
  MKPOSE_CHECK_OPTION_GT(hand_radius, 0.0);
  MKPOSE_CHECK_OPTION_GT(thigh_radius, 0.0);
  MKPOSE_CHECK_OPTION_GT(shank_radius, 0.0);
  MKPOSE_CHECK_OPTION_GT(foot_radius, 0.0);
  return true;
}

void ProportionOptions::Register(OptionRegistry* r, const std::string& p) {
  const std::string h = " / body height (Drillis and Contini)";
  r->Add(p + "ankle_height", &ankle_height, "ankle joint height" + h);
  r->Add(p + "shank", &shank, "knee to ankle" + h);
  r->Add(p + "thigh", &thigh, "hip to knee" + h);
  r->Add(p + "hip_drop", &hip_drop, "pelvis joint above the hip joints" + h);
  r->Add(p + "hip_half_width", &hip_half_width,
         "pelvis joint to a hip joint, sideways" + h);
  r->Add(p + "pelvis_to_torso", &pelvis_to_torso, "pelvis joint to torso joint" + h);
  r->Add(p + "torso_to_neck", &torso_to_neck, "torso joint to neck joint" + h);
  r->Add(p + "neck_to_head_top", &neck_to_head_top,
         "neck joint to the top of the head" + h);
  r->Add(p + "head_centre_below_top", &head_centre_below_top,
         "the Head joint (the head's centre) below the top of the head" + h +
             "; 0 = one head radius");
  r->Add(p + "shoulder_half_width", &shoulder_half_width, "neck to a shoulder joint" + h);
  r->Add(p + "shoulder_drop", &shoulder_drop, "shoulder joints below the neck joint" + h);
  r->Add(p + "upper_arm", &upper_arm, "shoulder to elbow" + h);
  r->Add(p + "forearm", &forearm, "elbow to wrist" + h);
  r->Add(p + "hand", &hand, "wrist to fingertip" + h);
  r->Add(p + "foot_forward", &foot_forward, "ankle to toe tip, forward" + h);
  r->Add(p + "foot_drop", &foot_drop, "ankle to toe tip, down" + h);
  r->Add(p + "head_radius", &head_radius, "head capsule radius before measuring" + h);
  r->Add(p + "torso_radius", &torso_radius, "torso capsule radius before measuring" + h);
  r->Add(p + "pelvis_radius", &pelvis_radius,
         "pelvis capsule radius before measuring" + h);
  r->Add(p + "upper_arm_radius", &upper_arm_radius,
         "upper arm radius before measuring" + h);
  r->Add(p + "forearm_radius", &forearm_radius, "forearm radius before measuring" + h);
  r->Add(p + "hand_radius", &hand_radius, "hand radius before measuring" + h);
  r->Add(p + "thigh_radius", &thigh_radius, "thigh radius before measuring" + h);
  r->Add(p + "shank_radius", &shank_radius, "shank radius before measuring" + h);
  r->Add(p + "foot_radius", &foot_radius, "foot radius before measuring" + h);
}

BodyDimensions DimensionsFromHeight(double H, const ProportionOptions& p) {
  BodyDimensions d;
  d.ankle_height = p.ankle_height * H;
  d.shank = p.shank * H;
  d.thigh = p.thigh * H;
  d.hip_drop = p.hip_drop * H;
  d.hip_half_width = p.hip_half_width * H;
  d.pelvis_to_torso = p.pelvis_to_torso * H;
  d.torso_to_neck = p.torso_to_neck * H;
  d.neck_to_head_top = p.neck_to_head_top * H;
  d.head_centre_below_top = p.head_centre_below_top * H;
  d.shoulder_half_width = p.shoulder_half_width * H;
  d.shoulder_drop = p.shoulder_drop * H;
  d.upper_arm = p.upper_arm * H;
  d.forearm = p.forearm * H;
  d.hand = p.hand * H;
  d.foot_forward = p.foot_forward * H;
  d.foot_drop = p.foot_drop * H;
  auto& r = d.radius;
  r[kHead] = p.head_radius * H;
  r[kTorso] = p.torso_radius * H;
  r[kPelvis] = p.pelvis_radius * H;
  r[kLUpperArm] = r[kRUpperArm] = p.upper_arm_radius * H;
  r[kLForearm] = r[kRForearm] = p.forearm_radius * H;
  r[kLHand] = r[kRHand] = p.hand_radius * H;
  r[kLThigh] = r[kRThigh] = p.thigh_radius * H;
  r[kLShank] = r[kRShank] = p.shank_radius * H;
  r[kLFoot] = r[kRFoot] = p.foot_radius * H;
  return d;
}

BodyDimensions ApplyLengthScales(const BodyDimensions& dims, const LengthScales& s) {
  BodyDimensions d = dims;
  d.thigh *= s[0];
  d.shank *= s[0];
  d.pelvis_to_torso *= s[1];
  d.torso_to_neck *= s[1];
  d.upper_arm *= s[2];
  d.forearm *= s[2];
  return d;
}

ModelPose ForwardKinematics(const BodyDimensions& dims, const PostureParams& q) {
  internal::PoseT<double> p;
  internal::ForwardKinematicsT(dims, q.data(), &p);
  ModelPose out;
  out.joints = p.joints;
  out.landmarks = p.landmarks;
  for (int s = 0; s < kNumSegments; ++s) {
    out.capsules[s].a = p.a[s];
    out.capsules[s].b = p.b[s];
    out.capsules[s].radius = dims.radius[s + 1];
    out.capsules[s].segment = s + 1;
  }
  return out;
}

double HeadAxisBeyondJoint(const BodyDimensions& d) {
  return std::max(0.0, d.head_centre_below_top - d.radius[kHead]);
}

std::array<Capsule, kNumSegments> CapsulesFromJoints(
    const std::array<Eigen::Vector3d, kNumJoints>& J,
    const std::array<double, kNumSegments + 1>& radius, double head_axis_beyond_joint) {
  std::array<Capsule, kNumSegments> c;
  auto Set = [&](int segment, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    c[segment - 1] = Capsule(a, b, radius[segment], segment);
  };
  // A terminal segment from `base` towards `tip`, one radius short of it.
  auto Terminal = [&](int segment, const Eigen::Vector3d& base,
                      const Eigen::Vector3d& tip) {
    const Eigen::Vector3d d = tip - base;
    const double length = d.norm();
    const double axis = std::max(0.0, length - radius[segment]);
    Set(segment, base, length > 0 ? Eigen::Vector3d(base + d * (axis / length)) : base);
  };
  {
    const Eigen::Vector3d up = J[kJHead] - J[kJNeck];
    const double n = up.norm();
    Set(kHead, J[kJNeck],
        n > 0 ? Eigen::Vector3d(J[kJHead] + up * (head_axis_beyond_joint / n))
              : J[kJHead]);
  }
  Set(kTorso, J[kJTorso], J[kJNeck]);
  // The hips lie at pelvis + R (0, +-w, -drop): half their difference is the
  // pelvis capsule's lateral half-axis R (0, w, 0).
  const Eigen::Vector3d half_width = 0.5 * (J[kJLHip] - J[kJRHip]);
  Set(kPelvis, J[kJPelvis] + half_width, J[kJPelvis] - half_width);
  // A limb: root to middle joint, middle to end joint, then the terminal
  // segment, whose tip lies tip_factor times as far from the end joint as the
  // limb's last joint (the Hand or Foot joint, model.h's ModelPose).
  auto Limb = [&](int root, int middle, int end, int last, int first_segment,
                  double tip_factor) {
    Set(first_segment, J[root], J[middle]);
    Set(first_segment + 1, J[middle], J[end]);
    Terminal(first_segment + 2, J[end], J[end] + tip_factor * (J[last] - J[end]));
  };
  Limb(kJLShoulder, kJLElbow, kJLWrist, kJLHand, kLUpperArm, 2.0);
  Limb(kJRShoulder, kJRElbow, kJRWrist, kJRHand, kRUpperArm, 2.0);
  Limb(kJLHip, kJLKnee, kJLAnkle, kJLFoot, kLThigh, 1.5);
  Limb(kJRHip, kJRKnee, kJRAnkle, kJRFoot, kRThigh, 1.5);
  return c;
}

int NearestCapsuleAxis(const ModelPose& pose, const Eigen::Vector3d& p,
                       double* distance) {
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (int s = 0; s < kNumSegments; ++s) {
    const double d = PointSegmentDistance(p, pose.capsules[s].a, pose.capsules[s].b);
    if (d < best_d) best_d = d, best = s;
  }
  *distance = best_d;
  return best;
}

double FlatSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                           const Eigen::Vector3d& b, const Eigen::Vector3d& lateral,
                           double half_width, double* t, double* s) {
  const double across = internal::FlatAcrossT<double>(p, a, lateral, half_width);
  if (s != nullptr) *s = across;
  return PointSegmentDistance(p, a + across * lateral, b + across * lateral, t);
}

Eigen::Vector3d FlatTrunkLateral(const ModelPose& pose, int f) {
  const Capsule& c = pose.capsules[f + 1];
  const Eigen::Vector3d across = f == 0
                                     ? pose.joints[kJLShoulder] - pose.joints[kJRShoulder]
                                     : pose.joints[kJLHip] - pose.joints[kJRHip];
  return internal::FlatLateralT<double>(across, c.a, c.b);
}

std::array<double, 2> MeasureFlatTrunkRadii(const BodyDimensions& dims,
                                            const ModelPose& pose, double half_width,
                                            const std::vector<Eigen::Vector3f>& points) {
  const std::array<Eigen::Vector3d, 2> lateral{FlatTrunkLateral(pose, 0),
                                               FlatTrunkLateral(pose, 1)};
  std::array<std::vector<double>, 2> d;
  for (const auto& pf : points) {
    const Eigen::Vector3d p = pf.cast<double>();
    double axis = 0;
    const int best = NearestCapsuleAxis(pose, p, &axis);
    if (best != 1 && best != 2) continue;
    const Capsule& c = pose.capsules[best];
    d[best - 1].push_back(
        FlatSegmentDistance(p, c.a, c.b, lateral[best - 1], half_width));
  }
  std::array<double, 2> r = dims.flat_radius;
  for (int f = 0; f < 2; ++f) {
    if (d[f].size() < 3) continue;
    auto mid = d[f].begin() + d[f].size() / 2;
    std::nth_element(d[f].begin(), mid, d[f].end());
    const double capsule = dims.radius[f + 2];
    r[f] = std::clamp(*mid, capsule / 3, capsule);
  }
  return r;
}

PostureParams RestPosture(const Eigen::Vector3d& pelvis, double yaw_rad) {
  PostureParams q{};
  q[kDofRootTx] = pelvis.x();
  q[kDofRootTx + 1] = pelvis.y();
  q[kDofRootTx + 2] = pelvis.z();
  q[kDofRootRx + 2] = yaw_rad;
  return q;
}

std::vector<std::pair<int, int>> IntersectionPairs(const BodyDimensions& dims,
                                                   const PostureParams& reference) {
  const ModelPose pose = ForwardKinematics(dims, reference);
  std::vector<std::pair<int, int>> pairs;
  for (int i = 1; i <= kNumSegments; ++i)
    for (int j = i + 1; j <= kNumSegments; ++j) {
      if (SegmentsCompatible(i, j)) continue;
      const Capsule& a = pose.capsules[i - 1];
      const Capsule& b = pose.capsules[j - 1];
      if (SegmentSegmentDistance(a.a, a.b, b.a, b.b) < a.radius + b.radius) continue;
      pairs.emplace_back(i, j);
    }
  return pairs;
}

}  // namespace mkpose
