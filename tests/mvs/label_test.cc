#include "mkpose/mvs/label.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "mkpose/geometry/body.h"
#include "mkpose/geometry/distance.h"
#include "mkpose/util/error.h"

namespace mkpose {
namespace {

// A torso (radius 0.15 m, along z) and a left forearm (radius 0.05 m, along x)
// whose capsule overlaps the torso's.
std::vector<SubjectCapsules> TwoSegments(int subject = 0) {
  SubjectCapsules s;
  s.subject = subject;
  s.capsules.push_back(Capsule({0, 0, 1.0}, {0, 0, 1.5}, 0.15, kTorso));
  s.capsules.push_back(Capsule({0.1, 0, 1.2}, {0.4, 0, 1.2}, 0.05, kLForearm));
  return {s};
}

// sec. 2.1 as written: the shape model as it is, the nearest axis among the
// capsules containing a point.
LabelOptions Literal() {
  LabelOptions o;
  o.capsule_scale = 1.0;
  o.contested = "axis";
  return o;
}

TEST(LabelPreviousPoints, ContainedClosestAndNone) {
  const std::vector<Eigen::Vector3f> points = {
      {0.0f, 0.0f, 1.3f},  // torso only
      {0.3f, 0.0f, 1.2f},  // forearm only
      {0.12f, 0.0f,
       1.21f},              // both: 0.01 m from the forearm axis, 0.12 m from the torso's
      {0.0f, 0.0f, 1.52f},  // in the torso's end cap, 0.02 m above its axis end
      {1.0f, 1.0f, 1.0f},   // in none
      {0.0f, 0.16f, 1.3f}};  // 1 cm outside the torso
  LabelStats stats;
  const std::vector<int> labels =
      LabelPreviousPoints(points, TwoSegments(), Literal(), &stats);
  EXPECT_EQ(labels, (std::vector<int>{kTorso, kLForearm, kLForearm, kTorso, 0, 0}));
  EXPECT_EQ(stats.points, 6);
  EXPECT_EQ(stats.labelled, 4);
  EXPECT_EQ(stats.contested, 1);
  EXPECT_EQ(stats.unlabelled, 2);
}

TEST(LabelPreviousPoints, ClosestAxisWinsEvenInsideTheThickerCapsule) {
  // 0.045 m from the forearm axis (radius 0.05: 0.005 m deep) and 0.11 m from
  // the torso axis (radius 0.15: 0.04 m deep): deeper inside the torso, but the
  // forearm's axis is closer.
  const std::vector<Eigen::Vector3f> points = {{0.11f, 0.0f, 1.245f}};
  EXPECT_EQ(LabelPreviousPoints(points, TwoSegments(), Literal())[0], kLForearm);
}

TEST(LabelPreviousPoints, NotANumberIsUnlabelled) {
  const float nan = std::nanf("");
  const std::vector<Eigen::Vector3f> points = {{nan, 0.0f, 1.3f}};
  EXPECT_EQ(LabelPreviousPoints(points, TwoSegments(), Literal())[0], 0);
  EXPECT_EQ(ClosestSegment(points[0], TwoSegments()), 0);
}

TEST(LabelPreviousPoints, SubjectsAreDistinguished) {
  std::vector<SubjectCapsules> posture = TwoSegments(0);
  SubjectCapsules other = TwoSegments(1)[0];
  for (Capsule& c : other.capsules) {
    c.a.y() += 1.0;
    c.b.y() += 1.0;
  }
  posture.push_back(other);
  const std::vector<Eigen::Vector3f> points = {{0.0f, 0.0f, 1.3f}, {0.0f, 1.0f, 1.3f}};
  const std::vector<int> labels = LabelPreviousPoints(points, posture, Literal());
  EXPECT_EQ(labels[0], LabelOf(0, kTorso));
  EXPECT_EQ(labels[1], LabelOf(1, kTorso));
  EXPECT_EQ(SubjectOfLabel(labels[1]), 1);
}

TEST(LabelPreviousPoints, MarginGrowsCapsules) {
  const std::vector<Eigen::Vector3f> points = {{0.0f, 0.16f, 1.3f}};
  LabelOptions options = Literal();
  options.capsule_margin_m = 0.02;
  EXPECT_EQ(LabelPreviousPoints(points, TwoSegments(), options)[0], kTorso);
  options.capsule_margin_m = -1;
  EXPECT_THROW(LabelPreviousPoints(points, TwoSegments(), options), OptionError);
}

TEST(LabelPreviousPoints, ScaleGrowsCapsulesByTheirRadius) {
  // 1 cm outside the torso (radius 0.15): inside at 1.1, outside at 1.05.
  const std::vector<Eigen::Vector3f> points = {{0.0f, 0.16f, 1.3f}};
  LabelOptions options = Literal();
  options.capsule_scale = 1.05;
  EXPECT_EQ(LabelPreviousPoints(points, TwoSegments(), options)[0], 0);
  options.capsule_scale = 1.1;
  EXPECT_EQ(LabelPreviousPoints(points, TwoSegments(), options)[0], kTorso);
  options.capsule_scale = 0.9;
  EXPECT_THROW(LabelPreviousPoints(points, TwoSegments(), options), OptionError);
}

TEST(LabelPreviousPoints, RelativeContestGoesToTheDeeperCapsule) {
  // 0.045 m from the forearm axis (0.9 of its radius) and 0.11 m from the
  // torso axis (0.73 of its radius): "axis" says forearm, "relative" torso.
  const std::vector<Eigen::Vector3f> points = {{0.11f, 0.0f, 1.245f}};
  LabelOptions options = Literal();
  EXPECT_EQ(LabelPreviousPoints(points, TwoSegments(), options)[0], kLForearm);
  options.contested = "relative";
  EXPECT_EQ(LabelPreviousPoints(points, TwoSegments(), options)[0], kTorso);
  // Near the forearm axis (0.1 of its radius, 0.8 of the torso's): the forearm.
  const std::vector<Eigen::Vector3f> inner = {{0.12f, 0.0f, 1.205f}};
  EXPECT_EQ(LabelPreviousPoints(inner, TwoSegments(), options)[0], kLForearm);
  options.contested = "nearest";
  EXPECT_THROW(LabelPreviousPoints(points, TwoSegments(), options), OptionError);
}

TEST(LabelPreviousPoints, HipsRelativeContestOnlyAmongThePelvisAndTheThighs) {
  // A thick segment (radius 0.15 m, along z) and a thinner one (radius 0.08
  // m) beside it. The point is 0.072 m from the thin one's axis (0.9 of its
  // radius) and 0.128 m from the thick one's (0.85 of its radius): the nearest
  // axis is the thin segment's, the deeper capsule the thick one.
  auto model = [](int thick, int thin) {
    SubjectCapsules s;
    s.capsules.push_back(Capsule({0, 0, 0.8}, {0, 0, 1.0}, 0.15, thick));
    s.capsules.push_back(Capsule({0, 0.2, 0.5}, {0, 0.2, 0.9}, 0.08, thin));
    return std::vector<SubjectCapsules>{s};
  };
  const std::vector<Eigen::Vector3f> points = {{0.0f, 0.128f, 0.85f}};
  LabelOptions options = Literal();
  EXPECT_EQ(LabelPreviousPoints(points, model(kPelvis, kLThigh), options)[0], kLThigh);
  options.contested = "hips_relative";
  EXPECT_EQ(LabelPreviousPoints(points, model(kPelvis, kLThigh), options)[0], kPelvis);
  EXPECT_EQ(LabelPreviousPoints(points, model(kPelvis, kRThigh), options)[0], kPelvis);
  EXPECT_EQ(LabelPreviousPoints(points, model(kLThigh, kRThigh), options)[0], kLThigh);
  // Not both among them: the nearest axis, as "axis".
  EXPECT_EQ(LabelPreviousPoints(points, model(kPelvis, kLHand), options)[0], kLHand);
  EXPECT_EQ(LabelPreviousPoints(points, model(kTorso, kLThigh), options)[0], kLThigh);
  // Deeper in the thin one (0.69 of its radius, 0.97 of the thick one's): the
  // thin one keeps it.
  const std::vector<Eigen::Vector3f> inner = {{0.0f, 0.145f, 0.85f}};
  EXPECT_EQ(LabelPreviousPoints(inner, model(kPelvis, kLThigh), options)[0], kLThigh);
  options.contested = "hip";
  EXPECT_THROW(LabelPreviousPoints(points, model(kPelvis, kLThigh), options),
               OptionError);
}

// LabelOptions::previous_votes: the labels the MVS gave the previous blob when
// it was the current one.
TEST(LabelPreviousPoints, PreviousVotesFillPointsOutsideEveryCapsule) {
  const std::vector<Eigen::Vector3f> points = {
      {0.0f, 0.0f, 1.3f},    // torso: the capsule's label, whatever the vote said
      {1.0f, 1.0f, 1.0f},    // in none, voted right upper arm
      {1.0f, 1.2f, 1.0f}};   // in none, no vote
  const std::vector<int> votes = {kTorso, kRUpperArm, 0};
  LabelOptions options = Literal();
  options.previous_votes = "fill";
  LabelStats stats;
  EXPECT_EQ(LabelPreviousPoints(points, TwoSegments(), options, &stats, votes),
            (std::vector<int>{kTorso, kRUpperArm, 0}));
  EXPECT_EQ(stats.labelled, 1);
  EXPECT_EQ(stats.filled, 1);
  EXPECT_EQ(stats.kept, 0);
  EXPECT_EQ(stats.unlabelled, 1);
  // No previous labels (the first frame set of the vote): the shape model only.
  EXPECT_EQ(LabelPreviousPoints(points, TwoSegments(), options),
            (std::vector<int>{kTorso, 0, 0}));
  // "off": sec. 2.1 as written.
  options.previous_votes = "off";
  EXPECT_EQ(LabelPreviousPoints(points, TwoSegments(), options, &stats, votes),
            (std::vector<int>{kTorso, 0, 0}));
  EXPECT_EQ(stats.filled, 0);
  EXPECT_EQ(stats.unlabelled, 2);
}

TEST(LabelPreviousPoints, PreviousVotesKeptOnlyAgainstANonAdjacentCapsule) {
  // Four points inside the forearm capsule only (0.01 m from its axis, 0.3 m
  // from the torso's), voted torso (not adjacent to the forearm: a contact),
  // upper arm and hand (adjacent) and forearm.
  const std::vector<Eigen::Vector3f> points(4, Eigen::Vector3f(0.35f, 0.0f, 1.21f));
  const std::vector<int> votes = {kTorso, kLUpperArm, kLHand, kLForearm};
  LabelOptions options = Literal();
  ASSERT_EQ(options.previous_votes, "fill_and_keep");  // the default
  LabelStats stats;
  EXPECT_EQ(LabelPreviousPoints(points, TwoSegments(), options, &stats, votes),
            (std::vector<int>{kTorso, kLForearm, kLForearm, kLForearm}));
  EXPECT_EQ(stats.labelled, 4);
  EXPECT_EQ(stats.kept, 1);
  EXPECT_EQ(stats.filled, 0);
  // "fill": the capsule wins wherever there is one.
  options.previous_votes = "fill";
  EXPECT_EQ(LabelPreviousPoints(points, TwoSegments(), options, &stats, votes),
            std::vector<int>(4, kLForearm));
  EXPECT_EQ(stats.kept, 0);
}

// hand_keep_margin_m: a left hand resting on the right upper arm. The hand's
// capsule (radius 0.04 m, along x at z = 1.2) lies on the upper arm's (radius
// 0.05 m, along x at z = 1.11: their surfaces touch at z = 1.16).
std::vector<SubjectCapsules> HandOnUpperArm() {
  SubjectCapsules s;
  s.capsules.push_back(Capsule({0.0, 0, 1.2}, {0.1, 0, 1.2}, 0.04, kLHand));
  s.capsules.push_back(Capsule({-0.2, 0, 1.11}, {0.3, 0, 1.11}, 0.05, kRUpperArm));
  s.capsules.push_back(Capsule({0, 0, 0.9}, {0, 0, 1.5}, 0.12, kPelvis));
  return {s};
}

TEST(LabelPreviousPoints, AHandTakesBackACarriedArmLabelFarFromItsLimb) {
  // Points inside the hand's capsule only, each carried with another label:
  //   0: RUpperArm, 6 cm above the upper arm's surface (the hand's top):
  //      a spill, the hand takes it back;
  //   1: RUpperArm, 1 cm above that surface (at the contact): kept;
  //   2: RForearm, a segment the posture has no capsule for: kept;
  //   3: Pelvis, not an arm label: kept whatever the distance.
  const std::vector<Eigen::Vector3f> points = {
      {0.05f, 0, 1.22f}, {0.05f, 0, 1.17f}, {0.05f, 0, 1.22f}, {0.05f, 0, 1.22f}};
  const std::vector<int> votes = {kRUpperArm, kRUpperArm, kRForearm, kPelvis};
  LabelOptions options = Literal();
  ASSERT_EQ(options.hand_keep_margin_m, 0.02);  // the default
  LabelStats stats;
  EXPECT_EQ(LabelPreviousPoints(points, HandOnUpperArm(), options, &stats, votes),
            (std::vector<int>{kLHand, kRUpperArm, kRForearm, kPelvis}));
  EXPECT_EQ(stats.released, 1);
  EXPECT_EQ(stats.kept, 3);
  // A wider margin keeps the first too; a negative one is fill_and_keep as it was.
  options.hand_keep_margin_m = 0.07;
  EXPECT_EQ(LabelPreviousPoints(points, HandOnUpperArm(), options, &stats, votes), votes);
  options.hand_keep_margin_m = -1;
  EXPECT_EQ(LabelPreviousPoints(points, HandOnUpperArm(), options, &stats, votes), votes);
  EXPECT_EQ(stats.released, 0);
  // Only a hand's capsule takes labels back: the same carried label on a point
  // of the pelvis's capsule alone, far from the upper arm, is kept.
  const std::vector<Eigen::Vector3f> pelvis = {{0.0f, 0.1f, 0.95f}};
  options.hand_keep_margin_m = 0.02;
  EXPECT_EQ(LabelPreviousPoints(pelvis, HandOnUpperArm(), options, &stats, {kRUpperArm}),
            std::vector<int>{kRUpperArm});
  std::string why;
  options.hand_keep_margin_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("hand_keep_margin_m"), std::string::npos) << why;
}

// hand_tip_extension_m: a left hand (wrist at x = 0, axis end at x = 0.1,
// radius 0.04 m: the fingertip at 0.14) pointing down onto a pelvis-like
// capsule, its fingertips resting on it; and a left foot, which is not changed.
TEST(LengthenHands, OnlyTheHandsFingertipEndGrows) {
  SubjectCapsules s;
  s.capsules.push_back(Capsule({0, 0, 1.2}, {0.1, 0, 1.2}, 0.04, kLHand));
  s.capsules.push_back(Capsule({0, 0.2, 1.2}, {0, 0.2, 1.1}, 0.04, kRHand));
  s.capsules.push_back(Capsule({0, 0.4, 0.05}, {0.1, 0.4, 0.05}, 0.04, kLFoot));
  s.capsules.push_back(Capsule({0.3, 0, 1.2}, {0.3, 0, 1.2}, 0.04, kLHand));  // no length
  std::vector<SubjectCapsules> posture = {s};
  LengthenHands(0.02, &posture);
  const std::vector<Capsule>& c = posture[0].capsules;
  EXPECT_TRUE(c[0].a.isApprox(Eigen::Vector3d(0, 0, 1.2))) << c[0].a.transpose();
  EXPECT_TRUE(c[0].b.isApprox(Eigen::Vector3d(0.12, 0, 1.2))) << c[0].b.transpose();
  EXPECT_TRUE(c[1].b.isApprox(Eigen::Vector3d(0, 0.2, 1.08))) << c[1].b.transpose();
  EXPECT_EQ(c[1].radius, 0.04);
  EXPECT_TRUE(c[2].b.isApprox(Eigen::Vector3d(0.1, 0.4, 0.05)));  // the foot: unchanged
  EXPECT_TRUE(c[3].b.isApprox(Eigen::Vector3d(0.3, 0, 1.2)));     // nowhere to grow
  LengthenHands(0, &posture);                                     // 0: nothing changes
  EXPECT_TRUE(posture[0].capsules[0].b.isApprox(Eigen::Vector3d(0.12, 0, 1.2)));
}

// What hand_tip_extension_m is for: a fingertip point 1.5 cm past the hand
// capsule's end cap, near the pelvis it rests on. The paper's shape model
// leaves it unlabelled (the vote then gives it the label of whatever
// labelled part is nearest, across the contact); the lengthened hand labels it
// as the hand. Only the axis grows: a point 1 cm off the hand's side is still
// in no capsule.
TEST(LengthenHands, TheLengthenedHandLabelsItsFingertips) {
  SubjectCapsules s;
  s.capsules.push_back(Capsule({0, 0, 1.2}, {0.1, 0, 1.2}, 0.04, kLHand));
  s.capsules.push_back(Capsule({0.3, -0.2, 0.9}, {0.3, 0.2, 0.9}, 0.15, kPelvis));
  const std::vector<Eigen::Vector3f> tips = {{0.155f, 0.0f, 1.2f}, {0.0f, 0.0f, 1.25f}};
  LabelOptions options = Literal();
  ASSERT_EQ(options.hand_tip_extension_m, 0.02);  // the default
  std::vector<SubjectCapsules> paper = {s}, lengthened = {s};
  LengthenHands(options.hand_tip_extension_m, &lengthened);
  // 0.155 m: 1.5 cm past the paper's fingertip (0.14), inside the lengthened one
  // (0.16); the second point, 1 cm past the hand's side, in neither.
  EXPECT_EQ(LabelPreviousPoints(tips, paper, options), (std::vector<int>{0, 0}));
  EXPECT_EQ(LabelPreviousPoints(tips, lengthened, options),
            (std::vector<int>{kLHand, 0}));
  std::string why;
  for (double bad : {-0.01, 0.11, std::numeric_limits<double>::quiet_NaN()}) {
    options.hand_tip_extension_m = bad;
    EXPECT_FALSE(options.Check(&why)) << bad;
    EXPECT_NE(why.find("hand_tip_extension_m"), std::string::npos) << why;
  }
}

TEST(LabelPreviousPoints, PreviousVotesMustMatchThePoints) {
  const std::vector<Eigen::Vector3f> points = {{0.0f, 0.0f, 1.3f}};
  EXPECT_THROW(LabelPreviousPoints(points, TwoSegments(), Literal(), nullptr, {1, 2}),
               std::invalid_argument);
  LabelOptions bad = Literal();
  bad.previous_votes = "always";
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_THROW(LabelPreviousPoints(points, TwoSegments(), bad), OptionError);
}

// The diagnostics' mixes: the truth at the contact points only, or everywhere
// else, the posture's labels (0 too: an unlabelled point) at the others.
TEST(SubstituteTruthLabels, AtOrOutsideTheContacts) {
  const std::vector<int> posture = {kTorso, 0, kLHand, kPelvis};
  const std::vector<int> truth = {kTorso, kLForearm, kPelvis, kLThigh};
  const std::vector<uint8_t> contact = {0, 1, 1, 0};
  EXPECT_EQ(SubstituteTruthLabels(posture, truth, contact, true),
            (std::vector<int>{kTorso, kLForearm, kPelvis, kPelvis}));
  EXPECT_EQ(SubstituteTruthLabels(posture, truth, contact, false),
            (std::vector<int>{kTorso, 0, kLHand, kLThigh}));
  // No contact: all the posture's, or all the truth.
  const std::vector<uint8_t> none(4, 0);
  EXPECT_EQ(SubstituteTruthLabels(posture, truth, none, true), posture);
  EXPECT_EQ(SubstituteTruthLabels(posture, truth, none, false), truth);
  EXPECT_THROW(SubstituteTruthLabels(posture, {kTorso}, contact, true),
               std::invalid_argument);
  EXPECT_THROW(SubstituteTruthLabels(posture, truth, {1}, false), std::invalid_argument);
}

TEST(LabelOptions, PreviousSourceValues) {
  LabelOptions o;
  std::string why;
  for (const char* v : {"posture", "truth", "truth_at_contacts", "truth_outside_contacts",
                        "truth_skeleton"}) {
    o.previous_source = v;
    EXPECT_TRUE(o.Check(&why)) << v << ": " << why;
  }
  o.previous_source = "contacts";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("previous_source"), std::string::npos) << why;
}

// A skeleton with joint j at (j, 0, 1): displacements are easy to read off.
std::array<Eigen::Vector3d, kNumJoints> LineSkeleton() {
  std::array<Eigen::Vector3d, kNumJoints> j;
  for (int k = 0; k < kNumJoints; ++k) j[k] = Eigen::Vector3d(k, 0, 1);
  return j;
}

LabelOptions OnTruthSkeleton(double offset_m, double jitter_m) {
  LabelOptions o;
  o.previous_source = "truth_skeleton";
  o.skeleton_offset_m = offset_m;
  o.skeleton_jitter_m = jitter_m;
  return o;
}

// The displacement of every joint, every axis, over `frame_sets` frame sets
// and `tracks` tracks: the sample standard deviation (the mean is 0).
double DisplacementStd(const LabelOptions& o, int frame_sets, int tracks) {
  const auto base = LineSkeleton();
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int t = 0; t < tracks; ++t)
    for (int f = 0; f < frame_sets; ++f) {
      const auto moved = PerturbSkeleton(base, o, t, f);
      for (int j = 0; j < kNumJoints; ++j)
        for (int a = 0; a < 3; ++a) {
          const double d = moved[j][a] - base[j][a];
          sum += d, sum2 += d * d, ++n;
        }
    }
  const double mean = sum / n;
  return std::sqrt(sum2 / n - mean * mean);
}

TEST(PerturbSkeleton, NothingWithoutNoise) {
  const auto base = LineSkeleton();
  const auto same = PerturbSkeleton(base, OnTruthSkeleton(0, 0), 1, 7);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(same[j], base[j]) << JointName(j);
}

TEST(PerturbSkeleton, AnOffsetIsFixedForTheRunAndJitterIsNewEachFrameSet) {
  const auto base = LineSkeleton();
  const LabelOptions offset = OnTruthSkeleton(0.03, 0), jitter = OnTruthSkeleton(0, 0.03);
  const auto o5 = PerturbSkeleton(base, offset, 1, 5),
             o6 = PerturbSkeleton(base, offset, 1, 6);
  const auto j5 = PerturbSkeleton(base, jitter, 1, 5),
             j6 = PerturbSkeleton(base, jitter, 1, 6);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(o5[j], o6[j]) << JointName(j);
    EXPECT_NE(j5[j], j6[j]) << JointName(j);
    EXPECT_NE(o5[j], base[j]) << JointName(j);
  }
  // The same draws in every call (no hidden state), another track or seed
  // other draws.
  EXPECT_EQ(PerturbSkeleton(base, jitter, 1, 5)[kJLElbow], j5[kJLElbow]);
  EXPECT_NE(PerturbSkeleton(base, jitter, 2, 5)[kJLElbow], j5[kJLElbow]);
  LabelOptions other_seed = jitter;
  other_seed.skeleton_noise_seed = 2;
  EXPECT_NE(PerturbSkeleton(base, other_seed, 1, 5)[kJLElbow], j5[kJLElbow]);
  // Both: the displacements add.
  const auto both = PerturbSkeleton(base, OnTruthSkeleton(0.03, 0.03), 1, 5);
  for (int j = 0; j < kNumJoints; ++j)
    EXPECT_NEAR((both[j] - base[j] - (o5[j] - base[j]) - (j5[j] - base[j])).norm(), 0,
                1e-12);
}

TEST(PerturbSkeleton, SigmaIsPerAxis) {
  // Jitter: 20 joints x 3 axes x 200 frame sets = 12000 draws, so the sample
  // standard deviation is within 3% of sigma (its own sd is ~0.65%).
  EXPECT_NEAR(DisplacementStd(OnTruthSkeleton(0, 0.02), 200, 1), 0.02, 0.02 * 0.03);
  // Offsets are fixed per track: 200 tracks give as many draws.
  EXPECT_NEAR(DisplacementStd(OnTruthSkeleton(0.05, 0), 1, 200), 0.05, 0.05 * 0.03);
}

TEST(PerturbSkeleton, OnlyTheChosenJoints) {
  const auto base = LineSkeleton();
  LabelOptions o = OnTruthSkeleton(0.03, 0.01);
  o.skeleton_noise_joints = "arms+Head";
  const auto moved = PerturbSkeleton(base, o, 1, 3);
  for (int j = 0; j < kNumJoints; ++j) {
    const bool chosen = j == kJHead || (j >= kJLShoulder && j <= kJRHand);
    EXPECT_EQ(moved[j] != base[j], chosen) << JointName(j);
  }
  // A joint's draws do not depend on which others are displaced.
  LabelOptions all = o;
  all.skeleton_noise_joints = "all";
  EXPECT_EQ(PerturbSkeleton(base, all, 1, 3)[kJLElbow], moved[kJLElbow]);
  // The groups cover the 20 joints once.
  o.skeleton_noise_joints = "trunk+arms+legs";
  const auto every = PerturbSkeleton(base, o, 1, 3);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_NE(every[j], base[j]) << JointName(j);
}

TEST(PerturbSkeleton, BadOptionsNameTheOption) {
  std::string why;
  // Noise only displaces the truth skeleton.
  LabelOptions o = OnTruthSkeleton(0.02, 0);
  o.previous_source = "posture";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("skeleton_offset_m"), std::string::npos) << why;
  o = OnTruthSkeleton(0, 0.02);
  o.previous_source = "truth";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("skeleton_jitter_m"), std::string::npos) << why;
  EXPECT_THROW(PerturbSkeleton(LineSkeleton(), o, 1, 1), OptionError);
  o = OnTruthSkeleton(-0.01, 0);
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("skeleton_offset_m"), std::string::npos) << why;
  // Unknown joint names, and a list with a comma (the grid's separator).
  for (const char* bad : {"LElbo", "arms,legs", "", "arms+"}) {
    o = OnTruthSkeleton(0.02, 0);
    o.skeleton_noise_joints = bad;
    EXPECT_FALSE(o.Check(&why)) << bad;
    EXPECT_NE(why.find("skeleton_noise_joints"), std::string::npos) << why;
  }
  o.skeleton_noise_joints = "LElbow+RElbow";
  EXPECT_TRUE(o.Check(&why)) << why;
}

TEST(ClosestSegment, SurfaceDistanceThenAxis) {
  SegmentDistance d;
  // 0.25 m from the torso axis: 0.10 m outside the torso; the forearm is farther.
  EXPECT_EQ(ClosestSegment({-0.25f, 0.0f, 1.3f}, TwoSegments(), {}, &d), kTorso);
  EXPECT_NEAR(d.surface_m, 0.10, 1e-6);
  // Restricted to the forearm.
  EXPECT_EQ(ClosestSegment({-0.25f, 0.0f, 1.3f}, TwoSegments(), {kLForearm}, &d),
            kLForearm);
  EXPECT_NEAR(d.surface_m, std::hypot(0.35, 0.1) - 0.05, 1e-6);
  // Inside both: the nearer axis.
  EXPECT_EQ(ClosestSegment({0.12f, 0.0f, 1.21f}, TwoSegments()), kLForearm);
  // No capsule with a candidate label.
  EXPECT_EQ(ClosestSegment({0.0f, 0.0f, 1.3f}, TwoSegments(), {kHead}), 0);
  EXPECT_EQ(ClosestSegment({0.0f, 0.0f, 1.3f}, {}), 0);
}

// LabelPreviousPoints passes over capsules whose centre is beyond half the
// axis plus the radius. The labels must be those of scanning every capsule
// with the point-segment distance (the loop below, sec. 2.1 as written), also
// for points on a capsule's surface to the last bit (which the bound's slack
// must not pass over), with margins, scales, both contest rules, two subjects,
// a degenerate (ball) capsule and NaN points.
TEST(LabelPreviousPoints, SkippingFarCapsulesChangesNoLabel) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<SubjectCapsules> posture(2);
  for (int s = 0; s < 2; ++s) {
    posture[s].subject = s;
    for (int k = 0; k < 15; ++k) {
      const Eigen::Vector3d a(u(rng), u(rng), 1 + u(rng));
      const Eigen::Vector3d b =
          k == 3 ? a : Eigen::Vector3d(a + 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
      posture[s].capsules.push_back(Capsule(a, b, 0.02 + 0.1 * (u(rng) + 0.5), k + 1));
    }
  }
  // Subject 0's pelvis and thighs overlap as a body's do (hips_relative).
  posture[0].capsules[kPelvis - 1] = Capsule({0, 0, 1.0}, {0, 0, 1.15}, 0.15, kPelvis);
  posture[0].capsules[kLThigh - 1] = Capsule({0, 0.1, 1.0}, {0, 0.1, 0.6}, 0.08, kLThigh);
  posture[0].capsules[kRThigh - 1] =
      Capsule({0, -0.1, 1.0}, {0, -0.1, 0.6}, 0.08, kRThigh);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 4000; ++i) points.emplace_back(u(rng), u(rng), 1 + u(rng));
  // Points on the surfaces: along a random direction from a random point of
  // the axis, at the radius (in float, so some land a hair inside, some out).
  for (const SubjectCapsules& s : posture)
    for (const Capsule& c : s.capsules)
      for (int i = 0; i < 40; ++i) {
        const double t = i % 4 == 0 ? -0.1 : i % 4 == 1 ? 1.1 : u(rng) + 0.5;
        const Eigen::Vector3d on = c.a + std::clamp(t, 0.0, 1.0) * (c.b - c.a);
        const Eigen::Vector3d d =
            Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized() * c.radius;
        points.push_back((on + d).cast<float>());
      }
  points.emplace_back(std::nanf(""), 0.0f, 1.0f);
  int hip_switched = 0;  // points hips_relative gives another label than "axis"
  for (const double margin : {0.0, 0.01})
    for (const double scale : {1.0, 1.5})
      for (const char* contested : {"axis", "relative", "hips_relative"}) {
        LabelOptions o;
        o.capsule_margin_m = margin;
        o.capsule_scale = scale;
        o.contested = contested;
        const std::vector<int> labels = LabelPreviousPoints(points, posture, o);
        ASSERT_EQ(labels.size(), points.size());
        for (size_t i = 0; i < points.size(); ++i) {
          const Eigen::Vector3d p = points[i].cast<double>();
          double best_key = std::numeric_limits<double>::infinity();
          int best = 0;
          for (const SubjectCapsules& s : posture)
            for (const Capsule& c : s.capsules) {
              const double axis = PointSegmentDistance(p, c.a, c.b);
              const double radius = (c.radius + margin) * scale;
              if (!(axis <= radius)) continue;
              const int label = LabelOf(s.subject, c.segment);
              const double key =
                  o.contested == "relative" && radius > 0 ? axis / radius : axis;
              if (key < best_key || (key == best_key && label < best)) {
                best_key = key;
                best = label;
              }
            }
          // hips_relative: the nearest axis a pelvis's or a thigh's, then the
          // deepest of that subject's pelvis and thighs.
          auto hip = [](int label) {
            const int segment = SegmentOfLabel(label);
            return segment == kPelvis || segment == kLThigh || segment == kRThigh;
          };
          if (o.contested == "hips_relative" && best != 0 && hip(best)) {
            double least = std::numeric_limits<double>::infinity();
            int deepest = 0;
            for (const SubjectCapsules& s : posture)
              for (const Capsule& c : s.capsules) {
                const int label = LabelOf(s.subject, c.segment);
                const double axis = PointSegmentDistance(p, c.a, c.b);
                const double radius = (c.radius + margin) * scale;
                if (SubjectOfLabel(label) != SubjectOfLabel(best) || !hip(label) ||
                    !(axis <= radius))
                  continue;
                const double depth = radius > 0 ? axis / radius : axis;
                if (depth < least || (depth == least && label < deepest)) {
                  least = depth;
                  deepest = label;
                }
              }
            if (deepest != best) ++hip_switched;
            best = deepest;
          }
          ASSERT_EQ(labels[i], best) << "point " << i << ", margin " << margin
                                     << ", scale " << scale << ", " << contested;
        }
      }
  EXPECT_GT(hip_switched, 10);
  // The surface points do test the bound's edge: many are inside by less than
  // a micrometre.
  int shallow = 0;
  for (size_t i = 4000; i + 1 < points.size(); ++i)
    for (const SubjectCapsules& s : posture)
      for (const Capsule& c : s.capsules) {
        const double gap =
            c.radius - PointSegmentDistance(points[i].cast<double>(), c.a, c.b);
        if (gap >= 0 && gap < 1e-6) ++shallow;
      }
  EXPECT_GT(shallow, 100);
}

}  // namespace
}  // namespace mkpose
