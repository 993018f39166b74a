#include "mkpose/skeleton/fit.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <stdexcept>

#include "mkpose/geodesic/landmarks.h"
#include "mkpose/geometry/body.h"
#include "mkpose/skeleton/fit_cost.h"
#include "mkpose/util/error.h"

namespace mkpose {
namespace {

BodyDimensions Dims() { return DimensionsFromHeight(1.75, ProportionOptions()); }

// A posture far from the rest pose but anatomically plausible.
PostureParams SomePosture() {
  PostureParams q = RestPosture({0.3, -0.2, 0.98}, 0.8);
  q[kDofSpine + 0] = 0.05, q[kDofSpine + 1] = 0.15;  // lean forward a little
  q[kDofNeck + 1] = 0.2;
  q[kDofLShoulder + 0] = 0.6, q[kDofLShoulder + 2] = -0.4;  // left arm raised, forward
  q[kDofLElbow] = -0.9;
  q[kDofLWrist] = 0.3;
  q[kDofRShoulder + 0] = 1.1, q[kDofRShoulder + 1] = 0.2;  // right arm lowered
  q[kDofRElbow] = 0.5;
  q[kDofLHip + 1] = -0.4;  // left thigh forward
  q[kDofLKnee] = 0.7;
  q[kDofLAnkle] = -0.2;
  q[kDofRHip + 0] = -0.15;
  q[kDofRKnee] = 0.1;
  return q;
}

LandmarkTargets ExactTargets(const BodyDimensions& d, const PostureParams& q) {
  const ModelPose pose = ForwardKinematics(d, q);
  LandmarkTargets t;
  for (int l = 0; l < kNumModelLandmarks; ++l) {
    t.position[l] = pose.landmarks[l];
    t.valid[l] = true;
  }
  return t;
}

// FitOptions::elbow_ring_min_bend_rad: with `bent` (its left elbow bent more
// than `o`'s threshold) as the start posture `o`'s residuals differ from the
// landmark fit's; with that elbow bent only 0.3 rad they are the same.
void ExpectOnlyTheBentElbowLeavesThePapersResiduals(
    const BodyDimensions& d, const std::vector<std::pair<int, int>>& pairs,
    const LandmarkTargets& t, const FitOptions& o, const PostureParams& bent) {
  ASSERT_GT(o.elbow_ring_min_bend_rad, 0.3);
  PostureParams straighter = bent;
  straighter[kDofLElbow] = -0.3;
  const FitOptions paper = LandmarkFitOptions();
  EXPECT_EQ(FitResiduals(d, pairs, t, o, straighter, bent),
            FitResiduals(d, pairs, t, paper, straighter, bent));
  EXPECT_NE(FitResiduals(d, pairs, t, o, bent, bent),
            FitResiduals(d, pairs, t, paper, bent, bent));
}

// How far `joint` of `q`'s pose lies from `want`'s.
double JointMoved(const BodyDimensions& d, const PostureParams& q, const ModelPose& want,
                  int joint) {
  return (ForwardKinematics(d, q).joints[joint] - want.joints[joint]).norm();
}

// `pose`'s Head joint with unit vectors up the head's axis, ahead of the body
// (across the hips' line) and to its left.
struct HeadAxes {
  Eigen::Vector3d centre, up, ahead, left;
};
HeadAxes HeadAxesOf(const ModelPose& pose) {
  HeadAxes h;
  h.centre = pose.joints[kJHead];
  h.up = (pose.landmarks[kLmHead] - h.centre).normalized();
  h.ahead = (pose.joints[kJLHip] - pose.joints[kJRHip]).cross(h.up).normalized();
  h.left = h.up.cross(h.ahead);
  return h;
}

// The posture fitted to `t` from `start`, the fit expected usable.
PostureParams FitFrom(const BodyDimensions& d,
                      const std::vector<std::pair<int, int>>& pairs,
                      const LandmarkTargets& t, const FitOptions& o,
                      PostureParams start) {
  const FitSummary s = FitPosture(d, pairs, t, o, &start);
  EXPECT_TRUE(s.usable()) << s.BriefReport();
  return start;
}

// Every joint of `q`'s pose within `tolerance_m` of `want`'s, but `skip`.
void ExpectJointsNear(const BodyDimensions& d, const PostureParams& q,
                      const ModelPose& want, double tolerance_m, int skip = -1) {
  const ModelPose got = ForwardKinematics(d, q);
  for (int j = 0; j < kNumJoints; ++j) {
    if (j == skip) continue;
    EXPECT_LT((got.joints[j] - want.joints[j]).norm(), tolerance_m) << JointName(j);
  }
}

TEST(Model, RestPoseIsATPoseFacingYaw) {
  const BodyDimensions d = Dims();
  const ModelPose p = ForwardKinematics(d, RestPosture({0, 0, 1}, M_PI / 2));  // faces +y
  // Facing +y, the subject's left is -x.
  EXPECT_LT(p.joints[kJLHand].x(), -0.6);
  EXPECT_GT(p.joints[kJRHand].x(), 0.6);
  EXPECT_NEAR(p.joints[kJLHand].z(), p.joints[kJLShoulder].z(), 1e-9);
  EXPECT_GT(p.joints[kJHead].z(), p.joints[kJNeck].z());
  EXPECT_GT(p.landmarks[kLmLFoot].y(), p.joints[kJLAnkle].y() + 0.1);  // toes forward
  EXPECT_NEAR((p.joints[kJLElbow] - p.joints[kJLShoulder]).norm(), d.upper_arm, 1e-9);
  EXPECT_NEAR((p.joints[kJRKnee] - p.joints[kJRAnkle]).norm(), d.shank, 1e-9);
  // Head top is the head capsule's surface point on its axis; the Head joint,
  // the head's centre, lies on that axis deeper than the capsule's end.
  const Eigen::Vector3d axis_end = p.capsules[kHead - 1].b;
  EXPECT_NEAR((p.landmarks[0] - axis_end).norm(), d.radius[kHead], 1e-9);
  ASSERT_GT(d.head_centre_below_top, d.radius[kHead]);
  EXPECT_NEAR((p.landmarks[0] - p.joints[kJHead]).norm(), d.head_centre_below_top, 1e-9);
  EXPECT_NEAR((axis_end - p.joints[kJHead]).norm(), HeadAxisBeyondJoint(d), 1e-9);
  EXPECT_NEAR((p.landmarks[0] - p.joints[kJHead])
                  .normalized()
                  .dot((p.landmarks[0] - p.joints[kJNeck]).normalized()),
              1.0, 1e-12);
  BodyDimensions old = d;
  old.head_centre_below_top = 0;  // one radius: the top sphere's centre
  const ModelPose o = ForwardKinematics(old, RestPosture({0, 0, 1}, M_PI / 2));
  EXPECT_LT((o.joints[kJHead] - axis_end).norm(), 1e-12);
  for (int s = 0; s < kNumSegments; ++s) EXPECT_EQ(p.capsules[s].segment, s + 1);
}

// The capsules rebuilt from the joints alone are forward kinematics' own, for
// any posture and body: the truth_skeleton diagnostic puts the shape model on
// the truth joints this way.
TEST(Model, CapsulesFromJointsAreForwardKinematicsCapsules) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int trial = 0; trial < 20; ++trial) {
    const BodyDimensions d =
        DimensionsFromHeight(1.5 + 0.02 * trial, ProportionOptions());
    PostureParams q = RestPosture({u(rng), u(rng), 1.0}, u(rng));
    for (int k = kDofRootRx; k < kNumDof; ++k) q[k] = trial == 0 ? 0.0 : u(rng);
    const ModelPose pose = ForwardKinematics(d, q);
    ASSERT_GT(HeadAxisBeyondJoint(d), 0.01);  // the Head joint below the axis' end
    const auto capsules =
        CapsulesFromJoints(pose.joints, d.radius, HeadAxisBeyondJoint(d));
    for (int s = 0; s < kNumSegments; ++s) {
      const Capsule& want = pose.capsules[s];
      const Capsule& got = capsules[s];
      EXPECT_EQ(got.segment, want.segment) << SegmentName(s + 1);
      EXPECT_EQ(got.radius, want.radius) << SegmentName(s + 1);
      EXPECT_LT((got.a - want.a).norm(), 1e-9)
          << SegmentName(s + 1) << " trial " << trial;
      EXPECT_LT((got.b - want.b).norm(), 1e-9)
          << SegmentName(s + 1) << " trial " << trial;
    }
  }
  // A hand shorter than its radius ends at the wrist rather than behind it.
  std::array<Eigen::Vector3d, kNumJoints> joints =
      ForwardKinematics(Dims(), SomePosture()).joints;
  joints[kJLHand] = joints[kJLWrist] + Eigen::Vector3d(0.001, 0, 0);
  const auto capsules = CapsulesFromJoints(joints, Dims().radius);
  EXPECT_LT((capsules[kLHand - 1].b - joints[kJLWrist]).norm(), 1e-12);
}

TEST(Model, AdjacentAndRestIntersectingPairsAreSkipped) {
  const BodyDimensions d = Dims();
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  EXPECT_GT(pairs.size(), 60u);
  for (const auto& [i, j] : pairs) EXPECT_FALSE(SegmentsCompatible(i, j));
}

TEST(Fit, RecoversAKnownPostureFromExactLandmarks) {
  const BodyDimensions d = Dims();
  const PostureParams truth = SomePosture();
  const ModelPose want = ForwardKinematics(d, truth);
  // Start: the truth's root but every joint angle halved, a large step.
  PostureParams q = truth;
  for (int p = kDofSpine; p < kNumDof; ++p) q[p] *= 0.5;
  q[kDofRootTx] += 0.05;
  FitOptions o = LandmarkFitOptions();
  o.temporal_weight = 0;
  o.spine_straight_weight = 0;
  o.joint_limits = true;  // from so far away a mirrored elbow is a local minimum
  const FitSummary s = FitPosture(d, {}, ExactTargets(d, truth), o, &q);
  EXPECT_TRUE(s.usable()) << s.BriefReport();
  EXPECT_LT(s.final_cost, 1e-6) << s.BriefReport();
  ExpectJointsNear(d, q, want, 0.02);
}

TEST(Fit, RecoversWithTheTemporalTermFromANearbyStart) {
  const BodyDimensions d = Dims();
  const PostureParams truth = SomePosture();
  const ModelPose want = ForwardKinematics(d, truth);
  PostureParams q = truth;
  for (int p = kDofSpine; p < kNumDof; ++p) q[p] *= 0.8;
  const FitSummary s = FitPosture(d, IntersectionPairs(d, RestPosture({0, 0, 1}, 0)),
                                  ExactTargets(d, truth), LandmarkFitOptions(), &q);
  EXPECT_TRUE(s.usable()) << s.BriefReport();
  ExpectJointsNear(d, q, want, 0.02);
}

// The left forearm swung across the chest, through the torso.
PostureParams ForearmThroughTorso() {
  PostureParams q = RestPosture({0, 0, 0.98}, 0);
  q[kDofLShoulder + 2] = -2.0;  // upper arm forward and inward
  q[kDofLElbow] = -2.3;         // forearm folded back across the body
  return q;
}

double Gap(const BodyDimensions& d, const PostureParams& q, int i, int j) {
  const ModelPose p = ForwardKinematics(d, q);
  const Capsule& a = p.capsules[i - 1];
  const Capsule& b = p.capsules[j - 1];
  return SegmentSegmentDistance(a.a, a.b, b.a, b.b) - a.radius - b.radius;
}

TEST(Fit, IntersectionTermPushesIntersectingSegmentsApart) {
  const BodyDimensions d = Dims();
  const PostureParams start = ForearmThroughTorso();
  ASSERT_LT(Gap(d, start, kLForearm, kTorso), -0.05) << "the set-up must intersect";
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  ASSERT_NE(std::find(pairs.begin(), pairs.end(), std::pair<int, int>(kTorso, kLForearm)),
            pairs.end());
  // Landmarks of everything but the left arm hold the body still; the left
  // arm's elbow is held too, so only the forearm can move out.
  LandmarkTargets t = ExactTargets(d, start);
  t.valid[kLmLHand] = false;
  t.valid[kNumPrimary + 1] = false;  // left wrist
  FitOptions o = LandmarkFitOptions();
  o.temporal_weight = 0;
  PostureParams q = start;
  const FitSummary s = FitPosture(d, pairs, t, o, &q);
  EXPECT_TRUE(s.usable()) << s.BriefReport();
  EXPECT_GE(Gap(d, q, kLForearm, kTorso), -0.005) << s.BriefReport();
  EXPECT_EQ(s.num_intersecting_pairs, 0) << s.BriefReport();
  // Control: without the term nothing moves the forearm out.
  o.intersection_weight = 0;
  q = start;
  FitPosture(d, pairs, t, o, &q);
  EXPECT_LT(Gap(d, q, kLForearm, kTorso), -0.05);
}

// Residuals and Jacobian (row-major, n x kNumDof) of a cost function at q.
void EvaluateCost(const ceres::CostFunction& f, const PostureParams& q, int n,
                  std::vector<double>* r, std::vector<double>* j) {
  r->assign(n, 0);
  j->assign(static_cast<size_t>(n) * kNumDof, 0);
  const double* params[] = {q.data()};
  double* jac[] = {j->data()};
  ASSERT_TRUE(f.Evaluate(params, r->data(), jac));
}

// Residuals and Jacobian of `cost` by automatic differentiation at q.
void EvaluateAutoDiff(const internal::PostureCost& cost, const PostureParams& q,
                      std::vector<double>* r, std::vector<double>* j) {
  const int n = cost.num_residuals();
  ceres::AutoDiffCostFunction<internal::PostureCost, ceres::DYNAMIC, kNumDof> f(
      new internal::PostureCost(cost), n);
  EvaluateCost(f, q, n, r, j);
}

// `cost` and its reference (a copy with the fast path `flag` off), each by
// automatic differentiation at q.
struct AgainstReference {
  std::vector<double> r, j, r_ref, j_ref;
};
AgainstReference EvaluateAgainstReference(const internal::PostureCost& cost,
                                          bool internal::PostureCost::*flag,
                                          const PostureParams& q) {
  internal::PostureCost reference = cost;
  reference.*flag = false;
  AgainstReference e;
  EvaluateAutoDiff(cost, q, &e.r, &e.j);
  EvaluateAutoDiff(reference, q, &e.r_ref, &e.j_ref);
  return e;
}

// Jacobians of the autodiff cost against central differences: |auto - num|
// <= 1e-6 + 1e-5 |num| per entry. Taken where eq. (1) is smooth: the closest
// points of the intersecting pair are inside both axes (at an end the distance
// has a kink that finite differences straddle).
void ExpectJacobiansMatch(const internal::PostureCost& cost, const PostureParams& q) {
  const int n = cost.num_residuals();
  ceres::AutoDiffCostFunction<internal::PostureCost, ceres::DYNAMIC, kNumDof> autodiff(
      new internal::PostureCost(cost), n);
  ceres::NumericDiffCostFunction<internal::PostureCost, ceres::CENTRAL, ceres::DYNAMIC,
                                 kNumDof>
      numeric(new internal::PostureCost(cost), ceres::TAKE_OWNERSHIP, n);
  std::vector<double> ra, rn, ja, jn;
  EvaluateCost(autodiff, q, n, &ra, &ja);
  EvaluateCost(numeric, q, n, &rn, &jn);
  int nonzero = 0;
  for (int k = 0; k < n * kNumDof; ++k) {
    EXPECT_NEAR(ja[k], jn[k], 1e-6 + 1e-5 * std::abs(jn[k]))
        << "residual " << k / kNumDof << " dof " << k % kNumDof;
    nonzero += std::abs(ja[k]) > 1e-3;
  }
  EXPECT_GT(nonzero, 100);  // not a vacuous comparison
}

TEST(Fit, AutomaticDerivativesMatchNumericOnes) {
  const BodyDimensions d = Dims();
  PostureParams q = ForearmThroughTorso();
  q[kDofLShoulder + 2] =
      -2.6;  // elbow in front of the chest: the forearm crosses the axis
  q[kDofRootRx] = 0.1, q[kDofRootRx + 1] = -0.05;
  q[kDofRHip + 2] = 0.2, q[kDofSpine + 2] = 0.1, q[kDofNeck] = 0.07;
  PostureParams start = q;
  start[kDofLKnee] = 0.3;  // a non-zero temporal term too
  const LandmarkTargets t = ExactTargets(d, SomePosture());
  // The intersection term alone on the forearm-torso pair, active and smooth.
  const ModelPose p = ForwardKinematics(d, q);
  double s = 0, u = 0;
  const double dist = SegmentSegmentDistance(
      p.capsules[kTorso - 1].a, p.capsules[kTorso - 1].b, p.capsules[kLForearm - 1].a,
      p.capsules[kLForearm - 1].b, &s, &u);
  ASSERT_LT(dist, d.radius[kTorso] + d.radius[kLForearm] - 0.05);
  ASSERT_TRUE(s > 0.02 && s < 0.98 && u > 0.02 && u < 0.98) << s << " " << u;
  ExpectJacobiansMatch(
      internal::PostureCost(d, {{kTorso, kLForearm}}, t, LandmarkFitOptions(), start), q);
  // Every term on a generic posture without contacts.
  ExpectJacobiansMatch(
      internal::PostureCost(d, IntersectionPairs(d, RestPosture({0, 0, 1}, 0)), t,
                            LandmarkFitOptions(), start),
      SomePosture());
  // The elbow rings on their arms (FitOptions::elbow_ring_along_share), off
  // the targets so that the nearest points are inside the axes.
  LandmarkTargets off = t;
  off.position[kNumPrimary + kLmLElbow] += Eigen::Vector3d(0.03, -0.02, 0.04);
  off.position[kNumPrimary + kLmRElbow] += Eigen::Vector3d(-0.02, 0.03, 0.05);
  for (double share : {0.0, 0.4}) {
    FitOptions o = LandmarkFitOptions();
    o.elbow_ring_along_share = share;
    ExpectJacobiansMatch(internal::PostureCost(d, {}, off, o, start), SomePosture());
  }
  // Both hands' targets on their axes (LandmarkTargets::hand_on_axis), off
  // the axes and inside the segments.
  LandmarkTargets on_axis = t;
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3d w = t.position[kNumPrimary + (side ? kLmRWrist : kLmLWrist)];
    on_axis.position[kLmLHand + side] =
        w + 0.4 * (t.position[kLmLHand + side] - w) + Eigen::Vector3d(0.01, -0.02, 0.015);
    on_axis.hand_on_axis[side] = true;
  }
  ExpectJacobiansMatch(internal::PostureCost(d, {}, on_axis, LandmarkFitOptions(), start),
                       SomePosture());
  // The head's extremum on its sphere (FitOptions::head_on_sphere), off the
  // head's axis.
  LandmarkTargets face = t;
  face.position[kLmHead] += Eigen::Vector3d(0.06, 0.02, -0.03);
  FitOptions sphere = LandmarkFitOptions();
  sphere.head_on_sphere = true;
  ExpectJacobiansMatch(internal::PostureCost(d, {}, face, sphere, start), SomePosture());
  // The feet's extrema on their toe spheres (FitOptions::toe_angle_deg),
  // off the spheres.
  LandmarkTargets toes = t;
  toes.position[kLmLFoot] += Eigen::Vector3d(-0.03, 0.01, 0.04);
  toes.position[kLmRFoot] += Eigen::Vector3d(0.02, -0.02, 0.05);
  FitOptions top = LandmarkFitOptions();
  top.toe_angle_deg = 45;
  ExpectJacobiansMatch(internal::PostureCost(d, {}, toes, top, start), SomePosture());
}


// The pruned pair terms (distance decided on ScalarJet, the Jet distance only
// for pairs that may intersect) against every pair in full Jets: residuals and
// Jacobians bit for bit, on random postures with and without contacts.
TEST(Fit, PrunedPairTermsAreBitIdenticalToFullJets) {
  const BodyDimensions d = Dims();
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  const LandmarkTargets t = ExactTargets(d, SomePosture());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int intersecting = 0, separated = 0;
  for (int trial = 0; trial < 200; ++trial) {
    PostureParams q = trial % 2 ? SomePosture() : ForearmThroughTorso();
    const double spread = trial < 100 ? 0.3 : 1.5;
    for (int p = kDofRootRx; p < kNumDof; ++p) q[p] += spread * u(rng);
    const internal::PostureCost pruned(d, pairs, t, LandmarkFitOptions(), SomePosture());
    const int n = pruned.num_residuals();
    const AgainstReference e = EvaluateAgainstReference(
        pruned, &internal::PostureCost::prune_separated_pairs, q);
    ASSERT_EQ(0, std::memcmp(e.r.data(), e.r_ref.data(), n * sizeof(double))) << trial;
    ASSERT_EQ(0, std::memcmp(e.j.data(), e.j_ref.data(), e.j.size() * sizeof(double)))
        << trial;
    const int first_pair = n - static_cast<int>(pairs.size()) - (kNumDof - kDofRootRx) - 3;
    for (size_t k = 0; k < pairs.size(); ++k)
      (e.r[first_pair + k] > 0 ? intersecting : separated)++;
  }
  EXPECT_GT(intersecting, 50);  // both branches taken
  EXPECT_GT(separated, 1000);
}

// ScalarJet's distance equals the full Jet's scalar part bit for bit, also for
// near-parallel, crossing, touching and degenerate (point) segments.
TEST(Fit, ScalarJetDistanceIsTheJetsScalarPart) {
  using J = ceres::Jet<double, kNumDof>;
  using S = internal::ScalarJetOf<J>::type;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  int checked = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Eigen::Vector3d p0(u(rng), u(rng), u(rng)), p1(u(rng), u(rng), u(rng));
    Eigen::Vector3d q0(u(rng), u(rng), u(rng)), q1(u(rng), u(rng), u(rng));
    switch (trial % 5) {
      case 1:  // near parallel
        q0 = p0 + Eigen::Vector3d(0.01, 0.02, 0) * u(rng);
        q1 = q0 + (p1 - p0) * (1 + 1e-7 * u(rng));
        break;
      case 2:  // a point
        p1 = p0;
        break;
      case 3:  // crossing
        q0 = 0.5 * (p0 + p1) - (q1 - q0) * 0.5;
        break;
      default:
        break;
    }
    internal::V3<J> a, b, c, e;
    for (int k = 0; k < 3; ++k) {
      a[k] = J(p0[k], k), b[k] = J(p1[k], 3 + k), c[k] = J(q0[k], 6 + k), e[k] = J(q1[k], 9 + k);
      a[k].v[20 + k] = u(rng);  // more derivative content, irrelevant to the value
    }
    const J full = internal::SegmentDistanceT(a, b, c, e);
    const S scalar = internal::SegmentDistanceT(internal::ScalarJetOf<J>::Of(a),
                                                internal::ScalarJetOf<J>::Of(b),
                                                internal::ScalarJetOf<J>::Of(c),
                                                internal::ScalarJetOf<J>::Of(e));
    ASSERT_EQ(0, std::memcmp(&full.a, &scalar.a, sizeof(double))) << trial;
    ++checked;
  }
  EXPECT_EQ(checked, 20000);
}

// Points on a body like `q`'s but not its capsules: each segment's surface
// has an elliptic cross-section (1.15 and 0.85 times the capsule radius) and
// elliptic end caps, sampled every 2 cm or so along the axis and every 30
// degrees around it.
std::vector<Eigen::Vector3f> EllipticBody(const BodyDimensions& d,
                                          const PostureParams& q) {
  std::vector<Eigen::Vector3f> out;
  const ModelPose pose = ForwardKinematics(d, q);
  for (const Capsule& c : pose.capsules) {
    const Eigen::Vector3d axis = c.b - c.a;
    const double len = axis.norm();
    const Eigen::Vector3d dir = axis / len;
    const Eigen::Vector3d u = dir.unitOrthogonal(), v = dir.cross(u);
    // Along the axis (s in [0, len]) and over the caps (s beyond the ends).
    const int steps = std::max(2, static_cast<int>(len / 0.02));
    std::vector<std::pair<double, double>> rings;  // (position along the axis, scale)
    for (int k = 0; k <= steps; ++k) rings.push_back({len * k / steps, 1.0});
    for (double phi : {0.5, 1.0, 1.3}) {
      rings.push_back({-c.radius * std::sin(phi), std::cos(phi)});
      rings.push_back({len + c.radius * std::sin(phi), std::cos(phi)});
    }
    for (const auto& [at, scale] : rings)
      for (int k = 0; k < 12; ++k) {
        const double a = k * M_PI / 6;
        const Eigen::Vector3d p = c.a + dir * at +
                                  u * (1.15 * c.radius * scale * std::cos(a)) +
                                  v * (0.85 * c.radius * scale * std::sin(a));
        out.push_back(p.cast<float>());
      }
  }
  return out;
}

// The trunk under fixed landmarks: the pelvis turned 0.5 rad about the
// vertical and the spine turned back, so that the shoulders, knees and all 14
// landmarks barely move. Eq. (1) cannot see the difference; the blob's
// surface can.
TEST(Fit, SurfaceTermTurnsATwistedPelvisBack) {
  const BodyDimensions d = Dims();
  const PostureParams truth = RestPosture({0.3, -0.2, 0.98}, 0.8);
  const ModelPose want = ForwardKinematics(d, truth);
  PostureParams start = truth;
  start[kDofRootRx + 2] += 0.5;
  start[kDofSpine + 2] -= 0.5;
  start[kDofLHip + 2] -= 0.5;
  start[kDofRHip + 2] -= 0.5;
  const std::vector<Eigen::Vector3f> blob = EllipticBody(d, truth);
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  // The angle (rad) between the fitted and the true hip-to-hip directions.
  auto pelvis_turn = [&](const PostureParams& q) {
    const ModelPose got = ForwardKinematics(d, q);
    const Eigen::Vector3d a = got.joints[kJLHip] - got.joints[kJRHip];
    const Eigen::Vector3d b = want.joints[kJLHip] - want.joints[kJRHip];
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
  };
  ASSERT_GT(pelvis_turn(start), 0.49);
  FitOptions o = LandmarkFitOptions();
  PostureParams q = start;
  FitPosture(d, pairs, ExactTargets(d, truth), o, &q, nullptr, &blob);
  EXPECT_GT(pelvis_turn(q), 0.15) << "eq. (1) alone should leave the pelvis turned";
  o.surface_weight = 10;
  q = start;
  const FitSummary s =
      FitPosture(d, pairs, ExactTargets(d, truth), o, &q, nullptr, &blob);
  EXPECT_TRUE(s.usable()) << s.BriefReport();
  // 0.1 rad: the hip joints within a centimetre of where the turn puts them.
  EXPECT_LT(pelvis_turn(q), 0.1) << s.BriefReport();
  ExpectJointsNear(d, q, want, 0.03);
}

// A head extremum on the chest (0.33 m below the head top; the tracker's
// jump gate is 0.35 m). Only the blob's surface opposes it (the neck is a
// ball joint): squared, it bends the head well over 12 cm down toward the
// chest against the surface term; under the Cauchy loss the head points keep
// it within 8 cm, the other joints within 2 cm.
TEST(Fit, LandmarkLossLetsTheSurfaceOutvoteAWrongHeadLandmark) {
  const BodyDimensions d = Dims();
  const PostureParams truth = SomePosture();
  const ModelPose want = ForwardKinematics(d, truth);
  const std::vector<Eigen::Vector3f> blob = EllipticBody(d, truth);
  LandmarkTargets t = ExactTargets(d, truth);
  t.position[kLmHead] += Eigen::Vector3d(0.1, 0, -0.33);
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  auto head_error = [&](const PostureParams& q) {
    return (ForwardKinematics(d, q).joints[kJHead] - want.joints[kJHead]).norm();
  };
  FitOptions o = LandmarkFitOptions();
  o.surface_weight = 10;
  PostureParams q = truth;
  FitPosture(d, pairs, t, o, &q, nullptr, &blob);
  EXPECT_GT(head_error(q), 0.12) << "squared, the wrong landmark should win";
  o.landmark_loss_m = 0.1;
  q = truth;
  const FitSummary s = FitPosture(d, pairs, t, o, &q, nullptr, &blob);
  EXPECT_TRUE(s.usable()) << s.BriefReport();
  EXPECT_LT(head_error(q), 0.08) << s.BriefReport();
  ExpectJointsNear(d, q, want, 0.02, kJHead);
}

// Both terms' derivatives against central differences, and weight 0 leaves
// the cost as eq. (1) has it whatever blob is given.
TEST(Fit, SurfaceAndLossTermsHaveExactDerivatives) {
  const BodyDimensions d = Dims();
  const PostureParams q = SomePosture();
  PostureParams body = q;
  body[kDofRootRx + 2] += 0.2;  // so that many samples are outside the capsules
  body[kDofLElbow] += 0.4;
  const std::vector<Eigen::Vector3f> blob = EllipticBody(d, body);
  LandmarkTargets t = ExactTargets(d, SomePosture());
  t.position[kLmLHand] += Eigen::Vector3d(0.05, -0.08, 0.02);
  t.position[kNumPrimary + kLmRKnee] += Eigen::Vector3d(0.02, 0.01, 0.0);
  FitOptions o = LandmarkFitOptions();
  o.surface_weight = 3;
  o.landmark_loss_m = 0.05;
  o.wrist_straight_weight = 0.5;
  // (rule, FitOptions::trunk_half_flat_m)
  for (const auto& [rule, half_flat] : std::vector<std::pair<std::string, double>>{
           {"axis", 0}, {"surface", 0}, {"surface", 0.07}}) {
    SCOPED_TRACE(rule + " " + std::to_string(half_flat));
    o.surface_rule = rule;
    o.trunk_half_flat_m = half_flat;
    const internal::PostureCost cost(d, {}, t, o, q, &blob);
    ASSERT_EQ(static_cast<int>(cost.surface.size()), o.surface_samples);
    const std::vector<double> r = FitResiduals(d, {}, t, o, q, q, &blob);
    int outside = 0;
    for (int k = static_cast<int>(r.size()) - o.surface_samples;
         k < static_cast<int>(r.size()); ++k)
      outside += r[k] > 0;
    ASSERT_GT(outside, 30) << "the comparison should cover the surface term";
    ExpectJacobiansMatch(cost, q);
  }
  FitOptions off = LandmarkFitOptions();
  EXPECT_EQ(FitResiduals(d, {}, t, off, q, q, &blob), FitResiduals(d, {}, t, off, q, q));
  // The default fit has the surface term (300 samples) and the wrist pull (2)
  // on top of the landmark fit's residuals.
  EXPECT_EQ(FitResiduals(d, {}, t, FitOptions(), q, q, &blob).size(),
            FitResiduals(d, {}, t, off, q, q).size() + 300 + 2);
  // A landmark kind weighted 0 stays 0 under the loss (no 0/0).
  FitOptions unweighted = o;
  unweighted.primary_weight = 0;
  for (double v : FitResiduals(d, {}, t, unweighted, q, q, &blob))
    ASSERT_TRUE(std::isfinite(v));
}

// The surface samples' derivatives by the envelope theorem (the fit's path)
// against the samples' distances in full Jets, on random postures of a body
// that is not the model's, both rules, with and without labels: the same
// residuals to 1e-12 and the same Jacobians to 1e-9 + 1e-7 relative (the
// full Jets carry t's derivative, multiplied by a derivative that is 0 up to
// rounding).
TEST(Fit, EnvelopeSurfaceDerivativesMatchTheFullJets) {
  const BodyDimensions d = Dims();
  const std::vector<Eigen::Vector3f> blob = EllipticBody(d, SomePosture());
  std::vector<int> labels(blob.size());
  for (size_t i = 0; i < blob.size(); ++i) labels[i] = static_cast<int>(i % 17);  // 0..16
  const LandmarkTargets t = ExactTargets(d, SomePosture());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int outside = 0;
  for (int trial = 0; trial < 60; ++trial) {
    PostureParams q = SomePosture();
    for (int p = kDofRootRx; p < kNumDof; ++p) q[p] += (trial < 30 ? 0.2 : 0.8) * u(rng);
    FitOptions o = LandmarkFitOptions();
    o.surface_weight = 2;
    o.surface_rule = trial % 2 ? "surface" : "axis";
    o.surface_labels = trial % 3 == 0;
    o.trunk_half_flat_m = trial % 4 < 2 ? 0.07 : 0;
    const internal::PostureCost envelope(d, {}, t, o, q, &blob, &labels);
    const int n = envelope.num_residuals();
    const AgainstReference e = EvaluateAgainstReference(
        envelope, &internal::PostureCost::envelope_surface_derivatives, q);
    for (int k = 0; k < n; ++k) {
      ASSERT_NEAR(e.r[k], e.r_ref[k], 1e-12) << trial << " residual " << k;
      outside += k >= n - static_cast<int>(envelope.surface.size()) && e.r[k] != 0;
    }
    for (size_t k = 0; k < e.j.size(); ++k)
      ASSERT_NEAR(e.j[k], e.j_ref[k], 1e-9 + 1e-7 * std::abs(e.j_ref[k]))
          << trial << " residual " << k / kNumDof << " dof " << k % kNumDof;
  }
  EXPECT_GT(outside, 3000);  // the comparison covers the term
}

// A blob point between the chest and a forearm lying on it, outside both:
// nearer the forearm's axis (4 cm radius) but the chest's surface (16 cm).
// "axis" pulls the forearm onto it (into the chest, where a crossed forearm
// then takes the chest's labels); "surface" pulls the chest, whose surface it
// is. The residual is the pulled capsule's gap either way.
// Facing +x (left is +y), the left upper arm down and turned in, the forearm
// up across the chest.
PostureParams LeftForearmOnTheChest() {
  PostureParams q = RestPosture({0, 0, 0.98}, 0);
  q[kDofLShoulder + 0] = -1.0;
  q[kDofLShoulder + 1] = 0.4;
  q[kDofLShoulder + 2] = -1.2;
  q[kDofLElbow] = -2.0;
  return q;
}

TEST(Fit, SurfaceRuleChoosesTheCapsuleAnOutsidePointPulls) {
  const BodyDimensions d = Dims();
  const PostureParams q = LeftForearmOnTheChest();
  const ModelPose pose = ForwardKinematics(d, q);
  const Capsule& fa = pose.capsules[kLForearm - 1];
  const Capsule& torso = pose.capsules[kTorso - 1];
  ASSERT_LT(SegmentSegmentDistance(fa.a, fa.b, torso.a, torso.b),
            fa.radius + torso.radius + 0.01)
      << "the forearm should lie on the chest";
  // The first point of a 5 mm grid around the forearm's middle that is
  // outside every capsule by 2 mm or more, nearest the forearm by axis and the
  // torso by surface, with the two gaps at least 5 mm apart.
  auto between = [&](const Eigen::Vector3d& c) {
    const Capsule *by_axis = nullptr, *by_surface = nullptr;
    for (const Capsule& cap : pose.capsules) {
      if (!by_axis || PointSegmentDistance(c, cap.a, cap.b) <
                          PointSegmentDistance(c, by_axis->a, by_axis->b))
        by_axis = &cap;
      if (!by_surface || cap.SignedDistance(c) < by_surface->SignedDistance(c))
        by_surface = &cap;
    }
    return by_axis->segment == kLForearm && by_surface->segment == kTorso &&
           by_surface->SignedDistance(c) >= 0.002 &&
           fa.SignedDistance(c) >= by_surface->SignedDistance(c) + 0.005;
  };
  const Eigen::Vector3d mid = 0.5 * (fa.a + fa.b);
  Eigen::Vector3d p;
  bool found = false;
  for (int n = 0; n < 33 * 33 * 33 && !found; ++n) {
    p = mid + 0.005 * Eigen::Vector3d(n / (33 * 33) - 16, n / 33 % 33 - 16, n % 33 - 16);
    found = between(p);
  }
  ASSERT_TRUE(found) << "no point between the forearm and the chest";
  const std::vector<Eigen::Vector3f> blob = {p.cast<float>()};
  FitOptions o = LandmarkFitOptions();
  o.surface_weight = 1;  // one sample: the residual is the gap itself
  o.surface_samples = 1;
  EXPECT_EQ(FitOptions().surface_rule, "surface");  // the default
  o.surface_rule = "axis";
  // 1 um: the blob is float.
  EXPECT_NEAR(FitResiduals(d, {}, {}, o, q, q, &blob).back(), fa.SignedDistance(p), 1e-6);
  o.surface_rule = "surface";
  EXPECT_NEAR(FitResiduals(d, {}, {}, o, q, q, &blob).back(), torso.SignedDistance(p), 1e-6);
}

// FitOptions::surface_labels: a sample the MVS labelled pulls its label's
// capsule even from inside another one. A point inside the torso (which the
// rules leave alone: residual 0) labelled LForearm pulls the left forearm,
// lying on the chest, by its gap to the forearm's surface; labelled Torso,
// or unlabelled, it costs nothing; a label of another subject is no label.
TEST(Fit, SurfaceLabelsLetALabelledPointPullItsOwnCapsule) {
  const BodyDimensions d = Dims();
  const PostureParams q = LeftForearmOnTheChest();
  const ModelPose pose = ForwardKinematics(d, q);
  const Capsule& fa = pose.capsules[kLForearm - 1];
  const Capsule& torso = pose.capsules[kTorso - 1];
  // On the torso's axis, 5 cm below its top: inside the torso only, more
  // than 3 cm outside the forearm.
  const Eigen::Vector3d p = torso.b + 0.05 * (torso.a - torso.b).normalized();
  ASSERT_LT(torso.SignedDistance(p), -0.05);
  ASSERT_GT(fa.SignedDistance(p), 0.03);
  const std::vector<Eigen::Vector3f> blob = {p.cast<float>()};
  FitOptions o = LandmarkFitOptions();
  o.surface_weight = 1;  // one sample: the residual is the gap itself
  o.surface_samples = 1;
  o.surface_rule = "surface";
  o.surface_labels = true;
  auto residual = [&](const std::vector<int>* labels) {
    return FitResiduals(d, {}, {}, o, q, q, &blob, labels).back();
  };
  const std::vector<int> forearm = {LabelOf(0, kLForearm)}, trunk = {LabelOf(0, kTorso)},
                         other = {LabelOf(1, kLForearm)}, none = {0};
  EXPECT_EQ(residual(nullptr), 0.0);
  EXPECT_NEAR(residual(&forearm), fa.SignedDistance(p), 1e-6);  // 1 um: float blob
  EXPECT_EQ(residual(&trunk), 0.0);
  EXPECT_EQ(residual(&other), 0.0);
  EXPECT_EQ(residual(&none), 0.0);
  const std::vector<int> two = {kLForearm, kTorso};
  EXPECT_THROW(residual(&two), std::invalid_argument);
  o.surface_labels = false;  // the labels are not used
  EXPECT_EQ(residual(&forearm), 0.0);
}

// The wrist and elbow rings lost (as where a forearm lies on the other arm):
// the hand's tip alone lets the hand fold about it, and the temporal term
// holds whatever bend the start had. The straight-wrist pull takes a 0.8 rad
// bend out (below 0.2 rad) and keeps the hand's tip on its landmark; at 0 the
// term is absent.
TEST(Fit, WristStraightPullUnfoldsAHandTheRingsDoNotSee) {
  const BodyDimensions d = Dims();
  const PostureParams truth = SomePosture();  // left wrist 0.3 rad
  LandmarkTargets t = ExactTargets(d, truth);
  for (int s : {kLmLWrist, kLmLElbow}) t.valid[kNumPrimary + s] = false;
  const Eigen::Vector3d tip = t.position[kLmLHand];
  PostureParams start = truth;
  start[kDofLWrist] = 0.8;
  start[kDofLElbow] += 0.3;  // so that the fold is not where the tip wants it
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  FitOptions o = LandmarkFitOptions();
  PostureParams q = start;
  FitPosture(d, pairs, t, o, &q);
  EXPECT_GT(std::abs(q[kDofLWrist]), 0.4) << "without the pull the fold should stay";
  o.wrist_straight_weight = 1;
  q = start;
  const FitSummary s = FitPosture(d, pairs, t, o, &q);
  EXPECT_TRUE(s.usable()) << s.BriefReport();
  EXPECT_LT(std::abs(q[kDofLWrist]), 0.2) << s.BriefReport();
  EXPECT_LT((ForwardKinematics(d, q).landmarks[kLmLHand] - tip).norm(), 0.02);
  // The residuals: two more, the weight times each wrist's angle.
  FitOptions off = LandmarkFitOptions();
  const std::vector<double> r0 = FitResiduals(d, pairs, t, off, start, q);
  const std::vector<double> r1 = FitResiduals(d, pairs, t, o, start, q);
  ASSERT_EQ(r1.size(), r0.size() + 2);
  EXPECT_DOUBLE_EQ(r1[r1.size() - 2], q[kDofLWrist]);
  EXPECT_DOUBLE_EQ(r1[r1.size() - 1], q[kDofRWrist]);
  // Only without the ring: the left wrist (ring lost) is pulled, the right
  // (ring found) is not, and the count stays. The fold comes out as before.
  FitOptions ringless = o;
  ringless.wrist_straight_without_ring_only = true;
  const std::vector<double> r2 = FitResiduals(d, pairs, t, ringless, start, q);
  ASSERT_EQ(r2.size(), r1.size());
  EXPECT_DOUBLE_EQ(r2[r2.size() - 2], q[kDofLWrist]);
  EXPECT_EQ(r2[r2.size() - 1], 0.0);
  ASSERT_NE(q[kDofRWrist], 0.0);  // else the comparison says nothing
  q = start;
  FitPosture(d, pairs, t, ringless, &q);
  EXPECT_LT(std::abs(q[kDofLWrist]), 0.2);
  // With both rings found, nothing pulls: the bent wrist the rings see stays.
  LandmarkTargets seen = ExactTargets(d, truth);
  q = truth;
  FitPosture(d, pairs, seen, ringless, &q);
  EXPECT_NEAR(q[kDofLWrist], truth[kDofLWrist], 0.02);
  q = truth;
  FitPosture(d, pairs, seen, o, &q);
  EXPECT_LT(std::abs(q[kDofLWrist]), std::abs(truth[kDofLWrist]) - 0.02)
      << "the unconditional pull should straighten a wrist the rings see bent";
}

// One elbow ring 10 cm nearer its shoulder than the upper arm allows (as a
// ring at a sharply bent elbow, docs/EXPERIMENTS.md): the landmark fit turns
// the trunk, which no landmark between the neck and the knees holds, so as to
// carry the shoulder away from the ring. The trunk's temporal pull keeps the
// trunk where it started and lets the ring's residual stay instead; the
// other joints stay where their landmarks are. At 0 the term is absent.
TEST(Fit, TrunkTemporalPullHoldsTheTrunkAgainstAnElbowRingOff) {
  const BodyDimensions d = Dims();
  const PostureParams truth = SomePosture();
  const ModelPose want = ForwardKinematics(d, truth);
  LandmarkTargets t = ExactTargets(d, truth);
  Eigen::Vector3d& elbow = t.position[kNumPrimary + kLmLElbow];
  elbow += 0.10 * (want.joints[kJLShoulder] - elbow).normalized();
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  auto shoulder_moved = [&](const FitOptions& o, PostureParams* q) {
    *q = truth;
    const FitSummary s = FitPosture(d, pairs, t, o, q);
    EXPECT_TRUE(s.usable()) << s.BriefReport();
    return (ForwardKinematics(d, *q).joints[kJLShoulder] - want.joints[kJLShoulder])
        .norm();
  };
  FitOptions off = LandmarkFitOptions();
  PostureParams q_off;
  const double moved_off = shoulder_moved(off, &q_off);
  EXPECT_GT(moved_off, 0.03) << "the landmark fit should turn the trunk";
  FitOptions on = off;
  on.trunk_temporal_weight = 1;
  PostureParams q_on;
  const double moved_on = shoulder_moved(on, &q_on);
  EXPECT_LT(moved_on, 0.5 * moved_off);
  // The right arm and the legs keep their landmarks either way.
  const ModelPose got = ForwardKinematics(d, q_on);
  for (int j : {kJRHand, kJRWrist, kJLFoot, kJRFoot, kJHead})
    EXPECT_LT((got.joints[j] - want.joints[j]).norm(), 0.03) << j;
  // The residuals: six more, after the temporal term's, each the weight
  // times a trunk angle's change from the start.
  const std::vector<double> r0 = FitResiduals(d, pairs, t, off, truth, q_on);
  const std::vector<double> r1 = FitResiduals(d, pairs, t, on, truth, q_on);
  ASSERT_EQ(r1.size(), r0.size() + 6);
  const size_t first = 3 * kNumModelLandmarks + pairs.size() + (kNumDof - kDofRootRx);
  for (int p = kDofRootRx; p < kDofSpine + 3; ++p)
    EXPECT_DOUBLE_EQ(r1[first + p - kDofRootRx], q_on[p] - truth[p]) << p;
  ASSERT_NE(q_on[kDofRootRx + 2], truth[kDofRootRx + 2]);  // else it says nothing
}

// A chest wider than deep (elliptic, not the fitter's rectangle: 0.17 m by
// 0.10 m semi-axes; only its part more than 10 cm below the neck, which no
// arm's capsule reaches), the spine turned 0.4 rad about the vertical at the
// start, and no landmark that sees the turn (the head, neck, knees and feet
// only). A capsule torso is round about its axis and stays turned;
// FitOptions::trunk_half_flat_m's flat torso, its radius measured as the
// T-pose measures it, turns back within 0.1 rad.
TEST(Fit, FlatTrunkSeesItsTurnACapsuleDoesNot) {
  BodyDimensions d = Dims();
  const PostureParams truth = RestPosture({0.3, -0.2, 0.98}, 0.8);
  const ModelPose want = ForwardKinematics(d, truth);
  std::vector<Eigen::Vector3f> blob;
  const Capsule& torso = want.capsules[kTorso - 1];
  const Eigen::Vector3d up = (torso.b - torso.a).normalized();
  const Eigen::Vector3d side = FlatTrunkLateral(want, 0), fwd = up.cross(side);
  for (double at = 0; at <= (torso.b - torso.a).norm() - 0.1; at += 0.02)
    for (int k = 0; k < 24; ++k) {
      const double a = k * M_PI / 12;
      blob.push_back(
          (torso.a + up * at + side * (0.17 * std::cos(a)) + fwd * (0.10 * std::sin(a)))
              .cast<float>());
    }
  const double half_width = 0.07;
  d.flat_radius = MeasureFlatTrunkRadii(d, want, half_width, blob);
  // The rectangle's 0.07 m plus the radius make about the chest's half-width.
  EXPECT_NEAR(d.flat_radius[0], 0.10, 0.02);
  EXPECT_EQ(d.flat_radius[1], BodyDimensions().flat_radius[1]);  // no pelvis points
  LandmarkTargets t = ExactTargets(d, truth);
  for (int l = 0; l < kNumModelLandmarks; ++l)
    t.valid[l] = l == kLmHead || l == kLmLFoot || l == kLmRFoot ||
                 l == kNumPrimary + kLmNeck || l == kNumPrimary + kLmLKnee ||
                 l == kNumPrimary + kLmRKnee;
  PostureParams start = truth;
  start[kDofSpine + 2] += 0.4;
  auto torso_turn = [&](const PostureParams& q) {
    const Eigen::Vector3d a = FlatTrunkLateral(ForwardKinematics(d, q), 0);
    return std::acos(std::clamp(a.dot(side), -1.0, 1.0));
  };
  ASSERT_GT(torso_turn(start), 0.39);
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  FitOptions o = LandmarkFitOptions();
  o.surface_weight = 2;
  o.surface_samples = static_cast<int>(blob.size());
  PostureParams q = start;
  FitPosture(d, pairs, t, o, &q, nullptr, &blob);
  EXPECT_GT(torso_turn(q), 0.3) << "a capsule torso should not see its turn";
  o.trunk_half_flat_m = half_width;
  q = start;
  const FitSummary s = FitPosture(d, pairs, t, o, &q, nullptr, &blob);
  EXPECT_TRUE(s.usable()) << s.BriefReport();
  EXPECT_LT(torso_turn(q), 0.1) << s.BriefReport();
}

// A bent left elbow (SomePosture's, 0.9 rad) whose ring lies 5 cm up the
// upper arm from the joint, on its axis, as the geodesic puts a bent elbow's
// ring: pulled onto the joint (the paper, share 1) it drags the elbow up the
// arm, and the shoulder and the trunk with it; on the arm (share 0) it costs
// nothing where it is, and the elbow and the shoulder stay within 1 cm. And
// the ring on the arm still turns the arm: with the left shoulder's first
// angle 0.6 rad off at the start (the elbow over 10 cm off) and the ring at
// its true place, share 0 brings the elbow and the hand back within 2 cm.
TEST(Fit, ElbowRingOnTheArmNeitherDragsTheElbowNorLosesItsSwing) {
  const BodyDimensions d = Dims();
  const PostureParams truth = SomePosture();
  const ModelPose want = ForwardKinematics(d, truth);
  ASSERT_LT(truth[kDofLElbow], -0.5);  // bent
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  LandmarkTargets t = ExactTargets(d, truth);
  Eigen::Vector3d& ring = t.position[kNumPrimary + kLmLElbow];
  ring += 0.05 * (want.joints[kJLShoulder] - want.joints[kJLElbow]).normalized();
  auto moved = [&](const PostureParams& q, int joint) {
    return JointMoved(d, q, want, joint);
  };
  FitOptions o = LandmarkFitOptions();
  PostureParams q = truth;
  FitPosture(d, pairs, t, o, &q);
  EXPECT_GT(moved(q, kJLElbow), 0.02) << "the paper's pull should drag the elbow";
  o.elbow_ring_along_share = 0;
  q = truth;
  FitSummary s = FitPosture(d, pairs, t, o, &q);
  EXPECT_TRUE(s.usable()) << s.BriefReport();
  EXPECT_LT(moved(q, kJLElbow), 0.01);
  EXPECT_LT(moved(q, kJLShoulder), 0.01);
  const LandmarkTargets exact = ExactTargets(d, truth);
  PostureParams start = truth;
  start[kDofLShoulder + 0] += 0.6;
  const double elbow_off = moved(start, kJLElbow);
  ASSERT_GT(elbow_off, 0.1);
  q = start;
  s = FitPosture(d, pairs, exact, o, &q);
  EXPECT_TRUE(s.usable()) << s.BriefReport();
  EXPECT_LT(moved(q, kJLElbow), 0.02) << "from " << elbow_off;
  EXPECT_LT(moved(q, kJLHand), 0.02);
  // FitOptions::elbow_ring_min_bend_rad: an elbow bent less than it in the
  // start posture keeps the paper's pull (the residuals are the landmark
  // fit's), one bent more does not.
  o.elbow_ring_min_bend_rad = 0.5;
  ExpectOnlyTheBentElbowLeavesThePapersResiduals(d, pairs, t, o, truth);
}

// FitOptions::bent_elbow_ring_weight: the bent left elbow's ring 10 cm up
// its upper arm (where the geodesic cuts the inside of a bend at a contact),
// every other landmark exact. At the paper's weight the fit drags the elbow
// up the arm and turns the trunk to carry the shoulder away from the ring; at
// the default weight the shoulders and the elbow move less than 0.4 as far,
// and the other hand, the head and the feet stay within 1 cm. The ring's residual is the
// weight times the joint's distance; an elbow straighter than elbow_ring_min_bend_rad at
// the start keeps the paper's weight.
TEST(Fit, ABentElbowsRingPullsLessAndTurnsTheTrunkLess) {
  const BodyDimensions d = Dims();
  const PostureParams truth = SomePosture();
  const ModelPose want = ForwardKinematics(d, truth);
  ASSERT_LT(truth[kDofLElbow], -FitOptions().elbow_ring_min_bend_rad);  // bent
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  LandmarkTargets t = ExactTargets(d, truth);
  const int ring = kNumPrimary + kLmLElbow;
  t.position[ring] +=
      0.10 * (want.joints[kJLShoulder] - want.joints[kJLElbow]).normalized();
  auto fit = [&](const FitOptions& o) { return FitFrom(d, pairs, t, o, truth); };
  auto moved = [&](const PostureParams& q, int joint) {
    return JointMoved(d, q, want, joint);
  };
  const FitOptions paper = LandmarkFitOptions();
  ASSERT_EQ(paper.bent_elbow_ring_weight, 1.0);
  const PostureParams q_paper = fit(paper);
  FitOptions light = paper;
  light.bent_elbow_ring_weight = FitOptions().bent_elbow_ring_weight;
  ASSERT_LT(light.bent_elbow_ring_weight, 1.0);
  const PostureParams q_light = fit(light);
  // The paper's weight turns the trunk: both shoulders move (6.8 and 5.1 cm
  // measured); the default's moves them and the elbow a quarter as far.
  EXPECT_GT(moved(q_paper, kJLShoulder), 0.04);
  EXPECT_GT(moved(q_paper, kJRShoulder), 0.03)
      << "the paper's pull should turn the trunk";
  EXPECT_GT(moved(q_paper, kJLElbow), 0.04) << "and drag the elbow";
  for (int j : {kJLShoulder, kJRShoulder, kJLElbow})
    EXPECT_LT(moved(q_light, j), 0.4 * moved(q_paper, j)) << JointName(j);
  for (int j : {kJRHand, kJHead, kJLFoot, kJRFoot})
    EXPECT_LT(moved(q_light, j), 0.01) << JointName(j);
  // The residuals: the ring's is the weight times the elbow joint's offset.
  const std::vector<double> r = FitResiduals(d, pairs, t, light, truth, truth);
  const Eigen::Vector3d off = want.joints[kJLElbow] - t.position[ring];
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(r[3 * ring + c], light.bent_elbow_ring_weight * off[c], 1e-12) << c;
  ExpectOnlyTheBentElbowLeavesThePapersResiduals(d, pairs, t, light, truth);
}

// FitOptions::head_on_sphere: the head's extremum on the face, 8 cm in front
// of the head's axis and a radius from the head capsule's axis end (where the
// refined graph puts it when crossed forearms cover the chest), every other
// landmark exact. Pulled onto the head's top it tilts the head forward (the
// Head joint 5.4 cm off, measured); on the head's sphere it is where that
// sphere is, and the head stays within 1 cm (0.9 mm). At the top of the head
// the residuals are the paper's.
TEST(Fit, AHeadExtremumOnTheFaceDoesNotTiltTheHeadOnItsSphere) {
  const BodyDimensions d = Dims();
  const PostureParams truth = SomePosture();
  const ModelPose want = ForwardKinematics(d, truth);
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  LandmarkTargets t = ExactTargets(d, truth);
  const Eigen::Vector3d centre = want.capsules[kHead - 1].b;  // the sphere's
  const Eigen::Vector3d up = (want.landmarks[kLmHead] - centre).normalized();
  // Ahead: left (the hips' line) cross up, x = y cross z.
  const Eigen::Vector3d left = want.joints[kJLHip] - want.joints[kJRHip];
  const Eigen::Vector3d ahead = left.cross(up).normalized();
  const double r = d.radius[kHead];
  ASSERT_GT(r, 0.05);
  const double along = std::sqrt(r * r - 0.08 * 0.08);  // 8 cm ahead, on the sphere
  t.position[kLmHead] = centre + 0.08 * ahead + along * up;
  FitOptions o = LandmarkFitOptions();
  ASSERT_FALSE(o.head_on_sphere);
  const PostureParams top = FitFrom(d, pairs, t, o, truth);
  EXPECT_GT(JointMoved(d, top, want, kJHead), 0.03) << "the top pulled to the face";
  o.head_on_sphere = true;
  // The capsule's top sphere (the next test: the sphere about the centre).
  o.head_sphere_at_centre = false;
  const PostureParams sphere = FitFrom(d, pairs, t, o, truth);
  EXPECT_LT(JointMoved(d, sphere, want, kJHead), 0.01);
  for (int j : {kJNeck, kJLHand, kJRHand, kJLFoot, kJRFoot})
    EXPECT_LT(JointMoved(d, sphere, want, j), 0.01) << JointName(j);
  // The residual: the sphere's point nearest the target, minus the target.
  LandmarkTargets crown = ExactTargets(d, truth);
  crown.position[kLmHead] += 0.04 * up;  // above the top, on the axis
  FitOptions paper = LandmarkFitOptions();
  const std::vector<double> rp = FitResiduals(d, pairs, crown, paper, truth, truth);
  const std::vector<double> rs = FitResiduals(d, pairs, crown, o, truth, truth);
  ASSERT_EQ(rp.size(), rs.size());
  for (size_t k = 0; k < rp.size(); ++k) EXPECT_NEAR(rs[k], rp[k], 1e-9) << k;
  const std::vector<double> rf = FitResiduals(d, pairs, t, o, truth, truth);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(rf[c], 0.0, 1e-9) << c;
}

// FitOptions::head_sphere_at_centre: the head's extremum is the head's point
// geodesically farthest from the body centre, on the top of the head but not
// always at the crown (synthetic tpose seed 1, frame set 40: 3.9 cm behind
// and 2.3 cm beside the head's axis, 12.0 cm from the truth Head joint). The
// top of a head is about as far from the head's centre all round as the
// crown is, half the head's height, more than the head capsule's radius (the
// median sideways distance of its points, 8.5 cm here) plus the capsule
// axis's end above the centre. An extremum on that dome off the crown pulls
// the capsule's top sphere toward it; the sphere about the Head joint, of
// radius the joint's depth below the top, holds the head where it is
// (measured 30-60 degrees from the crown, behind and ahead: the Head joint
// 6-16 mm off on the capsule's sphere, 0.6-1.8 mm on the centre's; the
// other landmarks leave it a little freedom). At the crown the two residuals
// are the same.
TEST(Fit, AnExtremumOffTheCrownOnTheHeadsCentreSphereLeavesTheHeadInPlace) {
  BodyDimensions d = Dims();
  d.radius[kHead] = 0.085;
  const PostureParams truth = SomePosture();
  const ModelPose want = ForwardKinematics(d, truth);
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  const HeadAxes h = HeadAxesOf(want);
  const Eigen::Vector3d &centre = h.centre, &up = h.up, &ahead = h.ahead;
  const double half_height = d.head_centre_below_top;
  ASSERT_NEAR((want.landmarks[kLmHead] - centre).norm(), half_height, 1e-9);
  ASSERT_GT(half_height, d.radius[kHead] + 0.02);
  ASSERT_TRUE(FitOptions().head_on_sphere && FitOptions().head_sphere_at_centre);
  FitOptions capsule = LandmarkFitOptions();
  capsule.head_on_sphere = true;
  capsule.head_sphere_at_centre = false;
  FitOptions at_centre = capsule;
  at_centre.head_sphere_at_centre = true;
  for (const double from_crown_deg : {30.0, 45.0, 60.0})
    for (const double toward : {-1.0, 1.0}) {  // behind, ahead
      SCOPED_TRACE(testing::Message() << from_crown_deg << " deg, " << toward);
      const double a = from_crown_deg * M_PI / 180;
      LandmarkTargets t = ExactTargets(d, truth);
      t.position[kLmHead] =
          centre + half_height * (std::sin(a) * toward * ahead + std::cos(a) * up);
      const double moved_capsule =
          JointMoved(d, FitFrom(d, pairs, t, capsule, truth), want, kJHead);
      const double moved_centre =
          JointMoved(d, FitFrom(d, pairs, t, at_centre, truth), want, kJHead);
      EXPECT_LT(moved_centre, 0.003);
      EXPECT_GT(moved_capsule, moved_centre + 0.003);
    }
  // The crown: the residuals of the two spheres are the same (zero) at the truth.
  const LandmarkTargets crown = ExactTargets(d, truth);
  const std::vector<double> rc = FitResiduals(d, pairs, crown, capsule, truth, truth);
  const std::vector<double> rs = FitResiduals(d, pairs, crown, at_centre, truth, truth);
  ASSERT_EQ(rc.size(), rs.size());
  for (size_t k = 0; k < rc.size(); ++k) EXPECT_NEAR(rs[k], rc[k], 1e-9) << k;
}

// FitOptions::head_centroid_weight: the points labelled head hold the Head
// joint across the head's axis. The head is an ellipsoid about the truth's
// Head joint (12 cm up, 10 cm forward, 8 cm sideways: not the model's sphere
// or capsule), seen down to 5 cm below the joint; its extremum is on the
// face, 13.5 cm from the joint, and the neck's ring 2 cm ahead of the neck
// (as where the refined graph moves the extremum to the front of the head).
// Without the term the fitted Head goes forward with them, more than 2 cm
// (measured: 2.7 cm); with it, it stays within 1.5 cm of the truth and at
// most half as far (measured: 1.1 cm; the neck's ring, which the term does
// not move, still tilts the neck). Labels of another segment or subject
// and too few points leave the term out; labels for another number of
// points are an error.
TEST(Fit, ThePointsLabelledHeadHoldTheHeadOverThem) {
  const BodyDimensions d = Dims();
  const PostureParams truth = SomePosture();
  const ModelPose want = ForwardKinematics(d, truth);
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  const HeadAxes h = HeadAxesOf(want);
  const Eigen::Vector3d &centre = h.centre, &up = h.up, &ahead = h.ahead, &left = h.left;
  std::vector<Eigen::Vector3f> blob;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 20; ++j) {
      const double az = 2 * M_PI * i / 40, el = M_PI * (j + 0.5) / 20 - M_PI / 2;
      const Eigen::Vector3d p =
          centre + 0.12 * std::sin(el) * up +
          std::cos(el) * (0.10 * std::cos(az) * ahead + 0.08 * std::sin(az) * left);
      if ((p - centre).dot(up) > -0.05) blob.push_back(p.cast<float>());
    }
  LandmarkTargets t = ExactTargets(d, truth);
  const double a = 50 * M_PI / 180;
  t.position[kLmHead] = centre + 0.135 * (std::sin(a) * ahead + std::cos(a) * up);
  t.position[kNumPrimary + kLmNeck] += 0.02 * ahead;
  FitOptions o;
  o.surface_weight = 0;  // the landmarks and the head's points alone
  ASSERT_EQ(o.head_centroid_weight, 1.0) << "the default the figures were measured at";
  auto fit = [&](const FitOptions& options, const std::vector<int>* labels) {
    PostureParams q = truth;
    const FitSummary s = FitPosture(d, pairs, t, options, &q, nullptr, &blob, labels);
    EXPECT_TRUE(s.usable()) << s.BriefReport();
    return JointMoved(d, q, want, kJHead);
  };
  const std::vector<int> head(blob.size(), LabelOf(0, kHead));
  const double held = fit(o, &head);
  EXPECT_LT(held, 0.015);
  FitOptions off = o;
  off.head_centroid_weight = 0;
  const double free = fit(off, &head);
  EXPECT_GT(free, 0.02);
  EXPECT_GT(free, 2 * held);
  // No label, another segment's, another subject's head, too few points: no term.
  const std::vector<int> torso(blob.size(), LabelOf(0, kTorso));
  const std::vector<int> other(blob.size(), LabelOf(1, kHead));
  EXPECT_EQ(fit(o, nullptr), free);
  EXPECT_EQ(fit(o, &torso), free);
  EXPECT_EQ(fit(o, &other), free);
  FitOptions many = o;
  many.head_centroid_min_points = static_cast<int>(blob.size()) + 1;
  EXPECT_EQ(fit(many, &head), free);
  // The residuals: 3 more with the term, the others the same.
  const std::vector<double> with =
      FitResiduals(d, pairs, t, o, truth, truth, &blob, &head);
  const std::vector<double> without =
      FitResiduals(d, pairs, t, off, truth, truth, &blob, &head);
  ASSERT_EQ(with.size(), without.size() + 3);
  // Labels for another number of points: an error, with or without the surface term.
  const std::vector<int> fewer(blob.size() - 1, LabelOf(0, kHead));
  EXPECT_THROW(FitResiduals(d, pairs, t, o, truth, truth, &blob, &fewer),
               std::invalid_argument);
}

// FitOptions::toe_angle_deg: each foot's extremum on its toe sphere, at the
// option's angle from the foot's axis toward the foot's top (the top front
// of the toes, where the visible foot ends when the sole is hidden against
// the floor), every other landmark exact. Pulled onto the toe tip it lifts
// the foot's front and drags the Foot joints off (measured at the default
// 45 degrees: 2.1 and 2.2 cm; at 90: 3.8 cm); onto its own point of the toe sphere
// it is where that point is, and the feet and ankles stay within 5 mm
// (measured: at most 1.7 mm). At 0 the residuals are the paper's.
TEST(Fit, AToeExtremumOnTopOfTheToesDoesNotLiftTheFoot) {
  const BodyDimensions d = Dims();
  const PostureParams truth = SomePosture();
  const ModelPose want = ForwardKinematics(d, truth);
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  ASSERT_EQ(LandmarkFitOptions().toe_angle_deg, 0.0);
  for (double angle : {FitOptions().toe_angle_deg, 90.0}) {
    SCOPED_TRACE(angle);
    ASSERT_GT(angle, 0.0);
    LandmarkTargets t = ExactTargets(d, truth);
    const double a = angle * M_PI / 180;
    for (int side = 0; side < 2; ++side) {
      const int ft = side ? kRFoot : kLFoot;
      const Capsule& foot = want.capsules[ft - 1];
      const Eigen::Vector3d knee = want.capsules[ft - 2].a;
      const Eigen::Vector3d along = (foot.b - foot.a).normalized();
      Eigen::Vector3d up = knee - foot.a;
      up = (up - up.dot(along) * along).normalized();
      ASSERT_GT(up.z(), 0.5) << "the foot's top faces up in this posture";
      t.position[kLmLFoot + side] =
          foot.b + d.radius[ft] * (std::cos(a) * along + std::sin(a) * up);
    }
    FitOptions o = LandmarkFitOptions();
    const PostureParams tip = FitFrom(d, pairs, t, o, truth);
    for (int j : {kJLFoot, kJRFoot})
      EXPECT_GT(JointMoved(d, tip, want, j), 0.015)
          << JointName(j) << ": the tip pulled up";
    o.toe_angle_deg = angle;
    const PostureParams top = FitFrom(d, pairs, t, o, truth);
    for (int j : {kJLFoot, kJRFoot, kJLAnkle, kJRAnkle})
      EXPECT_LT(JointMoved(d, top, want, j), 0.005) << JointName(j);
    for (int j : {kJHead, kJLHand, kJRHand, kJPelvis})
      EXPECT_LT(JointMoved(d, top, want, j), 0.01) << JointName(j);
    // The residuals: zero on the sphere's point; the paper's at angle 0,
    // whatever the targets.
    const std::vector<double> rt = FitResiduals(d, pairs, t, o, truth, truth);
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(rt[3 * kLmLFoot + c], 0.0, 1e-9) << c;
    const std::vector<double> rp =
        FitResiduals(d, pairs, t, LandmarkFitOptions(), truth, truth);
    for (int side = 0; side < 2; ++side)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(rp[3 * (kLmLFoot + side) + c],
                    want.landmarks[kLmLFoot + side][c] - t.position[kLmLFoot + side][c],
                    1e-9)
            << side << " " << c;
  }
}

// LandmarkTargets::hand_on_axis: a hand's extremum 0.4 of the way from the
// wrist (the fingers joined to a part they rest on), its arm's rings gated.
// Pulled onto the tip it drags the hand back; pulled onto the hand's axis the
// arm stays where it is.
TEST(Fit, AHandTargetOnTheAxisDoesNotDragTheTipOntoIt) {
  const BodyDimensions d = Dims();
  const PostureParams truth = SomePosture();
  const ModelPose want = ForwardKinematics(d, truth);
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  LandmarkTargets t = ExactTargets(d, truth);
  t.valid[kNumPrimary + kLmLWrist] = t.valid[kNumPrimary + kLmLElbow] = false;
  const Eigen::Vector3d w = want.joints[kJLWrist], tip = want.landmarks[kLmLHand];
  ASSERT_GT((tip - w).norm(), 0.15);
  t.position[kLmLHand] = w + 0.4 * (tip - w);
  auto moved = [&](const PostureParams& q, int joint) {
    return JointMoved(d, q, want, joint);
  };
  const FitOptions o = LandmarkFitOptions();
  PostureParams q = truth;
  ASSERT_TRUE(FitPosture(d, pairs, t, o, &q).usable());
  EXPECT_GT(moved(q, kJLHand), 0.05) << "the tip pulled onto the point drags the hand";
  t.hand_on_axis[0] = true;
  q = truth;
  const FitSummary s = FitPosture(d, pairs, t, o, &q);
  EXPECT_TRUE(s.usable()) << s.BriefReport();
  for (int j : {kJLHand, kJLWrist, kJLShoulder})
    EXPECT_LT(moved(q, j), 0.01) << JointName(j);
  EXPECT_LT(moved(q, kJLElbow), 0.02) << "no ring holds the elbow's swing";
  // At the tip the two residuals are the same.
  LandmarkTargets exact = ExactTargets(d, truth), exact_on_axis = exact;
  exact_on_axis.hand_on_axis = {true, true};
  EXPECT_EQ(FitResiduals(d, pairs, exact, o, truth, truth),
            FitResiduals(d, pairs, exact_on_axis, o, truth, truth));
}

// Both forearms folded across the front of the chest at shoulder height,
// the left hand over the right forearm, `lift` rad raising the left arm.
PostureParams CrossedArms(double lift) {
  PostureParams q = RestPosture({0, 0, 0.98}, 0);
  q[kDofLShoulder + 2] = -1.2;
  q[kDofLElbow] = -2.0;
  q[kDofRShoulder + 2] = 1.2;
  q[kDofRElbow] = 2.0;
  q[kDofLShoulder + 1] = -lift;
  return q;
}

TEST(Fit, IntersectionTermLeavesOutTheArmsPairsOnly) {
  const BodyDimensions d = Dims();
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  FitOptions paper;
  paper.intersection_between_arms = true;
  EXPECT_EQ(IntersectionTermPairs(pairs, paper), pairs);
  const auto kept = IntersectionTermPairs(pairs, FitOptions());
  int arms = 0;
  for (const auto& [i, j] : pairs) arms += IsArmSegment(i) && IsArmSegment(j);
  ASSERT_GT(arms, 0) << "the rest pose must have arm pairs";
  EXPECT_EQ(kept.size() + arms, pairs.size());
  for (const auto& [i, j] : kept)
    EXPECT_FALSE(IsArmSegment(i) && IsArmSegment(j)) << i << " " << j;
  // An arm against the trunk stays in the term.
  EXPECT_NE(std::find(kept.begin(), kept.end(), std::pair<int, int>(kTorso, kLForearm)),
            kept.end());
  // So does the landmark fit's eq. (1).
  EXPECT_EQ(IntersectionTermPairs(pairs, LandmarkFitOptions()), pairs);
}

TEST(Fit, CrossedArmsRestingOnEachOtherKeepTheirLandmarks) {
  const BodyDimensions d = Dims();
  const PostureParams truth = CrossedArms(0.0);
  // The capsules of arms resting on each other intersect.
  ASSERT_LT(Gap(d, truth, kLHand, kRForearm), -0.05);
  const ModelPose want = ForwardKinematics(d, truth);
  const auto pairs = IntersectionPairs(d, RestPosture({0, 0, 1}, 0));
  auto off = [&](const PostureParams& q, int joint) {
    return (ForwardKinematics(d, q).joints[joint] - want.joints[joint]).norm();
  };
  // Eq. (1) with every pair pushes them apart, off their exact landmarks.
  FitOptions paper;
  paper.intersection_between_arms = true;
  PostureParams q = truth;
  FitPosture(d, pairs, ExactTargets(d, truth), paper, &q);
  EXPECT_GT(std::max(off(q, kJLHand), off(q, kJRHand)), 0.015);
  // Without the arms' pairs they stay on their landmarks, with the left arm
  // at the crossing's height, above it and below it.
  for (double lift : {0.0, 0.15, -0.15}) {
    const PostureParams at = CrossedArms(lift);
    const ModelPose w = ForwardKinematics(d, at);
    q = at;
    const FitSummary s = FitPosture(d, pairs, ExactTargets(d, at), FitOptions(), &q);
    EXPECT_TRUE(s.usable()) << s.BriefReport();
    const ModelPose got = ForwardKinematics(d, q);
    for (int j : {kJLHand, kJRHand, kJLWrist, kJRWrist, kJLElbow, kJRElbow})
      EXPECT_LT((got.joints[j] - w.joints[j]).norm(), 0.002)
          << JointName(j) << " " << lift;
  }
}

TEST(Fit, SummaryStartsPessimisticAndBadOptionsThrow) {
  FitSummary s;
  EXPECT_FALSE(s.usable());
  FitOptions bad;
  bad.max_iterations = 0;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("max_iterations"), std::string::npos);
  PostureParams q = RestPosture({0, 0, 1}, 0);
  EXPECT_THROW(FitPosture(Dims(), {}, LandmarkTargets(), bad, &q), OptionError);
  // The terms beyond eq. (1): each bad value names its option.
  const std::vector<std::pair<std::string, std::function<void(FitOptions*)>>> cases = {
      {"surface_weight", [](FitOptions* o) { o->surface_weight = -1; }},
      {"surface_weight", [](FitOptions* o) { o->surface_weight = std::nan(""); }},
      {"surface_samples", [](FitOptions* o) { o->surface_samples = 0; }},
      {"surface_rule", [](FitOptions* o) { o->surface_rule = "nearest"; }},
      {"wrist_straight_weight", [](FitOptions* o) { o->wrist_straight_weight = -1; }},
      {"trunk_temporal_weight", [](FitOptions* o) { o->trunk_temporal_weight = -1; }},
      {"trunk_half_flat_m", [](FitOptions* o) { o->trunk_half_flat_m = -0.01; }},
      {"elbow_ring_along_share", [](FitOptions* o) { o->elbow_ring_along_share = 1.5; }},
      {"bent_elbow_ring_weight", [](FitOptions* o) { o->bent_elbow_ring_weight = -0.1; }},
      {"toe_angle_deg", [](FitOptions* o) { o->toe_angle_deg = -1; }},
      {"toe_angle_deg", [](FitOptions* o) { o->toe_angle_deg = 91; }},
      {"toe_angle_deg", [](FitOptions* o) { o->toe_angle_deg = std::nan(""); }},
      {"elbow_ring_min_bend_rad", [](FitOptions* o) { o->elbow_ring_min_bend_rad = -1; }},
      {"trunk_half_flat_m", [](FitOptions* o) { o->trunk_half_flat_m = 0.3; }},
      {"landmark_loss_m", [](FitOptions* o) { o->landmark_loss_m = -0.1; }},
      {"landmark_loss_m", [](FitOptions* o) { o->landmark_loss_m = std::nan(""); }},
  };
  for (const auto& [name, set] : cases) {
    FitOptions o = LandmarkFitOptions();
    set(&o);
    std::string w;
    EXPECT_FALSE(o.Check(&w)) << name;
    EXPECT_NE(w.find(name), std::string::npos) << w;
  }
}

}  // namespace
}  // namespace mkpose
