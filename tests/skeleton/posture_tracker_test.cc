#include "mkpose/skeleton/posture_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "../geodesic/test_body.h"
#include "mkpose/geometry/distance.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"

namespace mkpose {
namespace {

using test::BodyCloud;
using test::MakeTestBody;

// The tracker with the landmark fit (skeleton/fit.h LandmarkFitOptions).
PostureTrackerOptions LandmarkFitTracker() {
  PostureTrackerOptions o;
  o.fit = LandmarkFitOptions();
  return o;
}

PostureEstimate UpdateWith(PostureTracker* t, const BodyCloud& b) {
  return t->Update(b.points, BuildNaiveGraph(b.points, GraphOptions()));
}

std::vector<double> JointErrors(const PostureEstimate& e, const BodyCloud& b) {
  std::vector<double> err;
  for (int j = 0; j < kNumJoints; ++j) err.push_back((e.joints[j] - b.joints[j]).norm());
  return err;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string Describe(const PostureEstimate& e, const BodyCloud& b) {
  std::string s = std::string(PostureStatusName(e.status)) + " " + e.message + " " +
                  e.fit.BriefReport() + "\n";
  const auto err = JointErrors(e, b);
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector3d d = e.joints[j] - b.joints[j];
    s += std::string(JointName(j)) + " " + std::to_string(err[j]) + " (" +
         std::to_string(d.x()) + ", " + std::to_string(d.y()) + ", " +
         std::to_string(d.z()) + ")\n";
  }
  return s;
}

TEST(PostureTracker, WaitsForATPose) {
  PostureTracker t;
  const PostureEstimate e = UpdateWith(&t, MakeTestBody(test::ArmsDown()));
  EXPECT_EQ(e.status, PostureStatus::kNotInitialised);
  EXPECT_FALSE(e.has_posture);
  EXPECT_FALSE(t.initialised());
  EXPECT_EQ(e.fit.termination, FitSummary::Termination::kFailure);  // not called
  EXPECT_EQ(e.extrema.size(), 5u);
}

TEST(PostureTracker, InitialisesFromATPoseFacingAnyDirection) {
  for (const auto& [height, yaw] :
       {std::pair{1.75, 0.0}, {1.6, 1.3}, {1.9, -2.4}, {1.7, 3.0}}) {
    PostureTracker t;
    test::TestPose pose = test::TPose(height, yaw);
    pose.position = {0.4, -0.7};
    const BodyCloud b = MakeTestBody(pose);
    const PostureEstimate e = UpdateWith(&t, b);
    ASSERT_EQ(e.status, PostureStatus::kInitialised) << Describe(e, b);
    EXPECT_TRUE(t.initialised());
    EXPECT_TRUE(e.fit.usable());
    EXPECT_LT(Median(JointErrors(e, b)), 0.07) << Describe(e, b);
    if (std::getenv("MKPOSE_VERBOSE")) std::cout << Describe(e, b);
    // Left is left: each hand and foot nearer its own true joint.
    for (auto [l, r] :
         {std::pair{kJLHand, kJRHand}, {kJLFoot, kJRFoot}, {kJLElbow, kJRElbow}})
      EXPECT_LT((e.joints[l] - b.joints[l]).norm(), (e.joints[l] - b.joints[r]).norm())
          << JointName(l) << " yaw " << yaw;
    EXPECT_LT((e.joints[kJHead] - b.joints[kJHead]).norm(), 0.08) << Describe(e, b);
  }
}

TEST(PostureTracker, TracksAWaveAndATurn) {
  PostureTracker t;
  const double yaw0 = 0.6;
  ASSERT_EQ(UpdateWith(&t, MakeTestBody(test::TPose(1.75, yaw0))).status,
            PostureStatus::kInitialised);
  std::vector<double> medians;
  // Wave: the right forearm up in 8 steps, and down again.
  for (int k = 1; k <= 16; ++k) {
    const double phase = k <= 8 ? k / 8.0 : (16 - k) / 8.0;
    const BodyCloud b = MakeTestBody(test::Wave(phase, 1.75, yaw0));
    const PostureEstimate e = UpdateWith(&t, b);
    ASSERT_EQ(e.status, PostureStatus::kTracked) << k << Describe(e, b);
    medians.push_back(Median(JointErrors(e, b)));
    if (std::getenv("MKPOSE_VERBOSE"))
      std::cout << "wave " << k << " " << medians.back() << "\n";
    EXPECT_LT((e.joints[kJRHand] - b.joints[kJRHand]).norm(), 0.1) << k << Describe(e, b);
    EXPECT_LT((e.joints[kJLHand] - b.joints[kJLHand]).norm(), 0.1) << k << Describe(e, b);
  }
  // Turn: the T-pose rotating 8 degrees a frame set, a quarter turn.
  for (int k = 1; k <= 11; ++k) {
    const BodyCloud b = MakeTestBody(test::TPose(1.75, yaw0 + k * 8 * M_PI / 180));
    const PostureEstimate e = UpdateWith(&t, b);
    ASSERT_EQ(e.status, PostureStatus::kTracked) << k << Describe(e, b);
    medians.push_back(Median(JointErrors(e, b)));
    if (std::getenv("MKPOSE_VERBOSE"))
      std::cout << "turn " << k << " " << medians.back() << "\n";
    for (auto [l, r] : {std::pair{kJLHand, kJRHand}, {kJLFoot, kJRFoot}})
      EXPECT_LT((e.joints[l] - b.joints[l]).norm(), (e.joints[l] - b.joints[r]).norm())
          << JointName(l) << " step " << k;
  }
  EXPECT_LT(Median(medians), 0.07);
}

// The surface term (FitOptions::surface_weight) reaches the tracker's fits:
// the wave tracked with it on is tracked as well, and its fits differ from
// eq. (1)'s (the term is not silently dropped between tracker and fit).
TEST(PostureTracker, SurfaceTermReachesTheTrackingFits) {
  PostureTrackerOptions with;
  with.fit.surface_weight = 10;
  with.fit.landmark_loss_m = 0.1;
  PostureTracker plain, surface(with);
  const BodyCloud tpose = MakeTestBody(test::TPose(1.75, 0.6));
  ASSERT_EQ(UpdateWith(&plain, tpose).status, PostureStatus::kInitialised);
  ASSERT_EQ(UpdateWith(&surface, tpose).status, PostureStatus::kInitialised);
  double largest_difference = 0;
  for (int k = 1; k <= 8; ++k) {
    const BodyCloud b = MakeTestBody(test::Wave(k / 8.0, 1.75, 0.6));
    const PostureEstimate e0 = UpdateWith(&plain, b);
    const PostureEstimate e1 = UpdateWith(&surface, b);
    ASSERT_EQ(e1.status, PostureStatus::kTracked) << k << Describe(e1, b);
    if (std::getenv("MKPOSE_VERBOSE"))
      std::cout << "wave " << k << " " << Median(JointErrors(e0, b)) << " "
                << Median(JointErrors(e1, b)) << "\n";
    for (int j = 0; j < kNumJoints; ++j)
      largest_difference =
          std::max(largest_difference, (e0.joints[j] - e1.joints[j]).norm());
    EXPECT_LT((e1.joints[kJRHand] - b.joints[kJRHand]).norm(), 0.1)
        << k << Describe(e1, b);
    EXPECT_LT(Median(JointErrors(e1, b)), 0.07) << k << Describe(e1, b);
  }
  EXPECT_GT(largest_difference, 0.005);
}

// FitOptions::surface_labels reaches the tracking fits through Update's
// labels: the wave tracked with every point labelled LHand (a labelling
// that pulls the left hand's capsule over the whole body) is fitted
// differently from the same tracker given no labels, and with the option off
// the labels change nothing, to the bit.
TEST(PostureTracker, SurfaceLabelsReachTheTrackingFits) {
  PostureTrackerOptions with;
  with.fit.surface_weight = 2;
  with.fit.surface_rule = "surface";
  with.fit.surface_labels = true;
  PostureTrackerOptions off = with;
  off.fit.surface_labels = false;
  PostureTracker unlabelled(with), labelled(with), ignored(off), plain(off);
  const BodyCloud tpose = MakeTestBody(test::TPose(1.75, 0.6));
  for (PostureTracker* t : {&unlabelled, &labelled, &ignored, &plain})
    ASSERT_EQ(UpdateWith(t, tpose).status, PostureStatus::kInitialised);
  double largest_difference = 0;
  for (int k = 1; k <= 4; ++k) {
    const BodyCloud b = MakeTestBody(test::Wave(k / 4.0, 1.75, 0.6));
    const Graph g = BuildNaiveGraph(b.points, GraphOptions());
    const std::vector<int> labels(b.points.size(), LabelOf(0, kLHand));
    const PostureEstimate e0 = unlabelled.Update(b.points, g);
    const PostureEstimate e1 = labelled.Update(b.points, g, &labels);
    const PostureEstimate e2 = ignored.Update(b.points, g, &labels);
    const PostureEstimate e3 = plain.Update(b.points, g);
    for (int j = 0; j < kNumJoints; ++j) {
      largest_difference =
          std::max(largest_difference, (e0.joints[j] - e1.joints[j]).norm());
      EXPECT_EQ(e2.joints[j], e3.joints[j]) << k << " " << JointName(j);
    }
  }
  EXPECT_GT(largest_difference, 0.02);
}

// PostureTrackerOptions::extremum_labels reaches the tracking through
// Update's labels. Every point labelled the left upper arm: "veto" lets no
// extremum be a hand, foot or head (too few landmarks, the previous posture
// kept), "mirror" only denies the right hand (the limb facing the left arm),
// and "off" ignores the labels, to the bit.
TEST(PostureTracker, ExtremumLabelsReachTheTracking) {
  // The labels also reach the fit (FitOptions::surface_labels, on by
  // default); off here, so that "off" must ignore them to the bit.
  PostureTrackerOptions off;
  off.fit.surface_labels = false;
  PostureTrackerOptions veto = off, mirror = off;
  veto.extremum_labels = "veto";
  mirror.extremum_labels = "mirror";
  PostureTracker vetoed(veto), mirrored(mirror), ignored(off), plain(off);
  const BodyCloud tpose = MakeTestBody(test::TPose(1.75, 0.6));
  for (PostureTracker* t : {&vetoed, &mirrored, &ignored, &plain})
    ASSERT_EQ(UpdateWith(t, tpose).status, PostureStatus::kInitialised);
  for (int k = 1; k <= 3; ++k) {
    const BodyCloud b = MakeTestBody(test::Wave(k / 3.0, 1.75, 0.6));
    const Graph g = BuildNaiveGraph(b.points, GraphOptions());
    const std::vector<int> labels(b.points.size(), LabelOf(0, kLUpperArm));
    const PostureEstimate v = vetoed.Update(b.points, g, &labels);
    EXPECT_EQ(v.status, PostureStatus::kLostLandmarks) << k;
    for (int l = 0; l < kNumPrimary; ++l) EXPECT_EQ(v.primary_vertex[l], -1) << k;
    const PostureEstimate m = mirrored.Update(b.points, g, &labels);
    EXPECT_EQ(m.status, PostureStatus::kTracked) << k;
    EXPECT_EQ(m.primary_vertex[kLmRHand], -1) << k;
    for (int l : {kLmHead, kLmLHand, kLmLFoot, kLmRFoot})
      EXPECT_GE(m.primary_vertex[l], 0) << k << " " << PrimaryName(l);
    const PostureEstimate i = ignored.Update(b.points, g, &labels);
    const PostureEstimate p = plain.Update(b.points, g);
    EXPECT_EQ(i.status, PostureStatus::kTracked) << k;
    EXPECT_EQ(i.primary_vertex, p.primary_vertex) << k;
    for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(i.joints[j], p.joints[j]) << k;
  }
  PostureTrackerOptions bad;
  bad.extremum_labels = "nearest";
  try {
    PostureTracker{bad};
    ADD_FAILURE() << "extremum_labels = nearest accepted";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("extremum_labels"), std::string::npos)
        << e.what();
  }
}

// Occludes the right forearm while it rises, shows it again; returns the
// right hand's error at the end.
double OcclusionRun(const PostureTrackerOptions& options, PostureEstimate* last) {
  PostureTracker t(options);
  if (UpdateWith(&t, MakeTestBody(test::TPose(1.75, -0.8))).status !=
      PostureStatus::kInitialised)
    return 1e9;
  test::TestBodyOptions hidden;
  hidden.hide_right_forearm = true;
  for (int k = 1; k <= 3; ++k)
    UpdateWith(&t, MakeTestBody(test::Wave(k / 3.0, 1.75, -0.8), hidden));
  BodyCloud b = MakeTestBody(test::Wave(1.0, 1.75, -0.8));
  for (int k = 0; k < 4; ++k) *last = UpdateWith(&t, b);
  return (last->joints[kJRHand] - b.joints[kJRHand]).norm();
}

// With the landmark fit: the default fit's surface term brings the hand back
// even without the growing search (1 cm off at the end), so only the landmark
// fit shows what the search does.
TEST(PostureTracker, LostLabelsSearchFartherUntilFound) {
  PostureEstimate e;
  const PostureTrackerOptions landmark_fit = LandmarkFitTracker();
  EXPECT_LT(OcclusionRun(landmark_fit, &e), 0.08);
  EXPECT_EQ(e.status, PostureStatus::kTracked);
  EXPECT_GE(e.primary_vertex[kLmRHand], 0);
  // Control: without the growing search the hand stays lost.
  PostureTrackerOptions fixed = landmark_fit;
  fixed.landmarks.jump_growth_m = 0;
  EXPECT_GT(OcclusionRun(fixed, &e), 0.15);
}

// While the right forearm is hidden the hand's tip floats apart and the end
// of the upper arm, the stump, is an extremum. With the surface term and the
// wrist pull the lost hand's growing search takes the stump, the fit keeps the
// hand there and the true tip, shown again, is never taken back (49 cm off at
// the end). posture.lost_min_geodesic_ratio denies the farther search
// extrema nearer the body centre, geodesically, than 0.7 of the hand's T-pose
// distance (the default): the stump is ~0.6 of it. Then the hand is found
// again, with that fit (the default) and with the landmark fit (7 cm off
// without the gate).
TEST(PostureTracker, ALostHandsFartherSearchDoesNotTakeTheStump) {
  PostureTrackerOptions surface;
  ASSERT_EQ(surface.fit.surface_weight, 2);
  ASSERT_EQ(surface.fit.surface_rule, "surface");
  ASSERT_EQ(surface.fit.wrist_straight_weight, 0.5);
  ASSERT_EQ(surface.lost_min_geodesic_ratio, 0.7);
  PostureEstimate e;
  EXPECT_LT(OcclusionRun(surface, &e), 0.05);
  EXPECT_GE(e.primary_vertex[kLmRHand], 0);
  EXPECT_LT(OcclusionRun(LandmarkFitTracker(), &e), 0.05);
  EXPECT_EQ(e.status, PostureStatus::kTracked);
  // Control: without the gate the surface fit's hand ends on the stump.
  surface.lost_min_geodesic_ratio = 0;
  EXPECT_GT(OcclusionRun(surface, &e), 0.3) << "the control should lose the hand";
}

// Self-contact on the naive graph: the left hand comes to rest on the hip and
// stops being an extremum. Whatever AGEX finds instead (a bent elbow, a
// bulge) must not take the hand's label; the other extremities keep theirs.
TEST(PostureTracker, AnElbowNeverTakesTheHandsLabel) {
  PostureTracker t;
  ASSERT_EQ(UpdateWith(&t, MakeTestBody(test::TPose(1.75, 1.9))).status,
            PostureStatus::kInitialised);
  for (int k = 1; k <= 10; ++k) {
    const BodyCloud b =
        MakeTestBody(test::LeftHandOnHip(std::min(1.0, k / 8.0), 1.75, 1.9));
    const PostureEstimate e = UpdateWith(&t, b);
    ASSERT_TRUE(e.has_posture);
    const auto tips = b.tips();
    for (int l = 0; l < kNumPrimary; ++l) {
      if (std::getenv("MKPOSE_VERBOSE"))
        std::cout
            << k << " " << PrimaryName(l) << " "
            << (e.primary_vertex[l] < 0
                    ? -1.0
                    : (b.points[e.primary_vertex[l]].cast<double>() - tips[l]).norm())
            << "\n";
      if (l != kLmLHand) {
        ASSERT_GE(e.primary_vertex[l], 0) << PrimaryName(l) << " step " << k;
        EXPECT_LT((b.points[e.primary_vertex[l]].cast<double>() - tips[l]).norm(), 0.08)
            << PrimaryName(l) << " step " << k;
      } else if (e.primary_vertex[l] >= 0) {
        EXPECT_LT(
            (b.points[e.primary_vertex[l]].cast<double>() - b.joints[kJLHand]).norm(),
            0.12)
            << "step " << k;
      }
    }
  }
}

// Spurious points (a 1.2 m strip on the floor from the right foot) make a
// stray extremum that pushes one extremity out of AGEX's five; however long it
// stays, no label jumps to it and the posture holds.
TEST(PostureTracker, IgnoresAStrayExtremum) {
  PostureTracker t;
  ASSERT_EQ(UpdateWith(&t, MakeTestBody(test::TPose(1.75, 0.9))).status,
            PostureStatus::kInitialised);
  test::TestBodyOptions strip;
  strip.floor_strip_m = 1.2;
  for (int k = 1; k <= 12; ++k) {
    const BodyCloud b = MakeTestBody(test::Wave(0.3, 1.75, 0.9), strip);
    const PostureEstimate e = UpdateWith(&t, b);
    ASSERT_TRUE(e.has_posture);
    for (int l = 0; l < kNumPrimary; ++l) {
      if (e.primary_vertex[l] < 0) continue;
      EXPECT_GT((b.points[e.primary_vertex[l]].cast<double>() - b.strip_end).norm(), 0.6)
          << PrimaryName(l) << " step " << k;
    }
    // Labels stay on their own extremity (the strip's root at the right foot
    // may pull that one along the foot).
    const auto tips = b.tips();
    int assigned = 0;
    for (int l = 0; l < kNumPrimary; ++l) {
      if (e.primary_vertex[l] < 0) continue;
      ++assigned;
      EXPECT_LT((b.points[e.primary_vertex[l]].cast<double>() - tips[l]).norm(), 0.3)
          << PrimaryName(l) << " step " << k;
    }
    EXPECT_GE(assigned, 4) << "step " << k;
    EXPECT_LT(Median(JointErrors(e, b)), 0.07) << "step " << k << Describe(e, b);
  }
}

// The wrist ring that moved 0.15-0.3 m from the previous posture's wrist in
// one frame set is dropped by the arm rings' gate and kept by the others';
// the rings that did not move are kept.
TEST(PostureTracker, ArmRingsHaveTheirOwnJumpGate) {
  auto run = [](double arm_gate) {
    PostureTrackerOptions o;
    o.landmarks.max_jump_m = 0.5;  // the raised hand is still assigned
    o.max_arm_secondary_jump_m = arm_gate;
    PostureTracker t(o);
    EXPECT_EQ(UpdateWith(&t, MakeTestBody(test::TPose(1.75, 0.4))).status,
              PostureStatus::kInitialised);
    // The right forearm up by 45 degrees at once: the wrist moves ~0.2 m.
    return UpdateWith(&t, MakeTestBody(test::Wave(0.5, 1.75, 0.4)));
  };
  const PostureEstimate tight = run(0.15), loose = run(0.3);
  ASSERT_GE(loose.primary_vertex[kLmRHand], 0);
  ASSERT_GE(tight.primary_vertex[kLmRHand], 0);
  EXPECT_GE(loose.secondary_vertex[kLmRWrist], 0);
  EXPECT_EQ(tight.secondary_vertex[kLmRWrist], -1);
  for (int s : {kLmNeck, kLmLWrist, kLmLElbow, kLmRElbow, kLmLKnee, kLmRKnee}) {
    EXPECT_GE(tight.secondary_vertex[s], 0) << SecondaryName(s);
    EXPECT_GE(loose.secondary_vertex[s], 0) << SecondaryName(s);
  }
}

TEST(PostureTracker, DeterministicAndResettable) {
  const BodyCloud b0 = MakeTestBody(test::TPose(1.8, -0.3));
  const BodyCloud b1 = MakeTestBody(test::Wave(0.3, 1.8, -0.3));
  PostureTracker a, c;
  UpdateWith(&a, b0);
  UpdateWith(&c, b0);
  const PostureEstimate ea = UpdateWith(&a, b1), ec = UpdateWith(&c, b1);
  EXPECT_EQ(ea.q, ec.q);
  EXPECT_EQ(ea.primary_vertex, ec.primary_vertex);
  a.Reset();
  EXPECT_FALSE(a.initialised());
  EXPECT_EQ(UpdateWith(&a, MakeTestBody(test::ArmsDown(1.8))).status,
            PostureStatus::kNotInitialised);
}

// PostureTrackerOptions::hand_tip_min_fraction. The wave's left hand with
// its distal 55% missing (fingers hidden, or joined to a part they rest on):
// its extremum is a point of the hand 0.45 of the way from the wrist. With
// the arm rings gated (as at a crossing), the paper's tip pulled onto that
// point drags the arm back about a hand's half-length; pulled onto the hand's
// axis, the hand stays.
TEST(PostureTracker, AHandExtremumShortOfTheTipPullsTheHandsAxis) {
  double worst_on = 0, best_off = 1e9;
  for (double fraction : {0.0, 0.5}) {
    PostureTrackerOptions o;
    o.hand_tip_min_fraction = fraction;
    o.max_arm_secondary_jump_m = 1e-6;  // every arm ring gated
    PostureTracker t(o);
    ASSERT_EQ(UpdateWith(&t, MakeTestBody(test::TPose(1.75, 1.9))).status,
              PostureStatus::kInitialised);
    for (int k = 1; k <= 6; ++k) {
      BodyCloud b = MakeTestBody(test::Wave(k / 12.0, 1.75, 1.9));
      std::vector<Eigen::Vector3f> kept;
      for (const auto& p : b.points) {
        const Eigen::Vector3d q = p.cast<double>();
        if (HandFraction(b.joints[kJLWrist], b.l_hand_tip, q) > 0.45 &&
            PointSegmentDistance(q, b.joints[kJLWrist], b.l_hand_tip) < 0.06)
          continue;
        kept.push_back(p);
      }
      b.points = kept;
      const PostureEstimate e = UpdateWith(&t, b);
      ASSERT_EQ(e.status, PostureStatus::kTracked) << k << Describe(e, b);
      const int v = e.primary_vertex[kLmLHand];
      ASSERT_GE(v, 0) << k;
      // The extremum is where the cut hand ends, short of the true tip.
      EXPECT_LT(
          HandFraction(b.joints[kJLWrist], b.l_hand_tip, b.points[v].cast<double>()),
          0.5);
      EXPECT_EQ(e.hand_on_axis[0], fraction > 0) << k;
      EXPECT_FALSE(e.hand_on_axis[1]) << k;
      const double err = (e.joints[kJLHand] - b.joints[kJLHand]).norm();
      if (fraction > 0)
        worst_on = std::max(worst_on, err);
      else
        best_off = std::min(best_off, err);
    }
  }
  EXPECT_LT(worst_on, 0.03);
  EXPECT_GT(best_off, 0.07);
}

TEST(PostureTracker, HandFractionIsTheProjectionOnTheWristToTipLine) {
  const Eigen::Vector3d wrist(1, 2, 1), tip(1.2, 2, 1);
  EXPECT_NEAR(HandFraction(wrist, tip, {1.1, 2.05, 0.98}), 0.5, 1e-12);
  EXPECT_NEAR(HandFraction(wrist, tip, {1.3, 2, 1}), 1.5, 1e-12);
  EXPECT_NEAR(HandFraction(wrist, tip, {0.98, 1.9, 1}), -0.1, 1e-12);
  EXPECT_EQ(HandFraction(wrist, wrist, {0, 0, 0}), 1.0);
}

TEST(PostureTracker, EmptyBlobAndBadOptions) {
  PostureTracker t;
  EXPECT_EQ(t.Update({}, Graph()).status, PostureStatus::kNoPoints);
  const BodyCloud b = MakeTestBody(test::TPose());
  EXPECT_EQ(t.Update(b.points, Graph()).status, PostureStatus::kNoPoints);
  PostureTrackerOptions bad;
  bad.agex.num_extrema = 4;
  EXPECT_THROW(PostureTracker{bad}, OptionError);
  bad = PostureTrackerOptions();
  bad.fit.max_iterations = 0;
  EXPECT_THROW(PostureTracker{bad}, OptionError);
  // A bad value is an OptionError that names the option.
  struct BadValue {
    const char* name;
    double PostureTrackerOptions::*field;
    double value;
  };
  for (const BadValue& c : {
           BadValue{"max_arm_secondary_jump_m",
                    &PostureTrackerOptions::max_arm_secondary_jump_m, 0.0},
           BadValue{"max_arm_secondary_jump_m",
                    &PostureTrackerOptions::max_arm_secondary_jump_m, std::nan("")},
           BadValue{"min_hand_separation_m",
                    &PostureTrackerOptions::min_hand_separation_m, -0.1},
           BadValue{"min_hand_separation_m",
                    &PostureTrackerOptions::min_hand_separation_m, std::nan("")},
           BadValue{"lost_min_geodesic_ratio",
                    &PostureTrackerOptions::lost_min_geodesic_ratio, -0.1},
           BadValue{"lost_min_geodesic_ratio",
                    &PostureTrackerOptions::lost_min_geodesic_ratio, 1.5},
           BadValue{"hand_tip_min_fraction",
                    &PostureTrackerOptions::hand_tip_min_fraction, -0.1},
           BadValue{"hand_tip_min_fraction",
                    &PostureTrackerOptions::hand_tip_min_fraction, std::nan("")},
       }) {
    bad = PostureTrackerOptions();
    bad.*c.field = c.value;
    try {
      PostureTracker{bad};
      ADD_FAILURE() << c.name << " = " << c.value << " accepted";
    } catch (const OptionError& e) {
      EXPECT_NE(std::string(e.what()).find(c.name), std::string::npos) << e.what();
    }
  }
  // The Head joint's depth below the head's top: from 0 (one radius) to
  // short of the neck.
  for (double depth : {-0.01, 0.17, std::nan("")}) {
    bad = PostureTrackerOptions();
    bad.proportions.head_centre_below_top = depth;
    try {
      PostureTracker{bad};
      ADD_FAILURE() << "head_centre_below_top = " << depth << " accepted";
    } catch (const OptionError& e) {
      EXPECT_NE(std::string(e.what()).find("head_centre_below_top"), std::string::npos)
          << e.what();
    }
  }
  // Every option has a dotted name, and a set value reaches the struct.
  PostureTrackerOptions o;
  OptionRegistry r;
  o.Register(&r, "posture.");
  r.Set("posture.fit.max_iterations", "7");
  EXPECT_EQ(o.fit.max_iterations, 7);
  EXPECT_TRUE(r.Has("posture.landmarks.tpose.min_arm_span_ratio"));
  EXPECT_TRUE(r.Has("posture.agex.num_extrema"));
  r.Set("posture.proportions.head_centre_below_top", "0");
  EXPECT_EQ(o.proportions.head_centre_below_top, 0.0);
}

}  // namespace
}  // namespace mkpose
