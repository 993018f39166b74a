#include "mkpose/geometry/body.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <utility>

namespace mkpose {
namespace {

// FORMAT.md "Segments and labels", the adjacency list as written there.
const std::set<std::pair<int, int>> kFormatAdjacency = {
    {kHead, kTorso},         {kTorso, kPelvis},   {kTorso, kLUpperArm},
    {kLUpperArm, kLForearm}, {kLForearm, kLHand}, {kTorso, kRUpperArm},
    {kRUpperArm, kRForearm}, {kRForearm, kRHand}, {kPelvis, kLThigh},
    {kLThigh, kLShank},      {kLShank, kLFoot},   {kPelvis, kRThigh},
    {kRThigh, kRShank},      {kRShank, kRFoot}};

TEST(Body, CompatibilityIsFormatMdsAdjacency) {
  for (int a = 1; a <= kNumSegments; ++a)
    for (int b = 1; b <= kNumSegments; ++b) {
      const bool adjacent =
          kFormatAdjacency.count({a, b}) + kFormatAdjacency.count({b, a}) > 0;
      EXPECT_EQ(SegmentsCompatible(a, b), a == b || adjacent)
          << SegmentName(a) << " " << SegmentName(b);
    }
}

TEST(Body, ArmSegmentsAreTheUpperArmsForearmsAndHandsByName) {
  const std::set<std::string> arms = {"LUpperArm", "LForearm", "LHand",
                                      "RUpperArm", "RForearm", "RHand"};
  for (int s = 0; s <= kNumSegments + 1; ++s)
    EXPECT_EQ(IsArmSegment(s), arms.count(SegmentName(s)) > 0) << s;
}

TEST(Body, NamesFollowFormatMd) {
  const char* joints[kNumJoints] = {"Head",   "Neck",   "Torso", "Pelvis",    "LShoulder",
                                    "LElbow", "LWrist", "LHand", "RShoulder", "RElbow",
                                    "RWrist", "RHand",  "LHip",  "LKnee",     "LAnkle",
                                    "LFoot",  "RHip",   "RKnee", "RAnkle",    "RFoot"};
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_STREQ(JointName(j), joints[j]);
    EXPECT_EQ(JointFromName(joints[j]), j);
  }
  EXPECT_EQ(JointFromName("LFTHD"), -1);
  EXPECT_STREQ(SegmentName(kRFoot), "RFoot");
  EXPECT_STREQ(SegmentName(16), "?");
}

TEST(Body, LabelsAndInvalidEdges) {
  EXPECT_EQ(LabelOf(1, kLHand), 22);
  EXPECT_EQ(SubjectOfLabel(22), 1);
  EXPECT_EQ(SegmentOfLabel(22), kLHand);
  EXPECT_FALSE(EdgeInvalid(LabelOf(0, kLHand), LabelOf(0, kLForearm)));
  EXPECT_TRUE(EdgeInvalid(LabelOf(0, kLHand), LabelOf(0, kPelvis)));  // hand on hip
  EXPECT_TRUE(EdgeInvalid(LabelOf(0, kRHand), LabelOf(1, kRHand)));   // handshake
  EXPECT_FALSE(EdgeInvalid(0, LabelOf(0, kHead)));                    // unknown
  // The bit table says what SegmentsCompatible says, for every pair of
  // segments of one subject and of two.
  for (int a = 1; a <= kNumSegments; ++a)
    for (int b = 1; b <= kNumSegments; ++b) {
      EXPECT_EQ(EdgeInvalid(LabelOf(0, a), LabelOf(0, b)), !SegmentsCompatible(a, b))
          << a << " " << b;
      EXPECT_EQ(EdgeInvalid(LabelOf(2, a), LabelOf(2, b)), !SegmentsCompatible(a, b));
      EXPECT_TRUE(EdgeInvalid(LabelOf(0, a), LabelOf(1, b)));
    }
}

}  // namespace
}  // namespace mkpose
