#include "mkpose/geodesic/landmarks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>

#include "mkpose/geodesic/agex.h"
#include "mkpose/geometry/body.h"
#include "mkpose/util/options.h"
#include "test_body.h"

namespace mkpose {
namespace {

using test::BodyCloud;
using test::MakeTestBody;

struct Frame {
  BodyCloud body;
  Graph graph;
  AgexResult agex;
};

Frame Make(const test::TestPose& pose) {
  Frame f{MakeTestBody(pose), {}, {}};
  f.graph = BuildNaiveGraph(f.body.points, GraphOptions());
  f.agex = FindAgex(f.body.points, f.graph, AgexOptions());
  return f;
}

// Label l's vertex is within `tol` of its own true extremity.
void ExpectLabels(const Frame& f, const std::array<int, kNumPrimary>& v, double tol,
                  const std::string& what) {
  const auto tips = f.body.tips();
  for (int l = 0; l < kNumPrimary; ++l) {
    ASSERT_GE(v[l], 0) << PrimaryName(l) << " " << what;
    EXPECT_LT((f.body.points[v[l]].cast<double>() - tips[l]).norm(), tol)
        << PrimaryName(l) << " " << what;
  }
}

TEST(Landmarks, TPoseLabelsLeftAndRightForAnyFacingDirection) {
  for (int k = 0; k < 8; ++k) {
    const double yaw = -M_PI + k * M_PI / 4 + 0.1;
    for (double height : {1.55, 1.95}) {
      test::TestPose pose = test::TPose(height, yaw);
      pose.position = {std::cos(3.0 * k), std::sin(2.0 * k)};
      const Frame f = Make(pose);
      TPoseLabelling t;
      std::string why;
      ASSERT_TRUE(LabelTPose(f.body.points, f.agex.extrema, TPoseOptions(), &t, &why))
          << why << " yaw " << yaw;
      ExpectLabels(f, t.vertex, 0.08, "yaw " + std::to_string(yaw));
      EXPECT_GT(t.forward.cast<double>().dot(f.body.forward), 0.95);
      EXPECT_NEAR(t.height_m, height, 0.04);
      EXPECT_NEAR(t.floor_z_m, 0, 0.03);
      const Eigen::Vector3d pelvis = f.body.joints[kJPelvis];
      EXPECT_LT(
          std::hypot(t.trunk_centre.x() - pelvis.x(), t.trunk_centre.y() - pelvis.y()),
          0.03);
    }
  }
}

TEST(Landmarks, OtherPosesAreNotTPoses) {
  for (const auto& pose : {test::ArmsDown(), test::RightHandRaised(), test::Wave(1.0)}) {
    const Frame f = Make(pose);
    TPoseLabelling t;
    std::string why;
    EXPECT_FALSE(LabelTPose(f.body.points, f.agex.extrema, TPoseOptions(), &t, &why));
    EXPECT_FALSE(why.empty());
  }
  // Arms straight out to the side, not to the front: left/right is ambiguous
  // from the arms; only the feet's forward offset is left, and a strict
  // threshold refuses it.
  test::TestPose side = test::TPose();
  side.l_upper_arm = side.l_forearm = side.l_hand = {0, 1, 0};
  side.r_upper_arm = side.r_forearm = side.r_hand = {0, -1, 0};
  const Frame f = Make(side);
  TPoseOptions strict;
  strict.min_forward_offset_m = 0.5;
  TPoseLabelling t;
  std::string why;
  EXPECT_FALSE(LabelTPose(f.body.points, f.agex.extrema, strict, &t, &why));
  EXPECT_NE(why.find("left and right"), std::string::npos);
}

TEST(Landmarks, TrackingKeepsLabelsThroughAWaveAndATurn) {
  const double yaw0 = 2.2;
  Frame f = Make(test::TPose(1.75, yaw0));
  TPoseLabelling t;
  ASSERT_TRUE(LabelTPose(f.body.points, f.agex.extrema, TPoseOptions(), &t, nullptr));
  std::array<Eigen::Vector3f, kNumPrimary> prev;
  for (int l = 0; l < kNumPrimary; ++l) prev[l] = f.body.points[t.vertex[l]];
  auto step = [&](const test::TestPose& pose, const std::string& what) {
    f = Make(pose);
    const auto v = LabelByTracking(f.body.points, f.agex.extrema, prev, 0.35);
    ExpectLabels(f, v, 0.08, what);
    for (int l = 0; l < kNumPrimary; ++l)
      if (v[l] >= 0) prev[l] = f.body.points[v[l]];
  };
  for (int k = 1; k <= 8; ++k)
    step(test::Wave(k / 8.0, 1.75, yaw0), "wave " + std::to_string(k));
  for (int k = 7; k >= 0; --k)
    step(test::Wave(k / 8.0, 1.75, yaw0), "wave " + std::to_string(k));
  for (int k = 1; k <= 12; ++k)
    step(test::TPose(1.75, yaw0 + k * 0.15), "turn " + std::to_string(k));
}

TEST(Landmarks, TrackingLeavesFarLabelsUnassigned) {
  const Frame f = Make(test::TPose());
  std::array<Eigen::Vector3f, kNumPrimary> predicted;
  const auto tips = f.body.tips();
  for (int l = 0; l < kNumPrimary; ++l) predicted[l] = tips[l].cast<float>();
  predicted[kLmRHand] += Eigen::Vector3f(0, 0, 0.8f);  // the model expects it far away
  const auto v = LabelByTracking(f.body.points, f.agex.extrema, predicted, 0.35);
  EXPECT_EQ(v[kLmRHand], -1);
  EXPECT_GE(v[kLmLHand], 0);
  EXPECT_GE(v[kLmHead], 0);
}

// Two hand extrema 4 cm apart are one hand seen twice: the label nearer its
// prediction keeps its extremum, the other is left unassigned; hands farther
// apart, feet alike, one hand unassigned or the rule off change nothing.
TEST(Landmarks, CoincidentHandExtremaAreOneHand) {
  // Head, two tips of one hand 4 cm apart, a third point 20 cm away, feet
  // 4 cm apart.
  const std::vector<Eigen::Vector3f> points = {
      {0, 0, 1.75}, {0.4f, 0.00f, 1.0f}, {0.4f, 0.04f, 1.0f}, {0.4f, 0.24f, 1.0f},
      {0.2f, 0.00f, 0.05f}, {0.2f, 0.04f, 0.05f}};
  std::array<Eigen::Vector3f, kNumPrimary> predicted;
  for (int l = 0; l < kNumPrimary; ++l) predicted[l] = points[l == 0 ? 0 : l + (l > 2)];
  predicted[kLmLHand] = {0.4f, 0.10f, 1.0f};   // 6 cm from point 2
  predicted[kLmRHand] = {0.4f, -0.10f, 1.0f};  // 10 cm from point 1
  const std::array<int, kNumPrimary> both = {0, 2, 1, 4, 5};
  std::array<int, kNumPrimary> v = both;
  DropCoincidentHands(points, predicted, 0.12, &v);
  EXPECT_EQ(v[kLmLHand], 2);
  EXPECT_EQ(v[kLmRHand], -1);
  EXPECT_EQ(v[kLmHead], 0);
  EXPECT_EQ(v[kLmLFoot], 4);  // feet 4 cm apart are not the rule's business
  EXPECT_EQ(v[kLmRFoot], 5);
  // The right hand's prediction nearer: the left label goes.
  v = both;
  predicted[kLmRHand] = {0.4f, -0.02f, 1.0f};
  DropCoincidentHands(points, predicted, 0.12, &v);
  EXPECT_EQ(v[kLmLHand], -1);
  EXPECT_EQ(v[kLmRHand], 1);
  // 20 cm apart: two hands.
  v = {0, 3, 1, 4, 5};
  DropCoincidentHands(points, predicted, 0.12, &v);
  EXPECT_EQ(v, (std::array<int, kNumPrimary>{0, 3, 1, 4, 5}));
  // Off, or one hand already unassigned.
  v = both;
  DropCoincidentHands(points, predicted, 0.0, &v);
  EXPECT_EQ(v, both);
  v = {0, -1, 1, 4, 5};
  DropCoincidentHands(points, predicted, 0.12, &v);
  EXPECT_EQ(v, (std::array<int, kNumPrimary>{0, -1, 1, 4, 5}));
}

// Where the hands cross, each hand's prediction (the last posture) lies nearer
// the other hand's tip: nearness alone swaps them; the vote's labels on the
// tips keep each with its own hand. An extremum the vote calls an upper arm
// (an elbow that stuck out while the hand lay on the other arm) is no hand.
TEST(Landmarks, TrackingWithLabelsKeepsCrossingHandsApart) {
  // 0 head, 1 the left hand's tip (now on the right, y < 0), 2 the right
  // hand's, 3 and 4 the feet, 5 a left elbow; 6 and 7 next to tip 1.
  const std::vector<Eigen::Vector3f> points = {
      {0, 0, 1.75},         {0.4f, -0.05f, 1.0f}, {0.4f, 0.05f, 1.0f},
      {0.2f, 0.1f, 0.05f},  {0.2f, -0.1f, 0.05f}, {0.1f, 0.35f, 1.2f},
      {0.4f, -0.07f, 1.0f}, {0.4f, -0.03f, 1.0f}};
  const Graph graph = BuildNaiveGraph(points, GraphOptions());  // 5 cm: 1, 6, 7 joined
  ASSERT_EQ(graph.degree(1), 2);
  std::array<Eigen::Vector3f, kNumPrimary> predicted = {points[0], points[1], points[2],
                                                        points[3], points[4]};
  // The last posture's hands, lagging: each still on its own side of the
  // midline, nearer the other hand's tip than its own.
  predicted[kLmLHand] = {0.4f, 0.01f, 1.0f};
  predicted[kLmRHand] = {0.4f, -0.01f, 1.0f};
  const std::vector<int> extrema = {0, 1, 2, 3, 4};
  // Nearness alone: the left label takes the tip nearer its prediction, 2.
  const auto near = LabelByTracking(points, extrema, predicted, 0.35);
  EXPECT_EQ(near[kLmLHand], 2);
  EXPECT_EQ(near[kLmRHand], 1);
  // The vote calls tip 1 and its neighbours LHand, tip 2 RHand.
  std::vector<int> labels(points.size(), 0);
  labels[0] = kHead;
  labels[1] = labels[6] = labels[7] = kLHand;
  labels[2] = kRHand;
  labels[3] = kLShank;  // the segment a foot hangs from: still a foot
  labels[4] = kRFoot;
  labels[5] = kLUpperArm;
  const auto masks = ExtremumLabelMasks(graph, extrema, labels);
  ASSERT_EQ(masks.size(), extrema.size());
  const auto with =
      LabelByTracking(points, extrema, predicted, {0.35, 0.35, 0.35, 0.35, 0.35}, &masks);
  EXPECT_EQ(with, (std::array<int, kNumPrimary>{0, 1, 2, 3, 4}));
  // A majority of its neighbourhood decides: tip 1 itself mislabelled RHand
  // (one vote against two) is still the left hand's.
  labels[1] = kRHand;
  EXPECT_EQ(ExtremumLabelMasks(graph, extrema, labels)[1], 1u << kLmLHand);
  // The elbow in the hand's place: with the veto, no hand takes it.
  const std::vector<int> elbow = {0, 5, 2, 3, 4};
  predicted[kLmLHand] = {0.15f, 0.3f, 1.2f};
  EXPECT_EQ(LabelByTracking(points, elbow, predicted, 0.35)[kLmLHand], 5);
  const auto elbow_masks = ExtremumLabelMasks(graph, elbow, labels);
  EXPECT_EQ(elbow_masks[1], 0u);
  EXPECT_EQ(LabelByTracking(points, elbow, predicted, {0.35, 0.35, 0.35, 0.35, 0.35},
                            &elbow_masks)[kLmLHand],
            -1);
  // The mirrored-limb veto denies a left upper arm's extremum only the right
  // hand, a right hand's only the left hand, a left shank's only the right foot.
  const auto mirrored =
      ExtremumLabelMasks(graph, elbow, labels, ExtremumVeto::kMirroredLimb);
  EXPECT_EQ(mirrored[1], ((1u << kNumPrimary) - 1) & ~(1u << kLmRHand));
  EXPECT_EQ(mirrored[2], ((1u << kNumPrimary) - 1) & ~(1u << kLmLHand));
  EXPECT_EQ(mirrored[3], ((1u << kNumPrimary) - 1) & ~(1u << kLmRFoot));
  // No labelled point near an extremum, or only another subject's: any label.
  labels.assign(points.size(), 0);
  labels[2] = LabelOf(1, kLHand);
  const auto unlabelled = ExtremumLabelMasks(graph, extrema, labels);
  for (uint32_t m : unlabelled) EXPECT_EQ(m, (1u << kNumPrimary) - 1);
  // One label per vertex, one mask per extremum.
  EXPECT_THROW(ExtremumLabelMasks(graph, extrema, std::vector<int>(3, 0)),
               std::invalid_argument);
  const std::vector<uint32_t> short_masks(2, 0);
  EXPECT_THROW(LabelByTracking(points, extrema, predicted, {0.35, 0.35, 0.35, 0.35, 0.35},
                               &short_masks),
               std::invalid_argument);
}

TEST(Landmarks, SecondaryRingsLieAtTheirJoints) {
  // Offsets from the test body's own segment lengths (s = H / 1.75): hand
  // 0.19 s, forearm 0.26 s, toe-to-ankle ~0.2 s, shank 0.43 s, head top to neck
  // 0.29 s (plus the head curvature).
  const double s = 1.8 / 1.75;
  for (const auto& pose : {test::TPose(1.8, 0.7), test::ArmsDown(1.8, -1.1)}) {
    const Frame f = Make(pose);
    TPoseLabelling t;
    std::array<int, kNumPrimary> primary;
    if (LabelTPose(f.body.points, f.agex.extrema, TPoseOptions(), &t, nullptr)) {
      primary = t.vertex;
    } else {  // arms down: label from the truth
      std::array<Eigen::Vector3f, kNumPrimary> tips;
      for (int l = 0; l < kNumPrimary; ++l) tips[l] = f.body.tips()[l].cast<float>();
      primary = LabelByTracking(f.body.points, f.agex.extrema, tips, 0.1);
    }
    std::array<double, kNumSecondary> offset;
    offset[kLmNeck] = 0.33 * s;
    offset[kLmLWrist] = offset[kLmRWrist] = 0.19 * s;
    offset[kLmLElbow] = offset[kLmRElbow] = 0.45 * s;
    offset[kLmLAnkle] = offset[kLmRAnkle] = 0.21 * s;
    offset[kLmLKnee] = offset[kLmRKnee] = 0.64 * s;
    const SecondaryLandmarks sec =
        ComputeSecondaryLandmarks(f.body.points, f.graph, primary, offset,
                                  f.agex.centre_distance_m, LandmarkOptions());
    const int joint[kNumSecondary] = {kJNeck,   kJLWrist, kJLElbow, kJRWrist, kJRElbow,
                                      kJLAnkle, kJLKnee,  kJRAnkle, kJRKnee};
    for (int k = 0; k < kNumSecondary; ++k) {
      ASSERT_TRUE(sec.valid[k]) << SecondaryName(k);
      const double err =
          (sec.position[k].cast<double>() - f.body.joints[joint[k]]).norm();
      if (std::getenv("MKPOSE_VERBOSE"))
        std::cout << SecondaryName(k) << " " << err << " ring " << sec.ring_points[k]
                  << "\n";
      EXPECT_LT(err, 0.06) << SecondaryName(k);
      EXPECT_GE(sec.vertex[k], 0);
    }
  }
}

TEST(Landmarks, OptionsCheckAndRegister) {
  LandmarkOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why));
  o.ring_width_m = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("ring_width_m"), std::string::npos);
  LandmarkOptions p;
  OptionRegistry r;
  p.Register(&r, "landmarks.");
  r.Set("landmarks.tpose.min_height_m", "1.2");
  EXPECT_EQ(p.tpose.min_height_m, 1.2);
}

}  // namespace
}  // namespace mkpose
